#pragma once
// The harmonic design of ieee1293_tumble (sensor-model.md §7), shared by the estimator and by
// whatever evaluates its parameters (truth, bounds): for in-plane axis j with the other in-plane
// axis p, θ = atan2(up·e_p, up·e_j), and the columns are
//   1, cos θ, sin θ, cos 2θ, sin 2θ, cos 3θ,
// and with the scale asymmetry (CalibInput::tumble_asymmetry) a seventh, |cos θ|: on an aligned
// axis y = K0 + K1 (1 + δK1 sgn(cos θ)) g cos θ + …, so the asymmetry is K1 δK1 g |cos θ|, a
// full-wave rectified cosine 2/π + (4/π) Σ (−1)^{k+1} cos 2kθ / (4k² − 1): it shares the
// constant and cos 2θ with K0 and K2 and is told apart from them by cos 4θ, cos 6θ, ….
#include <Eigen/Core>
#include <vector>

#include "accelbench/model/types.hpp"

namespace accelbench::calib {

/// Number of harmonic columns the tumble fits.
inline constexpr int kTumbleColumns = 6;
/// Index of the asymmetry column |cos θ| (after the harmonics), and the most columns there are.
inline constexpr int kTumbleAsymmetryColumn = kTumbleColumns;
inline constexpr int kTumbleColumnsMax = kTumbleColumns + 1;

/// θ of a pose for in-plane axis j, other in-plane axis p.
double tumble_angle(const Vec3& up_B, int j, int p);

/// The row (1, cos θ, sin θ, cos 2θ, sin 2θ, cos 3θ).
Eigen::Matrix<double, 1, kTumbleColumns> tumble_row(double theta_rad);

/// The asymmetry column |cos θ|.
double tumble_asymmetry_column(double theta_rad);

/// What the angles make of each column, in order of priority (Gram–Schmidt): seen, zero at
/// every pose (unseen), or in the span of the seen lower ones (aliased). One entry per column of
/// X (the harmonics, then |cos θ| when fitted).
enum class HarmonicSeen { seen, unseen, aliased };
std::vector<HarmonicSeen> tumble_columns_seen(const Eigen::MatrixXd& X);

}  // namespace accelbench::calib
