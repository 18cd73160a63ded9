#include "accelbench/model/rotation.hpp"

namespace accelbench::model {

Mat3 rotation_from_rotvec(const Vec3& v_rad) {
  const double angle = v_rad.norm();
  if (angle == 0.0) return Mat3::Identity();
  return Eigen::AngleAxisd(angle, v_rad / angle).toRotationMatrix();
}

Vec3 rotvec_from_rotation(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Mat3 rotation_from_euler_zyx(double yaw_rad, double pitch_rad, double roll_rad) {
  // The product of the three matrices (not of quaternions): scenario outputs were recorded
  // with this rounding.
  const Mat3 Rz = Eigen::AngleAxisd(yaw_rad, Vec3::UnitZ()).toRotationMatrix();
  const Mat3 Ry = Eigen::AngleAxisd(pitch_rad, Vec3::UnitY()).toRotationMatrix();
  const Mat3 Rx = Eigen::AngleAxisd(roll_rad, Vec3::UnitX()).toRotationMatrix();
  return Rz * Ry * Rx;
}

}  // namespace accelbench::model
