// Accuracy of known_pose, orientation_free and pose_refine at their design targets, on
// interval means drawn from the model itself (no simulator: thousands of trials in seconds).
//
// Targets (docs/calibration.md): efficiency = RMSE / CRLB ≤ 1.05 for known_pose, ≤ 1.10 for
// the others; coverage of the 95 % intervals (|error| ≤ 1.96 SE) in [0.93, 0.97]; and the
// reported standard errors equal to the Monte Carlo scatter (sd / SE_rms within a few per cent).
//
// Sampling allowances, N trials, errors close to Gaussian:
//   efficiency: the RMSE of N draws has relative sd 1/√(2N) (the sd of a χ-distributed
//     root mean square), so efficiency carries the same relative sd;
//   coverage: a proportion near 0.95 has sd √(0.95·0.05/N);
//   sd / SE_rms: the sample sd has relative sd 1/√(2(N−1)); SE_rms varies far less.
// Each figure must meet its target within 3 such sd, and efficiency must not be below 1 by more
// than 3 sd (the bound would be wrong then). sd / SE_rms must be 1 within 4 sd (4.5 % at N =
// 4000, 6.3 % at N = 2000): "a few per cent", tight enough to fail an SE inflated by 10 %.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "calib/synth.hpp"

using namespace accelbench;

namespace {

constexpr double g = units::kStandardGravity_mps2;

model::LinearCalibration misaligned_truth() {
  model::LinearCalibration c;
  c.M << 1.006, 0.044, -0.07,  //
      0.12, 0.988, 0.026,      //
      -0.056, 0.087, 1.021;
  c.b_mps2 = Vec3(-0.739, 0.404, 0.785);
  return c;
}

// seed_3d_dodecahedron's figures: 0.01 g per sample on every axis, 460 samples per interval.
const Vec3 kSigma = Vec3::Constant(0.098);
constexpr double kSamples = 460;

// One trial's estimate of a parameter set: values and reported standard errors.
struct Draw {
  Eigen::VectorXd value, se;
};

// Efficiency, coverage and sd / SE of each parameter over N trials against its bound.
void expect_on_target(const std::string& what, const std::vector<std::string>& names,
                      const Eigen::VectorXd& truth, const Eigen::VectorXd& bound_var,
                      const std::vector<Draw>& draws, double max_efficiency) {
  const auto N = static_cast<double>(draws.size());
  const double se_eff = 1 / std::sqrt(2 * N), se_cov = std::sqrt(0.95 * 0.05 / N),
               se_ratio = 1 / std::sqrt(2 * (N - 1));
  for (Eigen::Index p = 0; p < truth.size(); ++p) {
    double sq = 0, sum = 0, se_sq = 0, inside = 0;
    for (const auto& d : draws) {
      const double e = d.value(p) - truth(p);
      sum += e;
      sq += e * e;
      se_sq += d.se(p) * d.se(p);
      inside += std::abs(e) <= 1.959964 * d.se(p) ? 1 : 0;
    }
    const double rmse = std::sqrt(sq / N), mean = sum / N;
    const double sd = std::sqrt((sq - N * mean * mean) / (N - 1)), se_rms = std::sqrt(se_sq / N);
    const double eff = rmse / std::sqrt(bound_var(p)), cov = inside / N;
    const std::string at = what + " " + names[static_cast<std::size_t>(p)];
    EXPECT_LE(eff, max_efficiency + 3 * se_eff * eff) << at;
    EXPECT_GE(eff, 1.0 - 3 * se_eff) << at;
    EXPECT_GE(cov, 0.93 - 3 * se_cov) << at;
    EXPECT_LE(cov, 0.97 + 3 * se_cov) << at;
    EXPECT_NEAR(sd / se_rms, 1.0, 4 * se_ratio) << at << ": sd " << sd << ", SE_rms " << se_rms;
  }
}

calib::PoseObservation observe(const model::LinearCalibration& truth, const Vec3& u_true,
                               model::RandomStream& rng, std::optional<Vec3> up_nominal) {
  calib::PoseObservation o;
  o.mean_mps2 = truth.forward(g * u_true);
  for (int i = 0; i < 3; ++i) o.mean_mps2[i] += kSigma[i] / std::sqrt(kSamples) * rng.normal();
  o.sd_mps2 = kSigma;
  o.samples = kSamples;
  o.up_B = up_nominal;
  return o;
}

Eigen::VectorXd linear_vector(const model::LinearCalibration& c) { return model::to_vector(c); }

std::vector<std::string> linear_names() {
  const auto& n = model::linear_names();
  return {n.begin(), n.end()};
}
std::vector<std::string> intrinsic_names() {
  const auto& n = model::Intrinsic::names();
  return {n.begin(), n.end()};
}

}  // namespace

TEST(MonteCarloAccuracySlow, KnownPoseTwelveAndIntrinsicOnTarget) {
  // N = 4000 trials of the twenty dodecahedron poses. Both the 12-parameter set (bound
  // crlb_known_pose) and its intrinsic block (bound J C Jᵀ, J = intrinsic_jacobian). Caught when
  // broken: the covariance from sd² instead of sd²/n (SE √460 too large: coverage 1, sd/SE ≈ 0),
  // an SE inflated by 10 % (sd/SE 0.91), the b column's weight from the wrong axis.
  const auto dirs = calib::test::dodecahedron();
  const auto truth = misaligned_truth();
  std::vector<study::CrlbInterval> ivs;
  for (const auto& d : dirs) ivs.push_back({g * d, kSamples, kSigma});
  const auto C12 = study::crlb_known_pose(ivs);
  ASSERT_TRUE(C12.has_value());
  const Eigen::Matrix<double, 9, 12> J = calib::intrinsic_jacobian(truth);
  const Eigen::MatrixXd Ci = J * *C12 * J.transpose();
  const int N = 4000;
  std::vector<Draw> lin, intr;
  model::RandomStream rng(19, 1, "accuracy_known_pose");
  for (int t = 0; t < N; ++t) {
    calib::CalibInput in;
    in.diagnostics = false;
    for (const auto& d : dirs) in.poses.push_back(observe(truth, d, rng, d));
    const calib::Estimate e = calib::estimate("known_pose", in);
    ASSERT_TRUE(e.intrinsic.has_value());
    lin.push_back({e.values, e.std_errors()});
    intr.push_back({e.intrinsic->values, e.intrinsic->std_errors()});
  }
  expect_on_target("known_pose", linear_names(), linear_vector(truth), C12->diagonal(), lin, 1.05);
  expect_on_target("known_pose intrinsic", intrinsic_names(), model::intrinsic_of(truth).vector(),
                   Ci.diagonal(), intr, 1.05);
}

TEST(MonteCarloAccuracySlow, OrientationFreeOnTarget) {
  // N = 4000 trials, directions unknown to the estimator; bound crlb_orientation_free. Caught
  // when broken: the Schur complement left out of the covariance (SE too small for the gains:
  // coverage below 0.93), an SE inflated by 10 %.
  const auto dirs = calib::test::dodecahedron();
  const auto truth = misaligned_truth();
  std::vector<study::CrlbInterval> ivs;
  for (const auto& d : dirs) ivs.push_back({g * d, kSamples, kSigma});
  const auto C = study::crlb_orientation_free(truth, ivs);
  ASSERT_TRUE(C.has_value());
  const int N = 4000;
  std::vector<Draw> draws;
  model::RandomStream rng(19, 2, "accuracy_orientation_free");
  for (int t = 0; t < N; ++t) {
    calib::CalibInput in;
    in.diagnostics = false;
    for (const auto& d : dirs) in.poses.push_back(observe(truth, d, rng, std::nullopt));
    const calib::Estimate e = calib::estimate("orientation_free", in);
    draws.push_back({e.values, e.std_errors()});
  }
  expect_on_target("orientation_free", intrinsic_names(), model::intrinsic_of(truth).vector(), C->diagonal(),
                   draws, 1.10);
}

namespace {

// The Bayesian (Van Trees) bound of pose_refine's model: the 12 parameters of m_k = g M u_k + b
// and each direction's two tangent coordinates with a N(0, σ²) prior, σ = pose_sd/√2 per tangent
// direction (the estimator's prior); information of the data plus the prior, inverted in full,
// its 12×12 corner. Evaluated at the nominal directions (tilts of σ ≈ 0.35° change it by ~σ²).
Eigen::MatrixXd pose_prior_bound(const model::LinearCalibration& truth, const std::vector<Vec3>& dirs,
                                 double pose_sd_rad) {
  const auto K = static_cast<Eigen::Index>(dirs.size());
  const double prior_sd = pose_sd_rad / std::sqrt(2.0);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(12 + 2 * K, 12 + 2 * K);
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec3 u = dirs[static_cast<std::size_t>(k)];
    const Vec3 a = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    const Vec3 t1 = (a - a.dot(u) * u).normalized(), t2 = u.cross(t1);
    Eigen::MatrixXd Jk = Eigen::MatrixXd::Zero(3, 12 + 2 * K);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) Jk(i, 3 * i + j) = g * u[j];
      Jk(i, 9 + i) = 1.0;
    }
    Jk.col(12 + 2 * k) = g * truth.M * t1;
    Jk.col(12 + 2 * k + 1) = g * truth.M * t2;
    const Eigen::Vector3d w = (kSamples / kSigma.array().square()).matrix();
    info += Jk.transpose() * w.asDiagonal() * Jk;
    info(12 + 2 * k, 12 + 2 * k) += 1 / (prior_sd * prior_sd);
    info(12 + 2 * k + 1, 12 + 2 * k + 1) += 1 / (prior_sd * prior_sd);
  }
  return info.inverse().topLeftCorner(12, 12);
}

}  // namespace

TEST(MonteCarloAccuracySlow, PoseRefineOnTarget) {
  // N = 2000 trials; each trial draws new table errors (a tilt of sd pose_sd/√2 per tangent
  // direction, as pose_refine's prior says) and new noise; the estimator is given the nominal
  // directions and pose_sd = 0.5°. The prior, not the data, fixes the triad's rotation here
  // (the M entries' bound is ~5× known_pose's). Bound: pose_prior_bound above. Caught when
  // broken: the prior's σ taken as pose_sd instead of pose_sd/√2 (the rotation's SE 41 % too
  // large: sd/SE 0.71), the prior's information left out of H_uu in the covariance, an SE
  // inflated by 10 %.
  const auto dirs = calib::test::dodecahedron();
  const auto truth = misaligned_truth();
  const double pose_sd = 0.5 * units::kDegToRad, tangent_sd = pose_sd / std::sqrt(2.0);
  const Eigen::MatrixXd B = pose_prior_bound(truth, dirs, pose_sd);
  const int N = 2000;
  std::vector<Draw> draws;
  model::RandomStream rng(19, 3, "accuracy_pose_refine");
  for (int t = 0; t < N; ++t) {
    calib::CalibInput in;
    in.diagnostics = false;
    in.pose_sd_rad = pose_sd;
    for (const auto& d : dirs) {
      const Vec3 a = std::abs(d.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
      const Vec3 t1 = (a - a.dot(d) * d).normalized(), t2 = d.cross(t1);
      const Vec3 u_true = (d + tangent_sd * rng.normal() * t1 + tangent_sd * rng.normal() * t2).normalized();
      in.poses.push_back(observe(truth, u_true, rng, d));
    }
    const calib::Estimate e = calib::estimate("pose_refine", in);
    draws.push_back({e.values, e.std_errors()});
  }
  expect_on_target("pose_refine", linear_names(), linear_vector(truth), B.diagonal(), draws, 1.10);
}
