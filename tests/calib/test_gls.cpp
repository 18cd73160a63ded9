// known_pose_gls and orientation_free_gls: with a diagonal covariance of the means (white noise)
// they are the weighted fits known_pose and orientation_free; with a correlated one they remove
// a drift common to the poses that the white-noise fit cannot; bad input is refused by name.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/rng.hpp"
#include "calib/synth.hpp"

using namespace accelbench;
using namespace accelbench::calib;

namespace {

constexpr double g = units::kStandardGravity_mps2;

model::LinearCalibration truth() {
  model::LinearCalibration c;
  c.M << 1.006, 0.044, -0.07,  //
      0.0, 0.988, 0.026,       //
      0.0, 0.0, 1.021;         // upper triangular: the orientation-free canonical frame
  c.b_mps2 = Vec3(-0.739, 0.404, 0.785);
  return c;
}

// Means m_k = g M u_k + b + L_i z (per axis), with Σ_i = L_i L_iᵀ given.
CalibInput means(const std::array<Eigen::MatrixXd, 3>& S, std::uint64_t trial, bool with_up) {
  const auto dirs = test::dodecahedron();
  const auto K = static_cast<Eigen::Index>(dirs.size());
  CalibInput in;
  in.diagnostics = false;
  std::array<Eigen::VectorXd, 3> e;
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd z(K);
    model::RandomStream r(11, trial, "gls", static_cast<std::uint64_t>(i));
    for (Eigen::Index k = 0; k < K; ++k) z(k) = r.normal();
    e[i] = Eigen::LLT<Eigen::MatrixXd>(S[i]).matrixL() * z;
  }
  for (Eigen::Index k = 0; k < K; ++k) {
    PoseObservation o;
    const Vec3 u = dirs[static_cast<std::size_t>(k)];
    o.mean_mps2 = truth().forward(g * u) + Vec3(e[0](k), e[1](k), e[2](k));
    o.samples = 1.0;
    for (int i = 0; i < 3; ++i) o.sd_mps2(i) = std::sqrt(S[i](k, k));
    if (with_up) o.up_B = u;
    in.poses.push_back(o);
  }
  in.mean_covariance = S;
  return in;
}

std::array<Eigen::MatrixXd, 3> diagonal(Eigen::Index K) {
  std::array<Eigen::MatrixXd, 3> S;
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd d(K);
    for (Eigen::Index k = 0; k < K; ++k)
      d(k) = std::pow(1e-3 * (1 + i) * (1 + 0.05 * static_cast<double>(k)), 2);
    S[i] = d.asDiagonal();
  }
  return S;
}

}  // namespace

TEST(Gls, WithWhiteNoiseKnownPoseGlsIsKnownPose) {
  const CalibInput in = means(diagonal(20), 0, true);
  const Estimate a = known_pose(in), b = known_pose_gls(in);
  EXPECT_LE((a.values - b.values).norm(), 1e-10 * a.values.norm());
  EXPECT_LE((a.covariance - b.covariance).norm(), 1e-8 * a.covariance.norm());
  EXPECT_NEAR(a.chi2, b.chi2, 1e-8 * a.chi2);
  EXPECT_EQ(b.dof, 60 - 12);
}

TEST(Gls, WithWhiteNoiseOrientationFreeGlsIsOrientationFree) {
  CalibInput in = means(diagonal(20), 1, false);
  const Estimate a = orientation_free(in), b = orientation_free_gls(in);
  ASSERT_EQ(a.names, b.names);
  // Both at the same minimum: agreement to well below the standard errors.
  for (Eigen::Index j = 0; j < a.values.size(); ++j) {
    EXPECT_NEAR(a.values(j), b.values(j), 1e-3 * std::sqrt(a.covariance(j, j))) << a.names[j];
    EXPECT_NEAR(b.covariance(j, j), a.covariance(j, j), 1e-3 * a.covariance(j, j)) << a.names[j];
  }
  EXPECT_EQ(b.dof, 20 - 9);
}

TEST(Gls, ACommonDriftIsModelledNotAveraged) {
  // Σ = white + c 11ᵀ (a bias common to every pose, e.g. a slow instability): the GLS covariance of
  // the bias grows by exactly c (the drift lies in the bias column), the scale terms' not at all.
  std::array<Eigen::MatrixXd, 3> S = diagonal(20);
  for (auto& s : S) s += Eigen::MatrixXd::Constant(20, 20, 4e-6);
  const CalibInput in = means(S, 2, true);
  const Estimate b = known_pose_gls(in);
  const Estimate w = known_pose_gls(means(diagonal(20), 2, true));
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.covariance(9 + i, 9 + i), w.covariance(9 + i, 9 + i) + 4e-6, 1e-9) << i;
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(b.covariance(3 * i + j, 3 * i + j), w.covariance(3 * i + j, 3 * i + j), 1e-12);
  }
}

TEST(Gls, BadInputIsRefusedByName) {
  CalibInput in = means(diagonal(20), 3, true);
  in.mean_covariance.reset();
  EXPECT_FALSE(supports("known_pose_gls", in));
  try {
    known_pose_gls(in);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("known_pose_gls"), std::string::npos);
  }
  in = means(diagonal(20), 3, true);
  (*in.mean_covariance)[1] = Eigen::MatrixXd::Identity(5, 5);
  EXPECT_THROW(known_pose_gls(in), Error);
  in = means(diagonal(20), 3, true);
  in.robust_loss = RobustLoss::huber;
  EXPECT_THROW(known_pose_gls(in), Error);
  EXPECT_THROW(orientation_free_gls(in), Error);
  EXPECT_EQ(estimate("known_pose_gls", means(diagonal(20), 3, true)).method, "known_pose_gls");
}
