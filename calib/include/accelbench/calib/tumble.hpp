#pragma once
// The harmonic design of ieee1293_tumble (sensor-model.md §7), shared by the estimator and by
// whatever evaluates its parameters (truth, bounds): for in-plane axis j with the other in-plane
// axis p, θ = atan2(up·e_p, up·e_j), and the columns are
//   1, cos θ, sin θ, cos 2θ, sin 2θ, cos 3θ.
#include <Eigen/Core>
#include <array>

#include "accelbench/model/types.hpp"

namespace accelbench::calib {

/// Number of harmonic columns the tumble fits.
inline constexpr int kTumbleColumns = 6;

/// θ of a pose for in-plane axis j, other in-plane axis p.
double tumble_angle(const Vec3& up_B, int j, int p);

/// The row (1, cos θ, sin θ, cos 2θ, sin 2θ, cos 3θ).
Eigen::Matrix<double, 1, kTumbleColumns> tumble_row(double theta_rad);

/// What the angles make of each column, in order of priority (Gram–Schmidt): seen, zero at
/// every pose (unseen), or in the span of the seen lower ones (aliased).
enum class HarmonicSeen { seen, unseen, aliased };
std::array<HarmonicSeen, kTumbleColumns> tumble_columns_seen(const Eigen::MatrixXd& X);

}  // namespace accelbench::calib
