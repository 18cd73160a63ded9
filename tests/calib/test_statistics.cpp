// Seeded Monte Carlo: reported standard errors match the observed scatter.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "accelbench/calib/calibrate.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;

// One trial's table: per pose n white-noise samples around the truth, reduced to mean and
// population sd exactly as detect_static reduces an interval.
CalibInput trial_table(const model::LinearCalibration& truth, const std::vector<Vec3>& dirs, double sigma,
                       int n, std::uint64_t trial, bool with_up) {
  CalibInput in;
  model::RandomStream rng(11, trial, "white");
  std::vector<double> buf(static_cast<std::size_t>(3 * n));
  for (const Vec3& u : dirs) {
    rng.fill_normal(buf.data(), buf.size(), sigma);
    const Vec3 f = truth.forward(kG * u);
    Vec3 sum = Vec3::Zero(), ss = Vec3::Zero();
    for (int k = 0; k < n; ++k) sum += Vec3(buf[3 * k], buf[3 * k + 1], buf[3 * k + 2]);
    const Vec3 mean_noise = sum / n;
    for (int k = 0; k < n; ++k)
      ss += (Vec3(buf[3 * k], buf[3 * k + 1], buf[3 * k + 2]) - mean_noise).cwiseAbs2();
    PoseObservation p;
    p.mean_mps2 = f + mean_noise;
    p.sd_mps2 = (ss / n).cwiseSqrt();
    p.samples = n;
    if (with_up) p.up_B = u;
    in.poses.push_back(p);
  }
  return in;
}

// Over T trials: per parameter, observed error sd vs rms reported SE, mean error, and mean NEES.
// Tolerances from sampling error: the ratio of two sd estimates from T draws has relative SE
// ≈ 1/√(2T) = 0.05 (T = 200), allowed at 4 SE; the mean error's SE is sd/√T (4 SE); the mean
// NEES of a p-parameter χ² has SE √(2p/T) (4 SE).
void check_scatter(const std::string& method, bool with_up, const Eigen::VectorXd& truth,
                   const std::vector<Vec3>& dirs, const model::LinearCalibration& lin) {
  const int T = 200;
  const Eigen::Index p = truth.size();
  Eigen::MatrixXd err(T, p);
  Eigen::VectorXd se2 = Eigen::VectorXd::Zero(p);
  double nees = 0.0;
  for (int t = 0; t < T; ++t) {
    const Estimate e =
        estimate(method, trial_table(lin, dirs, 2e-3 * kG, 200, static_cast<std::uint64_t>(t), with_up));
    const Eigen::VectorXd d = e.values - truth;
    err.row(t) = d.transpose();
    se2 += e.covariance.diagonal();
    nees += d.dot(e.covariance.ldlt().solve(d));
  }
  nees /= T;
  const double pd = static_cast<double>(p);
  EXPECT_NEAR(nees, pd, 4.0 * std::sqrt(2.0 * pd / T)) << method << " mean NEES";
  for (Eigen::Index j = 0; j < p; ++j) {
    const double mean = err.col(j).mean();
    const double sd = std::sqrt((err.col(j).array() - mean).square().sum() / (T - 1));
    const double se = std::sqrt(se2(j) / T);
    EXPECT_NEAR(sd / se, 1.0, 4.0 / std::sqrt(2.0 * T)) << method << " parameter " << j;
    EXPECT_NEAR(mean, 0.0, 4.0 * sd / std::sqrt(T)) << method << " parameter " << j << " bias";
  }
}

TEST(Statistics, KnownPoseStandardErrorsMatchScatter) {
  const model::LinearCalibration lin = model::linear_part(test::linear_sensor());
  check_scatter("known_pose", true, model::to_vector(lin), test::dodecahedron(), lin);
}

TEST(Statistics, OrientationFreeStandardErrorsMatchScatter) {
  const model::LinearCalibration lin = model::linear_part(test::linear_sensor());
  check_scatter("orientation_free", false, model::intrinsic_of(lin).vector(), test::dodecahedron(), lin);
}

}  // namespace
}  // namespace accelbench::calib
