#pragma once
// The linear calibration model and its mount-invariant (intrinsic) parameters.
//
//   y = M f + b                M: 3×3, each row one axis (scale × misalignment × mounting), b: bias
//   f̂ = M⁻¹ (y − b)            the correction
//
// Intrinsic set (9, invariant to a rotation of the triad, M → M R):
//   bias b_i, gains k_i = ‖row_i(M)‖, angles between sensitive axes
//   angle_xy = acos(r̂_x·r̂_y), angle_xz, angle_yz (π/2 for an orthogonal triad).
#include <array>
#include <string>

#include "accelbench/model/params.hpp"
#include "accelbench/model/rotation.hpp"  // C_SB of linear_part
#include "accelbench/model/types.hpp"

namespace accelbench::model {

struct LinearCalibration {
  Mat3 M = Mat3::Identity();
  Vec3 b_mps2 = Vec3::Zero();

  Vec3 forward(const Vec3& f_mps2) const { return M * f_mps2 + b_mps2; }
  Vec3 correct(const Vec3& y_mps2) const { return M.lu().solve(y_mps2 - b_mps2); }
};

struct Intrinsic {
  Vec3 bias_mps2 = Vec3::Zero();
  Vec3 gain = Vec3::Ones();
  double angle_xy_rad = units::kPi / 2;
  double angle_xz_rad = units::kPi / 2;
  double angle_yz_rad = units::kPi / 2;

  /// Order used everywhere for the 9-vector: gain0..2, angle_xy, angle_xz, angle_yz, b0..b2.
  Eigen::Matrix<double, 9, 1> vector() const;
  static const std::array<std::string, 9>& names();
};

/// Parameter names of the 12-vector [M row-major, b]: M00..M22, b0..b2.
const std::array<std::string, 12>& linear_names();
Eigen::Matrix<double, 12, 1> to_vector(const LinearCalibration& c);
LinearCalibration from_vector(const Eigen::Matrix<double, 12, 1>& v);

/// The linear part of a parameter set: M = (I + M_dev) C_SB, b = K0.
LinearCalibration linear_part(const Deterministic& det);
Intrinsic intrinsic_of(const LinearCalibration& c);
inline Intrinsic intrinsic_of(const Deterministic& det) { return intrinsic_of(linear_part(det)); }

}  // namespace accelbench::model
