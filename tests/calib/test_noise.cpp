// The noise method: pooled residuals about a line per interval (unbiased under drift, variance
// 2σ⁴/(n−k)), the delta-method standard error of N, the Allan reading of the initial rest.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/noise.hpp"
#include "accelbench/model/rng.hpp"

namespace accelbench::calib {
namespace {

using ::testing::HasSubstr;

/// Readings of K intervals of n samples each (with a 50-sample move between them, which no
/// interval covers), each axis a constant plus a drift of slope_mps3 plus white noise σ.
struct Synth {
  model::Readings r;
  std::vector<StaticInterval> intervals;
};

Synth synth(std::uint64_t trial, int K, std::size_t n, double rate_hz, const Vec3& sigma, double slope_mps3,
            std::size_t first_n = 0) {
  Synth s;
  s.r.sample_rate_hz = rate_hz;
  const auto dt_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));
  model::RandomStream rng(77, trial, "noise_test");
  std::size_t j = 0;
  for (int k = 0; k < K; ++k) {
    const std::size_t nk = (k == 0 && first_n > 0) ? first_n : n;
    StaticInterval iv;
    iv.begin = j;
    const Vec3 level(0.3 * k, -9.8 + 0.1 * k, 1.0);
    for (std::size_t q = 0; q < nk; ++q, ++j) {
      const double t_s = static_cast<double>(j) / rate_hz;
      Vec3 y = level + Vec3::Constant(slope_mps3 * t_s);
      for (int i = 0; i < 3; ++i) y[i] += sigma[i] * rng.normal();
      s.r.t_ns.push_back(static_cast<std::int64_t>(j) * dt_ns);
      s.r.y_mps2.push_back(y);
    }
    iv.end = j;
    iv.samples = nk;
    iv.start_ns = s.r.t_ns[iv.begin];
    iv.end_ns = s.r.t_ns[iv.end - 1];
    s.intervals.push_back(iv);
    for (int q = 0; q < 50; ++q, ++j) {  // a move: large, never part of an interval
      s.r.t_ns.push_back(static_cast<std::int64_t>(j) * dt_ns);
      s.r.y_mps2.push_back(Vec3::Constant(100.0 * q));
    }
  }
  return s;
}

TEST(NoiseMethod, LineResidualsRemoveDriftExactly) {
  // No noise, a steep drift: the residuals about a line are zero (a plain variance would not be).
  const Synth s = synth(0, 3, 200, 100.0, Vec3::Zero(), 0.5);
  for (const auto& iv : s.intervals) {
    const IntervalResiduals r = interval_residuals(s.r, iv);
    EXPECT_EQ(r.samples, 200.0);
    EXPECT_LT(r.rss_mps2sq.maxCoeff(), 1e-12);  // rounding; a plain variance here is about 17
  }
}

TEST(NoiseMethod, NamesUnitsAndStandardError) {
  const Vec3 sigma(0.01, 0.02, 0.005);
  const Synth s = synth(1, 20, 500, 100.0, sigma, 0.0);
  const Estimate e = estimate("noise", [&] {
    CalibInput in;
    in.noise_statistics = std::make_shared<NoiseStatistics>(noise_statistics(s.r, s.intervals));
    return in;
  }());
  ASSERT_GE(e.names.size(), 3u);
  EXPECT_EQ(e.names[0], "N_x");
  EXPECT_EQ(e.names[2], "N_z");
  const double dof = 20 * (500 - 2);
  EXPECT_EQ(e.dof, static_cast<int>(dof));
  for (int i = 0; i < 3; ++i) {
    const double N = sigma[i] / std::sqrt(100.0);
    // 1e4 degrees of freedom: relative sd 1/√(2 dof) = 0.7 %, so 4 % is beyond 5 sd.
    EXPECT_NEAR(e.values[i] / N, 1.0, 0.04) << e.names[static_cast<std::size_t>(i)];
    EXPECT_NEAR(std::sqrt(e.covariance(i, i)), e.values[i] / std::sqrt(2 * dof), 1e-15);
  }
  // The default scenarios' 2 s rest is too short for B and K: said, never guessed.
  EXPECT_EQ(e.names.size(), 3u);
  EXPECT_THAT(e.observability.undetermined, ::testing::Contains("K_x"));
  EXPECT_THAT(e.observability.reason, HasSubstr("shorter than"));
}

// Seeded Monte Carlo: short intervals (n = 10) make the degrees of freedom matter: dividing by
// Σ(n−1) instead of Σ(n−2) biases s² by −1/9 = −11 %; the tolerance is 4 sd of the mean.
TEST(NoiseMethod, UnbiasedAndVarianceMatchesTheBoundUnderDrift) {
  const int reps = 400, K = 10;
  const std::size_t n = 10;
  const double sigma = 0.01, rate = 100.0;
  const double dof = K * (n - 2.0);
  double sum = 0, sum2 = 0, cover = 0;
  for (int t = 0; t < reps; ++t) {
    const Synth s = synth(100 + static_cast<std::uint64_t>(t), K, n, rate, Vec3::Constant(sigma), 0.5);
    const Estimate e = noise_estimate(noise_statistics(s.r, s.intervals));
    const double ratio = e.values[0] * e.values[0] * rate / (sigma * sigma);  // s²/σ²
    sum += ratio;
    sum2 += ratio * ratio;
    const double N = sigma / std::sqrt(rate);
    cover += std::abs(e.values[0] - N) <= 1.959964 * std::sqrt(e.covariance(0, 0));
  }
  const double mean = sum / reps, var = sum2 / reps - mean * mean;
  const double var_bound = 2.0 / dof;  // var(s²/σ²) = 2/(n−k)
  EXPECT_NEAR(mean, 1.0, 4.0 * std::sqrt(var_bound / reps));
  // var of a sample variance of reps draws: relative sd ≈ √(2/reps) (χ²-like; kurtosis of
  // s²/σ² is near 3 at 80 dof): 4 sd.
  EXPECT_NEAR(var / var_bound, 1.0, 4.0 * std::sqrt(2.0 / reps));
  // Coverage of the delta-method interval: binomial sd √(0.95·0.05/reps).
  EXPECT_NEAR(cover / reps, 0.95, 4.0 * std::sqrt(0.95 * 0.05 / reps));
}

TEST(NoiseMethod, RandomWalkFromALongInitialRest) {
  // 600 s rest at 100 Hz with a bias random walk well above the white noise beyond 1 s.
  const double rate = 100.0, N = 1e-3, K = 2e-3;
  Synth s = synth(5, 3, 500, rate, Vec3::Constant(N * std::sqrt(rate)), 0.0, 60000);
  double walk = 0.0;
  model::RandomStream rw(77, 5, "walk");
  for (std::size_t j = 0; j < 60000; ++j) {
    s.r.y_mps2[j].x() += walk;
    walk += K * std::sqrt(1.0 / rate) * rw.normal();
  }
  const NoiseStatistics st = noise_statistics(s.r, s.intervals);
  EXPECT_NEAR(st.rest_s, 600.0, 0.02);
  ASSERT_TRUE(st.rest_allan.has_value());
  const Estimate e = noise_estimate(st);
  const int k = e.index("K_x");
  ASSERT_GE(k, 0) << e.observability.reason;
  EXPECT_NEAR(e.values[k] / K, 1.0, 0.3);  // one record: the Allan reading's spread is ~10-20 %
  EXPECT_GT(e.covariance(k, k), 0.0);
  EXPECT_EQ(e.index("K_y"), -1);  // no walk on y: its slope region is not there
  EXPECT_THAT(e.observability.undetermined, ::testing::Contains("K_y"));
}

TEST(NoiseMethod, ClearErrors) {
  CalibInput table;
  table.poses.resize(6);
  EXPECT_FALSE(supports("noise", table));
  EXPECT_FALSE(needs_known_poses("noise"));
  try {
    (void)estimate("noise", table);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("table of means"));
  }
  const Synth s = synth(2, 2, 2, 100.0, Vec3::Constant(0.01), 0.0);
  try {
    (void)noise_estimate(noise_statistics(s.r, s.intervals));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("no residual freedom"));
  }
}

}  // namespace
}  // namespace accelbench::calib
