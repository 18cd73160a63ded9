// The noise method's orientation and temperature terms (noise_scaling.hpp): the Fisher
// information against a numerical Hessian, recovery on a seeded record, the pooled estimator
// as the case of no term, and the refusal of coefficients the intervals do not determine.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/noise.hpp"
#include "accelbench/calib/noise_scaling.hpp"
#include "accelbench/model/rng.hpp"
#include "support/normal_draws.hpp"

namespace accelbench::calib {
namespace {

using ::testing::HasSubstr;
constexpr double g = units::kStandardGravity_mps2;

struct Record {
  model::Readings r;
  std::vector<StaticInterval> intervals;
  std::vector<NoiseScalingPoint> truth_points[3];  ///< per axis: ν, |u_i|, θ − θ0 of each interval
};

/// Intervals of n samples at rest in directions up[k] at temperatures theta[k] (a 50-sample move
/// between them), y = b + g up + σ_i (1 + c_u |up_i| + c_t (θ − θ0)) w; the readings carry the
/// temperature when with_temperature.
Record record(std::uint64_t trial, const std::vector<Vec3>& up, const std::vector<double>& theta,
              std::size_t n, const Vec3& sigma, const Vec3& cu, const Vec3& ct, double theta0, const Vec3& b,
              bool with_temperature = true) {
  Record s;
  s.r.sample_rate_hz = 100.0;
  model::RandomStream rng(91, trial, "noise_scaling_test");
  std::size_t j = 0;
  const auto push = [&](const Vec3& y, double t_c) {
    s.r.t_ns.push_back(static_cast<std::int64_t>(j) * 10'000'000);
    s.r.y_mps2.push_back(y);
    if (with_temperature) s.r.temperature_c.push_back(t_c);
    ++j;
  };
  for (std::size_t k = 0; k < up.size(); ++k) {
    const std::size_t begin = j;
    for (std::size_t q = 0; q < n; ++q) {
      Vec3 y = b + g * up[k];
      for (int i = 0; i < 3; ++i)
        y[i] += sigma[i] * (1.0 + cu[i] * std::abs(up[k][i]) + ct[i] * (theta[k] - theta0)) * rng.normal();
      push(y, theta[k]);
    }
    s.intervals.push_back(summarize(s.r, begin, j));
    for (int i = 0; i < 3; ++i)
      s.truth_points[i].push_back({static_cast<double>(n) - 2.0, std::abs(up[k][i]), theta[k] - theta0});
    for (int q = 0; q < 50; ++q) push(Vec3::Constant(100.0 * q), theta[k]);
  }
  return s;
}

CalibInput input(const Record& s, NoiseScalingTerms terms, std::optional<double> theta0) {
  CalibInput in;
  in.intervals = s.intervals;
  in.poses = observations(s.intervals);
  in.noise_statistics = std::make_shared<NoiseStatistics>(noise_statistics(s.r, s.intervals));
  in.noise_terms = terms;
  in.theta0_c = theta0;
  return in;
}

std::vector<Vec3> directions(int K, std::uint64_t seed) {
  model::RandomStream rng(seed, 0, "directions");
  std::vector<Vec3> up;
  for (int k = 0; k < K; ++k) up.push_back(accelbench::test::normal_vec3(rng).normalized());
  return up;
}

Eigen::Index index_of(const Estimate& e, const std::string& name) {
  const auto it = std::find(e.names.begin(), e.names.end(), name);
  return it == e.names.end() ? -1 : static_cast<Eigen::Index>(it - e.names.begin());
}

TEST(NoiseScaling, FisherInformationIsTheExpectedHessian) {
  // −∇²ℓ is linear in the s²_k, so at s²_k = σ_k² (their expectation) it is the Fisher
  // information exactly: central differences of ℓ must reproduce noise_scaling_information.
  std::vector<NoiseScalingPoint> pts;
  std::vector<double> s2;
  NoiseScalingModel m{0.002, 0.25, 0.004};
  const double fs = 200.0;
  for (int k = 0; k < 15; ++k) {
    // a and d not linear in each other (with 1, a, d collinear the information is singular).
    pts.push_back({400.0 + 10.0 * k, 0.07 * k, -20.0 + 40.0 * ((k * 7) % 15) / 14.0});
    const double h = m.factor(pts.back());
    s2.push_back(m.N_mps2_rthz * m.N_mps2_rthz * fs * h * h);
  }
  const NoiseScalingTerms terms{true, true};
  const Eigen::MatrixXd I = noise_scaling_information(m, pts, terms);
  const Eigen::Vector3d step(1e-6 * m.N_mps2_rthz, 1e-4, 1e-5);
  const auto ll = [&](const Eigen::Vector3d& x) {
    NoiseScalingModel q{x(0), x(1), x(2)};
    return noise_scaling_loglik(q, pts, s2, fs);
  };
  const Eigen::Vector3d x0(m.N_mps2_rthz, m.cu_per_g, m.ct_per_K);
  for (int a = 0; a < 3; ++a)
    for (int c = 0; c < 3; ++c) {
      Eigen::Vector3d ea = Eigen::Vector3d::Zero(), ec = Eigen::Vector3d::Zero();
      ea(a) = step(a);
      ec(c) = step(c);
      const double H = -(ll(x0 + ea + ec) - ll(x0 + ea - ec) - ll(x0 - ea + ec) + ll(x0 - ea - ec)) /
                       (4 * step(a) * step(c));
      EXPECT_NEAR(H, I(a, c), 1e-4 * std::sqrt(I(a, a) * I(c, c))) << a << "," << c;
    }
  // The scores vanish there too: the fit to exact variances returns the model.
  const NoiseScalingModel f = fit_noise_scaling(pts, s2, fs, terms);
  EXPECT_NEAR(f.N_mps2_rthz, m.N_mps2_rthz, 1e-12 * m.N_mps2_rthz);
  EXPECT_NEAR(f.cu_per_g, m.cu_per_g, 1e-10);
  EXPECT_NEAR(f.ct_per_K, m.ct_per_K, 1e-12);
}

TEST(NoiseScaling, RecoversTheCoefficientsOfASeededRecord) {
  const int K = 32;
  const std::vector<Vec3> up = directions(K, 5);
  std::vector<double> theta;
  for (int k = 0; k < K; ++k)
    theta.push_back(std::vector<double>{25, 45, 5, 35}[static_cast<std::size_t>(k % 4)]);
  const Vec3 sigma(0.02, 0.03, 0.015), cu(0.2, 0.3, 0.1), ct(0.004, -0.003, 0.002);
  // Biases of about 0.05 g: the raw |ȳ|/g would attenuate c_u by several per cent.
  const Vec3 b(0.5, -0.4, 0.6);
  const Record s = record(3, up, theta, 600, sigma, cu, ct, 25.0, b);
  const Estimate e = estimate("noise", input(s, {true, true}, 25.0));
  EXPECT_TRUE(e.observability.undetermined.size() == 9u)  // B, tau, K only (no initial rest)
      << e.observability.reason;
  for (int i = 0; i < 3; ++i) {
    const std::string ax(1, static_cast<char>('x' + i));
    const NoiseScalingModel truth{sigma[i] / std::sqrt(100.0), cu[i], ct[i]};
    const Eigen::MatrixXd C = noise_scaling_information(truth, s.truth_points[i], {true, true}).inverse();
    const double want[3] = {truth.N_mps2_rthz, cu[i], ct[i]};
    const char* names[3] = {"N_", "Nu_", "Nt_"};
    for (int p = 0; p < 3; ++p) {
      const Eigen::Index j = index_of(e, names[p] + ax);
      ASSERT_GE(j, 0) << names[p] << ax;
      const double se = std::sqrt(e.covariance(j, j)), bound = std::sqrt(C(p, p));
      // Seeded: within 4 SE of the truth, and the reported SE that of the information at the truth.
      EXPECT_NEAR(e.values(j), want[p], 4 * se) << names[p] << ax;
      EXPECT_NEAR(se / bound, 1.0, 0.05) << names[p] << ax;
    }
  }
  EXPECT_THAT(e.notes, ::testing::Contains(HasSubstr("corrected by the bias and gain of orientation_free")));
}

TEST(NoiseScaling, WithoutTheTermsItIsThePooledEstimate) {
  const std::vector<Vec3> up = directions(12, 6);
  const std::vector<double> theta(12, 30.0);
  const Record s =
      record(4, up, theta, 300, Vec3(0.02, 0.02, 0.02), Vec3::Zero(), Vec3::Zero(), 25.0, Vec3::Zero());
  CalibInput in = input(s, {}, 25.0);
  const Estimate pooled = estimate("noise", in);
  // The temperature term on a record at one temperature: undetermined, and N is then the pooled one.
  in.noise_terms.temperature = true;
  const Estimate e = estimate("noise", in);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(e.values(i), pooled.values(i), 1e-12 * pooled.values(i));
    EXPECT_NEAR(e.covariance(i, i), pooled.covariance(i, i), 1e-9 * pooled.covariance(i, i));
  }
  EXPECT_EQ(index_of(e, "Nt_x"), -1);
}

TEST(NoiseScaling, RefusesCoefficientsTheIntervalsDoNotDetermineByName) {
  // Every interval in one pose (+z up) at one temperature: the z input is 1 g in all of them
  // (to the noise of the means) and no temperature varies. (x and y see only the noise of
  // their means about 0: a spread the inflation test does not refuse, with a large SE.)
  const std::vector<Vec3> up(10, Vec3::UnitZ());
  const std::vector<double> theta(10, 25.0);
  const Record s =
      record(5, up, theta, 300, Vec3(0.02, 0.02, 0.02), Vec3::Zero(), Vec3::Zero(), 25.0, Vec3::Zero());
  const Estimate e = estimate("noise", input(s, {true, true}, 25.0));
  for (const char* n : {"Nt_x", "Nt_y", "Nt_z"}) {
    EXPECT_EQ(index_of(e, n), -1) << n;
    EXPECT_NE(std::find(e.observability.undetermined.begin(), e.observability.undetermined.end(), n),
              e.observability.undetermined.end())
        << n;
  }
  EXPECT_THAT(e.observability.reason,
              HasSubstr("Nt_x is not separated from N_x: the intervals' temperatures span 0 C"));
  EXPECT_THAT(e.observability.reason, HasSubstr("needs intervals at 2 or more distinct temperatures"));

  // Temperatures spread by 0.2 K only, 25 to 25.2 C (θ0 = 25): inflation 1 + mean²/var stays
  // small, so a spread this narrow is no refusal by itself; about θ0 = 0 C it is far above the
  // limit, and the message gives the span that would do.
  std::vector<double> narrow;
  for (int k = 0; k < 10; ++k) narrow.push_back(25.0 + 0.02 * k);
  const Record t =
      record(6, up, narrow, 300, Vec3(0.02, 0.02, 0.02), Vec3::Zero(), Vec3::Zero(), 25.0, Vec3::Zero());
  const Estimate far = estimate("noise", input(t, {false, true}, 0.0));
  EXPECT_EQ(index_of(far, "Nt_y"), -1);
  EXPECT_THAT(far.observability.reason,
              HasSubstr("Nt_y is not separated from N_y: the intervals' temperatures span 0.18 C"));
  EXPECT_THAT(far.observability.reason, HasSubstr("separating them needs a span of about"));
  const Estimate near = estimate("noise", input(t, {false, true}, 25.0));
  EXPECT_GE(index_of(near, "Nt_y"), 0);

  // Readings without a temperature: Nt undetermined with that reason.
  const Record u = record(7, directions(12, 7), std::vector<double>(12, 25.0), 300, Vec3(0.02, 0.02, 0.02),
                          Vec3::Zero(), Vec3::Zero(), 25.0, Vec3::Zero(), false);
  const Estimate none = estimate("noise", input(u, {true, true}, 25.0));
  EXPECT_EQ(index_of(none, "Nt_x"), -1);
  EXPECT_GE(index_of(none, "Nu_x"), 0);
  EXPECT_THAT(none.observability.reason, HasSubstr("the readings carry no temperature"));
}

// Known defect: on a record in one pose the linear correction (orientation_free_gain) is not
// refused and its bias estimate makes |ȳ_z − b̂_z| vary, so Nu_z passes the inflation test.
TEST(NoiseScaling, RefusesTheOrientationTermOfAOnePoseRecord) {
  const std::vector<Vec3> up(10, Vec3::UnitZ());
  const Record s = record(5, up, std::vector<double>(10, 25.0), 300, Vec3(0.02, 0.02, 0.02), Vec3::Zero(),
                          Vec3::Zero(), 25.0, Vec3::Zero());
  const Estimate e = estimate("noise", input(s, {true, false}, 25.0));
  EXPECT_EQ(index_of(e, "Nu_z"), -1);
  EXPECT_THAT(e.observability.reason, HasSubstr("Nu_z is not separated from N_z"));
}

}  // namespace
}  // namespace accelbench::calib
