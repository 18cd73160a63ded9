#include "accelbench/model/linear.hpp"

#include <cmath>

namespace accelbench::model {

Eigen::Matrix<double, 9, 1> Intrinsic::vector() const {
  Eigen::Matrix<double, 9, 1> v;
  v << gain, angle_xy_rad, angle_xz_rad, angle_yz_rad, bias_mps2;
  return v;
}

const std::array<std::string, 9>& Intrinsic::names() {
  static const std::array<std::string, 9> n = {"gain0",    "gain1", "gain2", "angle_xy", "angle_xz",
                                               "angle_yz", "b0",    "b1",    "b2"};
  return n;
}

const std::array<std::string, 12>& linear_names() {
  static const std::array<std::string, 12> n = {"M00", "M01", "M02", "M10", "M11", "M12",
                                                "M20", "M21", "M22", "b0",  "b1",  "b2"};
  return n;
}

Eigen::Matrix<double, 12, 1> to_vector(const LinearCalibration& c) {
  Eigen::Matrix<double, 12, 1> v;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) v(3 * r + k) = c.M(r, k);
  v.tail<3>() = c.b_mps2;
  return v;
}

LinearCalibration from_vector(const Eigen::Matrix<double, 12, 1>& v) {
  LinearCalibration c;
  for (int r = 0; r < 3; ++r)
    for (int k = 0; k < 3; ++k) c.M(r, k) = v(3 * r + k);
  c.b_mps2 = v.tail<3>();
  return c;
}

LinearCalibration linear_part(const Deterministic& det) {
  LinearCalibration c;
  c.M = (Mat3::Identity() + det.M_dev) * rotation_from_rotvec(det.C_SB_rotvec_rad);
  c.b_mps2 = det.K0_mps2;
  return c;
}

Intrinsic intrinsic_of(const LinearCalibration& c) {
  Intrinsic in;
  in.bias_mps2 = c.b_mps2;
  std::array<Vec3, 3> r;
  for (int i = 0; i < 3; ++i) {
    const Vec3 row = c.M.row(i).transpose();
    in.gain(i) = row.norm();
    r[i] = row / in.gain(i);
  }
  // atan2 of |cross| and dot keeps full precision near π/2, unlike acos.
  auto angle = [](const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); };
  in.angle_xy_rad = angle(r[0], r[1]);
  in.angle_xz_rad = angle(r[0], r[2]);
  in.angle_yz_rad = angle(r[1], r[2]);
  return in;
}

}  // namespace accelbench::model
