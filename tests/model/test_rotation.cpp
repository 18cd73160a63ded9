#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/model/rotation.hpp"

using namespace accelbench;
using namespace accelbench::model;

namespace {

constexpr double kPi = units::kPi;

// The elementary rotations written out (the header's Rx, Ry, Rz).
Mat3 Rx(double a) {
  Mat3 R;
  R << 1, 0, 0, 0, std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a);
  return R;
}
Mat3 Ry(double a) {
  Mat3 R;
  R << std::cos(a), 0, std::sin(a), 0, 1, 0, -std::sin(a), 0, std::cos(a);
  return R;
}
Mat3 Rz(double a) {
  Mat3 R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

double maxabs(const Mat3& A) { return A.cwiseAbs().maxCoeff(); }

}  // namespace

TEST(Rotation, RotvecRoundTrip) {
  for (const Vec3& v : {Vec3(0.1, -0.2, 0.3), Vec3(1e-9, 0, 0), Vec3(2.0, 1.0, -0.5)})
    EXPECT_LT((rotvec_from_rotation(rotation_from_rotvec(v)) - v).norm(), 1e-12);
  EXPECT_EQ(rotvec_from_rotation(Mat3::Identity()), Vec3::Zero());
}

TEST(Rotation, EulerZyxIsRzRyRx) {
  for (const Vec3& ypr : {Vec3(0.7, -0.4, 1.1), Vec3(-2.5, 1.2, 0.3), Vec3(0, 0, 0)}) {
    const Mat3 R = rotation_from_euler_zyx(ypr(0), ypr(1), ypr(2));
    EXPECT_LT(maxabs(R - Rz(ypr(0)) * Ry(ypr(1)) * Rx(ypr(2))), 1e-15);
    EXPECT_LT(maxabs(R * R.transpose() - Mat3::Identity()), 1e-15);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);
  }
  // Meaning and order: pitch 90° turns body x down to world −z; a yaw of 90° on top turns body
  // y (untouched by the pitch) to world −x, so the yaw is applied last.
  EXPECT_LT((rotation_from_euler_zyx(0, kPi / 2, 0) * Vec3::UnitX() - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_LT((rotation_from_euler_zyx(kPi / 2, kPi / 2, 0) * Vec3::UnitY() - Vec3(-1, 0, 0)).norm(), 1e-15);
  EXPECT_LT((rotation_from_euler_zyx(kPi / 2, kPi / 2, 0) * Vec3::UnitX() - Vec3(0, 0, -1)).norm(), 1e-15);
}

TEST(Rotation, EulerAndRotvecAgreeOnSingleAxisTurns) {
  EXPECT_LT(maxabs(rotation_from_euler_zyx(0.3, 0, 0) - rotation_from_rotvec(Vec3(0, 0, 0.3))), 1e-15);
  EXPECT_LT(maxabs(rotation_from_euler_zyx(0, -0.2, 0) - rotation_from_rotvec(Vec3(0, -0.2, 0))), 1e-15);
  EXPECT_LT((rotvec_from_rotation(rotation_from_euler_zyx(0, 0, 0.5)) - Vec3(0.5, 0, 0)).norm(), 1e-15);
}
