// Cramér–Rao bounds of the interval-mean model: analytic cases, gauge invariance, and the
// empirical covariance of efficient estimators.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "calib/synth.hpp"

using namespace accelbench;
using study::CrlbInterval;

namespace {

constexpr double g = units::kStandardGravity_mps2;

// The shared test geometries (tests/calib/synth.hpp): the paper's twenty directions, six positions.
std::vector<Vec3> six_directions() { return calib::test::six_position(); }
std::vector<Vec3> dodecahedron() { return calib::test::dodecahedron(); }

std::vector<CrlbInterval> intervals(const std::vector<Vec3>& dirs, double n, const Vec3& sigma) {
  std::vector<CrlbInterval> v;
  for (const auto& d : dirs) v.push_back({g * d, n, sigma});
  return v;
}

model::LinearCalibration misaligned_truth() {
  model::LinearCalibration c;
  c.M << 1.006, 0.044, -0.07,  //
      0.12, 0.988, 0.026,      //
      -0.056, 0.087, 1.021;
  c.b_mps2 = Vec3(-0.739, 0.404, 0.785);
  return c;
}

}  // namespace

TEST(Crlb, KnownPoseSixPositionMatchesClosedForm) {
  // Six poses ±g e_j, n samples each, sd σ_i on axis i. Per axis the information over
  // (M_i0, M_i1, M_i2, b_i) is (n/σ_i²) Σ_k [f_k;1][f_k;1]ᵀ = (n/σ_i²) diag(2g², 2g², 2g², 6),
  // so var(M_ij) = σ_i²/(2 n g²) and var(b_i) = σ_i²/(6 n), uncorrelated.
  const double n = 480;
  const Vec3 sigma(0.05, 0.1, 0.2);
  const auto C = study::crlb_known_pose(intervals(six_directions(), n, sigma));
  ASSERT_TRUE(C.has_value());
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR((*C)(3 * i + j, 3 * i + j), sigma[i] * sigma[i] / (2 * n * g * g),
                  1e-12 * sigma[i] * sigma[i]);
    EXPECT_NEAR((*C)(9 + i, 9 + i), sigma[i] * sigma[i] / (6 * n), 1e-15);
  }
  for (int r = 0; r < 12; ++r) {
    for (int c = 0; c < 12; ++c) {
      if (r != c) {
        EXPECT_NEAR((*C)(r, c), 0.0, 1e-15);
      }
    }
  }
}

TEST(Crlb, KnownPoseTwoPointFlipOneAxis) {
  // Paper case 1 on one axis: ±g on x alone cannot determine the 12 parameters (y, z columns
  // of M unseen) ...
  const Vec3 sigma = Vec3::Constant(0.01);
  EXPECT_FALSE(study::crlb_known_pose(intervals({Vec3::UnitX(), -Vec3::UnitX()}, 500, sigma)).has_value());
  // ... and identical poses repeated are no better than one pose: still singular.
  EXPECT_FALSE(
      study::crlb_known_pose(intervals(std::vector<Vec3>(20, Vec3::UnitZ()), 500, sigma)).has_value());
}

TEST(Crlb, KnownPoseMatchesWeightedLeastSquaresScatter) {
  // Weighted least squares on the interval means is the efficient estimator of the linear
  // model: its covariance equals the CRLB exactly. Draw N = 4000 data sets of means with
  // the model's noise and compare the sample variance of each estimate with the bound.
  // Sample variance / true variance has SE √(2/(N−1)) = 0.0224; tolerance 4 SE.
  const auto dirs = dodecahedron();
  const double n = 460;
  const Vec3 sigma(0.098, 0.07, 0.12);
  const auto ivs = intervals(dirs, n, sigma);
  const auto C = study::crlb_known_pose(ivs);
  ASSERT_TRUE(C.has_value());
  const auto truth = misaligned_truth();
  const int N = 4000;
  Eigen::MatrixXd est(N, 12);
  model::RandomStream rng(7, 0, "crlb_test");
  for (int t = 0; t < N; ++t) {
    for (int i = 0; i < 3; ++i) {
      Eigen::MatrixXd A(static_cast<Eigen::Index>(dirs.size()), 4);
      Eigen::VectorXd y(static_cast<Eigen::Index>(dirs.size()));
      for (std::size_t k = 0; k < dirs.size(); ++k) {
        const Vec3 f = ivs[k].f_B_mps2;
        A.row(static_cast<Eigen::Index>(k)) << f.transpose(), 1.0;
        y[static_cast<Eigen::Index>(k)] =
            truth.M.row(i).dot(f) + truth.b_mps2[i] + sigma[i] / std::sqrt(n) * rng.normal();
      }
      // Equal weights within an axis: ordinary LS is the weighted LS here.
      const Eigen::Vector4d x = A.colPivHouseholderQr().solve(y);
      for (int j = 0; j < 3; ++j) est(t, 3 * i + j) = x[j];
      est(t, 9 + i) = x[3];
    }
  }
  const Eigen::RowVectorXd mean = est.colwise().mean();
  for (int p = 0; p < 12; ++p) {
    const double var = (est.col(p).array() - mean[p]).square().sum() / (N - 1);
    EXPECT_NEAR(var / (*C)(p, p), 1.0, 4 * std::sqrt(2.0 / (N - 1))) << "parameter " << p;
  }
}

TEST(Crlb, OrientationFreeIsInvariantToTriadRotation) {
  // The intrinsic set and its bound cannot depend on how the triad is rotated in the body:
  // M → M R with the data f → Rᵀ f gives the same interval means.
  const auto dirs = dodecahedron();
  const auto truth = misaligned_truth();
  const Mat3 R = model::rotation_from_rotvec(Vec3(0.3, -0.5, 0.9));
  std::vector<CrlbInterval> a = intervals(dirs, 400, Vec3(0.1, 0.1, 0.1)), b = a;
  for (auto& iv : b) iv.f_B_mps2 = R.transpose() * iv.f_B_mps2;
  model::LinearCalibration rotated = truth;
  rotated.M = truth.M * R;
  const auto Ca = study::crlb_orientation_free(truth, a);
  const auto Cb = study::crlb_orientation_free(rotated, b);
  ASSERT_TRUE(Ca && Cb);
  EXPECT_LT((*Ca - *Cb).norm(), 1e-9 * Ca->norm());
}

TEST(Crlb, OrientationFreeIsNoTighterThanKnownPoses) {
  // Unknown poses can only lose information: C_free − J C_known Jᵀ is positive semidefinite.
  const auto dirs = dodecahedron();
  const auto truth = misaligned_truth();
  const auto ivs = intervals(dirs, 400, Vec3(0.1, 0.08, 0.12));
  const auto Cf = study::crlb_orientation_free(truth, ivs);
  const auto Ck = study::crlb_known_pose(ivs);
  ASSERT_TRUE(Cf && Ck);
  const Eigen::Matrix<double, 9, 12> J = calib::intrinsic_jacobian(truth);
  const Eigen::MatrixXd D = *Cf - J * *Ck * J.transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(0.5 * (D + D.transpose()));
  EXPECT_GT(es.eigenvalues().minCoeff(), -1e-9 * Cf->diagonal().maxCoeff());
  // And strictly larger for the gains (the scale is partly confounded with the unknown tilt).
  EXPECT_GT(D.diagonal().head<3>().minCoeff(), 0.0);
}

TEST(Crlb, OrientationFreeTooFewPosesHasNoBound) {
  // 9 intrinsic + 2 per pose unknowns, 3 equations per pose: fewer than 9 poses cannot work.
  auto dirs = dodecahedron();
  dirs.resize(8);
  EXPECT_FALSE(study::crlb_orientation_free(misaligned_truth(), intervals(dirs, 400, Vec3::Constant(0.1)))
                   .has_value());
}

TEST(Crlb, OrientationFreeMatchesMaximumLikelihoodScatter) {
  // calib::orientation_free is the maximum-likelihood estimator of the same model (unknown
  // directions, weights n/s²); at this signal-to-noise it is efficient, so its scatter over
  // N = 1500 noisy data sets must match the bound: variance ratio SE √(2/(N−1)) = 0.0365,
  // tolerance 4 SE (0.146).
  const auto dirs = dodecahedron();
  const double n = 460;
  const Vec3 sigma = Vec3::Constant(0.098);  // 0.01 g per sample, as seed_3d_dodecahedron
  const auto truth = misaligned_truth();
  const auto ivs = intervals(dirs, n, sigma);
  const auto C = study::crlb_orientation_free(truth, ivs);
  ASSERT_TRUE(C.has_value());
  const Eigen::Matrix<double, 9, 1> t = model::intrinsic_of(truth).vector();
  const int N = 1500;
  Eigen::MatrixXd err(N, 9);
  model::RandomStream rng(11, 0, "crlb_of_test");
  for (int k = 0; k < N; ++k) {
    calib::CalibInput in;
    for (const auto& iv : ivs) {
      calib::PoseObservation o;
      o.mean_mps2 = truth.forward(iv.f_B_mps2);
      for (int i = 0; i < 3; ++i) o.mean_mps2[i] += sigma[i] / std::sqrt(n) * rng.normal();
      o.sd_mps2 = sigma;
      o.samples = n;
      in.poses.push_back(o);
    }
    const calib::Estimate e = calib::estimate("orientation_free", in);
    for (int p = 0; p < 9; ++p) err(k, p) = e.values[p] - t[p];
  }
  for (int p = 0; p < 9; ++p) {
    const double mse = err.col(p).squaredNorm() / N;
    EXPECT_NEAR(mse / (*C)(p, p), 1.0, 4 * std::sqrt(2.0 / (N - 1)))
        << model::Intrinsic::names()[static_cast<std::size_t>(p)];
  }
}
