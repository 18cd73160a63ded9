#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <vector>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/misalignment.hpp"
#include "accelbench/model/rng.hpp"

using namespace accelbench;
using namespace accelbench::model;

namespace {

// Test matrices: near identity (real sensors) and far from it (robustness), all det > 0.
std::vector<Mat3> test_matrices() {
  std::vector<Mat3> out;
  RandomStream r(5, 0, "misalignment-test");
  for (double size : {1e-4, 1e-2, 0.2}) {
    for (int k = 0; k < 10; ++k) {
      Mat3 D;
      for (int i = 0; i < 9; ++i) D(i / 3, i % 3) = size * r.normal();
      const Mat3 R = rotation_from_rotvec(Vec3(r.normal(), r.normal(), r.normal()) * size);
      out.push_back((Mat3::Identity() + D) * R);
    }
  }
  return out;
}

double maxabs(const Mat3& A) { return A.cwiseAbs().maxCoeff(); }

}  // namespace

TEST(Misalignment, FullMatrixRoundTrip) {
  for (const Mat3& M : test_matrices()) {
    Deterministic d;
    d.K0_mps2 = Vec3(0.1, 0.2, 0.3);
    set_total_matrix(d, M);
    EXPECT_LT(maxabs(total_matrix(d) - M), 1e-15);
    EXPECT_EQ(d.K0_mps2, Vec3(0.1, 0.2, 0.3));
  }
}

TEST(Misalignment, MatlabPercentRoundTripAndMeaning) {
  Mat3 P;
  P << 100, 1, 0, 0, 101, -2, 0.5, 0, 99;
  const Mat3 M = matrix_of_matlab_percent(P);
  EXPECT_DOUBLE_EQ(M(0, 1), 0.01);
  EXPECT_DOUBLE_EQ(M(1, 1), 1.01);
  EXPECT_LT(maxabs(matlab_percent_of(M) - P), 1e-12);
  for (const Mat3& M2 : test_matrices())
    EXPECT_LT(maxabs(matrix_of_matlab_percent(matlab_percent_of(M2)) - M2), 1e-15);
}

TEST(Misalignment, AxisAnglesRoundTripAndMeaning) {
  for (const Mat3& M : test_matrices()) {
    const AxisAngles a = axis_angles_of(M);
    EXPECT_LT(maxabs(matrix_of(a) - M), 1e-12);
    const AxisAngles b = axis_angles_of(matrix_of(a));
    EXPECT_NEAR(b.xy_rad, a.xy_rad, 1e-12);
    EXPECT_NEAR(b.zy_rad, a.zy_rad, 1e-12);
    EXPECT_LT((b.gain - a.gain).norm(), 1e-12);
  }
  // One angle alone: axis x rotated by θ toward y, i.e. row 0 = (cos θ, sin θ, 0).
  AxisAngles a;
  a.xy_rad = 0.01;
  a.gain = Vec3(1.02, 1, 1);
  const Mat3 M = matrix_of(a);
  EXPECT_NEAR(M(0, 0), 1.02 * std::cos(0.01), 1e-15);
  EXPECT_NEAR(M(0, 1), 1.02 * std::sin(0.01), 1e-15);
  EXPECT_EQ(M.row(1), Vec3(0, 1, 0).transpose());
  Deterministic d;
  set_misalignment(d, a);
  EXPECT_LT(maxabs(total_matrix(d) - M), 1e-15);
  EXPECT_EQ(d.C_SB_rotvec_rad, Vec3::Zero());
}

TEST(Misalignment, ScenarioAnglesRoundTrip) {
  RandomStream r(7, 0, "scenario-angles-test");
  for (int k = 0; k < 50; ++k) {
    Vec3 scale;
    AngleVector angles;
    for (int i = 0; i < 3; ++i) scale(i) = 1e-3 * r.normal();
    for (int i = 0; i < 6; ++i) angles(i) = 0.1 * r.normal();
    Vec3 scale_back;
    AngleVector angles_back;
    angles_from_M_dev(M_dev_from_angles(scale, angles), scale_back, angles_back);
    EXPECT_LT((scale_back - scale).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_LT((angles_back - angles).cwiseAbs().maxCoeff(), 1e-14);
  }
}

TEST(Misalignment, ScenarioAnglesFollowTheDocumentedEquation) {
  // One angle per row: row_i(I + M_dev) = (1 + s_i)(cos θ e_i + sin θ e_j).
  const Vec3 s(1e-3, -2e-3, 5e-4);
  AngleVector angles = AngleVector::Zero();
  angles(0) = 0.02;   // θxy
  angles(3) = -0.03;  // θyz
  angles(4) = 0.01;   // θzx
  const Mat3 M_S = Mat3::Identity() + M_dev_from_angles(s, angles);
  EXPECT_LT((M_S.row(0).transpose() - (1 + s(0)) * Vec3(std::cos(0.02), std::sin(0.02), 0)).norm(), 1e-15);
  EXPECT_LT((M_S.row(1).transpose() - (1 + s(1)) * Vec3(0, std::cos(-0.03), std::sin(-0.03))).norm(), 1e-15);
  EXPECT_LT((M_S.row(2).transpose() - (1 + s(2)) * Vec3(std::sin(0.01), 0, std::cos(0.01))).norm(), 1e-15);
  // Two angles in a row: n = (1, tan θxy, tan θxz) / ‖·‖.
  angles(1) = -0.05;  // θxz
  const Mat3 M_S2 = Mat3::Identity() + M_dev_from_angles(s, angles);
  const double tx = std::tan(0.02), tz = std::tan(-0.05), norm = std::sqrt(1 + tx * tx + tz * tz);
  EXPECT_LT((M_S2.row(0).transpose() - (1 + s(0)) * Vec3(1, tx, tz) / norm).norm(), 1e-15);
}

TEST(Misalignment, ScenarioAnglesAreTheAxisAngles) {
  // One formula: the scenario form is AxisAngles with gain = 1 + scale, bit for bit.
  RandomStream r(8, 0, "scenario-angles-test");
  for (int k = 0; k < 50; ++k) {
    Vec3 scale;
    AngleVector angles;
    for (int i = 0; i < 3; ++i) scale(i) = 1e-3 * r.normal();
    for (int i = 0; i < 6; ++i) angles(i) = 0.1 * r.normal();
    AxisAngles a;
    a.gain = Vec3::Ones() + scale;
    a.xy_rad = angles(0), a.xz_rad = angles(1), a.yx_rad = angles(2);
    a.yz_rad = angles(3), a.zx_rad = angles(4), a.zy_rad = angles(5);
    const Mat3 M_dev = M_dev_from_angles(scale, angles);
    EXPECT_EQ(M_dev, matrix_of(a) - Mat3::Identity());
    Vec3 scale_back;
    AngleVector angles_back;
    angles_from_M_dev(M_dev, scale_back, angles_back);
    const AxisAngles b = axis_angles_of(Mat3::Identity() + M_dev);
    EXPECT_EQ(scale_back, b.gain - Vec3::Ones());
    EXPECT_EQ(angles_back(0), b.xy_rad);
    EXPECT_EQ(angles_back(5), b.zy_rad);
  }
}

TEST(Misalignment, AxisAnglesMatrixRoundsAsGainTimesUnitRow) {
  // The scenario outputs (tests/golden) were recorded with row_i = k_i · (t_i / ‖t_i‖); scaling
  // t_i by k_i / ‖t_i‖ instead changes the last bit of about a third of the entries.
  RandomStream r(9, 0, "scenario-angles-test");
  for (int k = 0; k < 50; ++k) {
    AxisAngles a;
    a.gain = Vec3(1 + 1e-3 * r.normal(), 1 + 1e-3 * r.normal(), 1 + 1e-3 * r.normal());
    a.xy_rad = 0.01 * r.normal(), a.xz_rad = 0.01 * r.normal(), a.yx_rad = 0.01 * r.normal();
    a.yz_rad = 0.01 * r.normal(), a.zx_rad = 0.01 * r.normal(), a.zy_rad = 0.01 * r.normal();
    const Vec3 t0(1, std::tan(a.xy_rad), std::tan(a.xz_rad));
    const Vec3 t1(std::tan(a.yx_rad), 1, std::tan(a.yz_rad));
    const Vec3 t2(std::tan(a.zx_rad), std::tan(a.zy_rad), 1);
    const Mat3 M = matrix_of(a);
    EXPECT_EQ(M.row(0), a.gain(0) * t0.normalized().transpose());
    EXPECT_EQ(M.row(1), a.gain(1) * t1.normalized().transpose());
    EXPECT_EQ(M.row(2), a.gain(2) * t2.normalized().transpose());
  }
}

TEST(Misalignment, ImuTkRoundTripStructureAndMeaning) {
  for (const Mat3& M : test_matrices()) {
    const ImuTkForm f = imu_tk_of(M);
    EXPECT_LT(maxabs(matrix_of(f) - M), 1e-12);
    EXPECT_LT(maxabs(f.R_CB * f.R_CB.transpose() - Mat3::Identity()), 1e-14);
    EXPECT_NEAR(f.R_CB.determinant(), 1.0, 1e-14);
    const ImuTkForm g = imu_tk_of(matrix_of(f));
    EXPECT_NEAR(g.mis_yz, f.mis_yz, 1e-12);
    EXPECT_NEAR(g.mis_zy, f.mis_zy, 1e-12);
    EXPECT_NEAR(g.mis_zx, f.mis_zx, 1e-12);
    EXPECT_LT((g.scale - f.scale).norm(), 1e-12);
    // Through Deterministic: the forward model y = M f + b, corrected the imu_tk way
    // T K (y − b), gives the specific force in imu_tk's calibrated frame, R_CB f_B.
    Deterministic d;
    d.K0_mps2 = Vec3(0.3, -0.1, 0.2);
    set_misalignment(d, f);
    EXPECT_LT(maxabs(total_matrix(d) - M), 1e-12);
    const Vec3 f_B(1.0, -9.0, 3.0);
    const Vec3 y = deterministic_output<double>(d, f_B, Vec3::Zero(), Vec3::Zero(), 25.0);
    EXPECT_LT((f.T() * f.K() * (y - d.K0_mps2) - f.R_CB * f_B).norm(), 1e-12);
  }
  // One term by hand: only mis_yz = m: T = [1 −m 0; 0 1 0; 0 0 1], so raw x = f_x + m f_y.
  ImuTkForm f;
  f.mis_yz = 0.002;
  const Mat3 M = matrix_of(f);
  EXPECT_NEAR(M(0, 1), 0.002, 1e-15);
  EXPECT_NEAR(M(0, 0), 1.0, 1e-15);
}

TEST(Misalignment, KalibrRoundTripStructureAndMeaning) {
  for (const Mat3& M : test_matrices()) {
    const KalibrForm f = kalibr_of(M);
    EXPECT_LT(maxabs(matrix_of(f) - M), 1e-12);
    EXPECT_EQ(f.M_k(0, 1), 0.0);
    EXPECT_EQ(f.M_k(0, 2), 0.0);
    EXPECT_EQ(f.M_k(1, 2), 0.0);
    EXPECT_GT(f.M_k.diagonal().minCoeff(), 0.0);
    EXPECT_NEAR(f.C_i_b.determinant(), 1.0, 1e-14);
    const KalibrForm g = kalibr_of(matrix_of(f));
    EXPECT_LT(maxabs(g.M_k - f.M_k), 1e-12);
    EXPECT_LT(maxabs(g.C_i_b - f.C_i_b), 1e-12);
    // Kalibr's prediction y = M_k C_i_b f_B + b equals our forward model.
    Deterministic d;
    d.K0_mps2 = Vec3(0.3, -0.1, 0.2);
    set_misalignment(d, f);
    const Vec3 f_B(-2.0, 4.0, 9.0);
    const Vec3 y = deterministic_output<double>(d, f_B, Vec3::Zero(), Vec3::Zero(), 25.0);
    EXPECT_LT((y - (f.M_k * f.C_i_b * f_B + d.K0_mps2)).norm(), 1e-12);
  }
}

TEST(Misalignment, AllFormsAgreeOnTheIntrinsicSet) {
  const Vec3 b(0.01, -0.02, 0.03);
  for (const Mat3& M : test_matrices()) {
    const auto ref = intrinsic_of(M, b).vector();
    EXPECT_LT((intrinsic_of(axis_angles_of(M), b).vector() - ref).norm(), 1e-12);
    EXPECT_LT((intrinsic_of(imu_tk_of(M), b).vector() - ref).norm(), 1e-12);
    EXPECT_LT((intrinsic_of(kalibr_of(M), b).vector() - ref).norm(), 1e-12);
    EXPECT_LT((intrinsic_of(matrix_of_matlab_percent(matlab_percent_of(M)), b).vector() - ref).norm(), 1e-12);
    // And via Deterministic (the linear_part path).
    Deterministic d;
    d.K0_mps2 = b;
    set_misalignment(d, kalibr_of(M));
    EXPECT_LT((intrinsic_of(d).vector() - ref).norm(), 1e-12);
    set_misalignment(d, imu_tk_of(M));
    EXPECT_LT((intrinsic_of(d).vector() - ref).norm(), 1e-12);
  }
}

TEST(Misalignment, DecompositionsRefuseSingularAndLeftHanded) {
  Mat3 singular;
  singular << 1, 0, 0, 0, 1, 0, 1, 1, 0;
  EXPECT_THROW(imu_tk_of(singular), Error);
  EXPECT_THROW(kalibr_of(singular), Error);
  const Mat3 mirror = Vec3(1, 1, -1).asDiagonal();
  EXPECT_THROW(imu_tk_of(mirror), Error);
  EXPECT_THROW(kalibr_of(mirror), Error);
}
