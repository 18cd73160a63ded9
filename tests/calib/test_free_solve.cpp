// The orientation-free fits solve their least squares by their own Levenberg–Marquardt
// (free_solve.hpp). Held here against Ceres on the same problem (TriangularMeanResidual with
// the directions on ceres::SphereManifold, bias_gain's off-diagonal entries held by a
// SubsetManifold, the same robust loss, Huber or Cauchy): both must reach the same optimum, to a small
// fraction of a standard error, and the estimator's optimum must be a stationary point of the cost.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <array>
#include <memory>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/residuals.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;

constexpr int kUpper[6] = {0, 1, 2, 4, 5, 8};  // U00 U01 U02 U11 U12 U22 in row-major M

// Twenty Fibonacci directions through a sensor with gains, angles and bias, the means drawn
// with sd σ/√n; pose 7 carries a 40 se outlier when `outlier`.
CalibInput noisy_table(std::uint64_t seed, bool outlier) {
  model::LinearCalibration truth;
  truth.M << 1.012, 0.004, -0.007, 0.0, 0.991, 0.003, 0.0, 0.0, 1.005;
  truth.b_mps2 = Vec3(0.05, -0.03, 0.08);
  model::RandomStream rng(seed, 0, "free_solve");
  CalibInput in;
  const double sd = 1e-3 * kG, n = 500.0;
  const auto dirs = test::fibonacci(20);
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    PoseObservation p;
    p.mean_mps2 = truth.forward(kG * dirs[k]);
    for (int i = 0; i < 3; ++i) p.mean_mps2(i) += sd / std::sqrt(n) * rng.normal();
    if (outlier && k == 7) p.mean_mps2(0) += 40.0 * sd / std::sqrt(n);
    p.sd_mps2 = Vec3::Constant(sd);
    p.samples = n;
    in.poses.push_back(p);
  }
  return in;
}

// Ceres's optimum of the same problem on the raw means, from the estimator's solution moved by
// `shift` standard errors in every parameter.
struct Reference {
  std::array<double, 6> U;
  Vec3 b;
};
Reference ceres_optimum(const CalibInput& in, const Estimate& e, bool diagonal, double shift) {
  const model::LinearCalibration& lc = *e.linear;
  const Eigen::VectorXd se = e.linear_covariance->diagonal().cwiseSqrt();
  Reference r;
  for (int a = 0; a < 6; ++a)
    r.U[static_cast<std::size_t>(a)] = lc.M(kUpper[a] / 3, kUpper[a] % 3) + shift * se(kUpper[a]);
  if (diagonal) r.U[1] = r.U[2] = r.U[4] = 0.0;
  for (int i = 0; i < 3; ++i) r.b(i) = lc.b_mps2(i) + shift * se(9 + i);
  Mat3 U;
  U << r.U[0], r.U[1], r.U[2], 0.0, r.U[3], r.U[4], 0.0, 0.0, r.U[5];
  std::vector<std::array<double, 3>> u(in.poses.size());
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::SphereManifold<3> sphere;
  ceres::SubsetManifold held(6, {1, 2, 4});
  for (std::size_t k = 0; k < in.poses.size(); ++k) {
    const PoseObservation& p = in.poses[k];
    const Vec3 d = U.triangularView<Eigen::Upper>().solve(p.mean_mps2 - r.b).normalized();
    u[k] = {d(0), d(1), d(2)};
    const Vec3 sw = (p.samples / p.sd_mps2.array().square()).sqrt().matrix();
    ceres::LossFunction* loss = nullptr;
    if (in.robust_loss == RobustLoss::huber) loss = new ceres::HuberLoss(in.robust_scale_sigma);
    if (in.robust_loss == RobustLoss::cauchy) loss = new ceres::CauchyLoss(in.robust_scale_sigma);
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<TriangularMeanResidual, 3, 6, 3, 3>(
                                 new TriangularMeanResidual(p.mean_mps2, sw, kG)),
                             loss, r.U.data(), r.b.data(), u[k].data());
    problem.SetManifold(u[k].data(), &sphere);
  }
  if (diagonal) problem.SetManifold(r.U.data(), &held);
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_SCHUR;
  o.function_tolerance = 1e-14;
  o.parameter_tolerance = 1e-14;
  o.gradient_tolerance = 1e-16;
  o.max_num_iterations = 200;
  ceres::Solver::Summary s;
  ceres::Solve(o, &problem, &s);
  EXPECT_EQ(s.termination_type, ceres::CONVERGENCE) << s.BriefReport();
  return r;
}

struct Case {
  const char* method;
  bool diagonal;
  RobustLoss loss;
};

class FreeSolve : public ::testing::TestWithParam<Case> {};

TEST_P(FreeSolve, ReachesCeressOptimumOfTheSameProblem) {
  const Case c = GetParam();
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    CalibInput in = noisy_table(seed, c.loss != RobustLoss::none);
    if (c.loss != RobustLoss::none) {
      in.robust_loss = c.loss;
      in.robust_scale_sigma = 3.0;
    }
    const Estimate e = estimate(c.method, in);
    ASSERT_TRUE(e.linear && e.linear_covariance);
    // From 3 se away Ceres must come back to the estimator's optimum: a difference of 1e-3 se
    // is far beyond both solvers' tolerances (about 1e-6 se) and far below the sampling error.
    const Reference r = ceres_optimum(in, e, c.diagonal, 3.0);
    const Eigen::VectorXd se = e.linear_covariance->diagonal().cwiseSqrt();
    for (int a = 0; a < 6; ++a) {
      if (c.diagonal && (a == 1 || a == 2 || a == 4)) {
        EXPECT_EQ(e.linear->M(kUpper[a] / 3, kUpper[a] % 3), 0.0);
        continue;
      }
      EXPECT_NEAR(e.linear->M(kUpper[a] / 3, kUpper[a] % 3), r.U[static_cast<std::size_t>(a)],
                  1e-3 * se(kUpper[a]))
          << c.method << " seed " << seed << " U" << a;
    }
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(e.linear->b_mps2(i), r.b(i), 1e-3 * se(9 + i)) << c.method << " seed " << seed << " b" << i;
    EXPECT_GE(e.iterations, 2);
  }
}

INSTANTIATE_TEST_SUITE_P(Rungs, FreeSolve,
                         ::testing::Values(Case{"orientation_free", false, RobustLoss::none},
                                           Case{"orientation_free_gain", true, RobustLoss::none},
                                           Case{"orientation_free", false, RobustLoss::huber},
                                           Case{"orientation_free", false, RobustLoss::cauchy}),
                         [](const auto& info) {
                           const RobustLoss l = info.param.loss;
                           return std::string(info.param.diagonal ? "gain" : "full") +
                                  (l == RobustLoss::huber    ? "_huber"
                                   : l == RobustLoss::cauchy ? "_cauchy"
                                                             : "");
                         });

}  // namespace
}  // namespace accelbench::calib
