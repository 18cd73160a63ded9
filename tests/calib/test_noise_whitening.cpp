// The noise method under a known anti-alias filter (noise_whitening.hpp) and beside coloured
// terms (noise_beside.hpp): Durbin–Levinson, the whitened GLS residuals' pooled s², the lag-1
// note without a filter, and the closed-form coloured residual sums.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "accelbench/calib/noise.hpp"
#include "accelbench/calib/noise_beside.hpp"
#include "accelbench/calib/noise_whitening.hpp"
#include "accelbench/model/accelerometer.hpp"

namespace accelbench::calib {
namespace {

using ::testing::HasSubstr;

TEST(NoiseWhitening, DurbinLevinsonOfAnAr1IsItsOwnFilter) {
  const double a = 0.6;
  std::vector<double> rho(11);
  for (std::size_t h = 0; h < rho.size(); ++h) rho[h] = std::pow(a, static_cast<double>(h));
  const Whitener w = whitener_from(rho);
  ASSERT_EQ(w.order(), 1u);
  EXPECT_NEAR(w.phi[1][0], a, 1e-15);
  EXPECT_NEAR(w.v[1], 1 - a * a, 1e-15);
  const double x[3] = {1.0, 2.0, -1.0};
  double e[3];
  w.apply(x, 3, e);
  EXPECT_DOUBLE_EQ(e[0], 1.0);
  EXPECT_NEAR(e[1], (2.0 - a) / std::sqrt(1 - a * a), 1e-14);
  EXPECT_NEAR(e[2], (-1.0 - 2 * a) / std::sqrt(1 - a * a), 1e-14);
  // Unit white noise at the output rate: gain 1 on the first row, (1 + a²)/(1 − a²) after.
  EXPECT_NEAR(w.white_gain(2), 0.5 * (1 + (1 + a * a) / (1 - a * a)), 1e-14);
  EXPECT_THROW(whitener_from({1.0, 1.5}), Error);  // not positive definite
  const Whitener none = antialias_whitener({0, 0, 0}, 100);
  EXPECT_EQ(none.order(), 0u);
  EXPECT_EQ(none.white_gain(50), 1.0);
}

// Static intervals of the sensor model with an order-2 filter at 40 Hz (1 kHz physics, 100 Hz
// out, the consumer_mems part), the input a steep line in time (which the filter passes as a line
// after its transient): K intervals of n samples, moves between them never used.
struct Filtered {
  model::Readings r;
  std::vector<StaticInterval> intervals;
  double sigma2 = 0.0;  ///< N² f_s, what whitened s² estimates
};

Filtered filtered(int K, std::size_t n, std::uint64_t seed) {
  model::SensorParams p;
  p.acq.sample_rate_hz = 100;
  p.acq.antialias_order = 2;
  p.acq.antialias_bandwidth_hz = 40;
  const double N = 2e-3;
  p.noise.noise_density_mps2_rthz = Vec3::Constant(N);
  const std::size_t gap = 50, lead = 100;  // output samples
  model::MotionSeries m;
  const std::size_t n_out = lead + static_cast<std::size_t>(K) * (n + gap);
  for (std::size_t j = 0; j < n_out * 10; ++j) {
    const double t = static_cast<double>(j) * 1e-3;
    m.f_B_mps2.emplace_back(0.02 * t, -9.8 + 0.01 * t, 1.0);
  }
  Filtered f;
  f.r = model::simulate_readings(p, m, {seed, 0});
  for (int k = 0; k < K; ++k) {
    StaticInterval iv;
    iv.begin = lead + static_cast<std::size_t>(k) * (n + gap);
    iv.end = iv.begin + n;
    iv.samples = n;
    iv.start_ns = f.r.t_ns[iv.begin];
    iv.end_ns = f.r.t_ns[iv.end - 1];
    f.intervals.push_back(iv);
  }
  f.sigma2 = N * N * 100;
  return f;
}

// D = 100 · 398: the SE of s²/σ² is √(2/D) = 0.7 %; unwhitened the samples' variance is 0.88 σ²
// (and correlated), 17 SE off.
TEST(NoiseWhitening, WhitenedPooledVarianceOfAFilteredSeriesIsUnbiased) {
  const Filtered f = filtered(100, 400, 3);
  NoiseOptions o;
  o.antialias = {2, 40, 1000};
  const NoiseStatistics st = noise_statistics(f.r, f.intervals, o);
  EXPECT_TRUE(st.whitened());
  EXPECT_GT(st.whitening_order, 4u);
  const double D = noise_dof(st), se = std::sqrt(2.0 / D);
  const Estimate e = noise_estimate(st);
  for (int i = 0; i < 3; ++i) {
    const double s2 = e.values[i] * e.values[i] * 100;
    EXPECT_NEAR(s2 / f.sigma2, 1.0, 4 * se) << i;
    EXPECT_NEAR(std::sqrt(e.covariance(i, i)), e.values[i] / std::sqrt(2 * D), 1e-15) << i;
  }
  EXPECT_THAT(e.notes[0], HasSubstr("whitened for the anti-alias filter (Butterworth order 2, 40 Hz"));
  for (const auto& n : e.notes) EXPECT_THAT(n, ::testing::Not(HasSubstr("correlated")));

  // The same readings without the filter: biased, and the notes say the samples are correlated.
  const Estimate plain = noise_estimate(noise_statistics(f.r, f.intervals));
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(plain.values[i] * plain.values[i] * 100 / f.sigma2, 1.0 - 8 * se) << i;
  bool noted = false;
  for (const auto& n : plain.notes)
    if (n.find("the samples are correlated") != std::string::npos) {
      noted = true;
      EXPECT_THAT(n, HasSubstr("--antialias ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ"));
      EXPECT_THAT(n, HasSubstr("x 0."));
    }
  EXPECT_TRUE(noted);
}

TEST(NoiseWhitening, FilterNotMatchingTheSampleRateIsRefused) {
  const Filtered f = filtered(2, 100, 1);
  NoiseOptions o;
  o.antialias = {2, 40, 1050};
  EXPECT_THROW(noise_statistics(f.r, f.intervals, o), Error);
}

// tr(MΣ) with M the residual maker of the line, by matrices, against the O(n) closed form.
TEST(NoiseBeside, ColouredLineResidualSumMatchesTheMatrixTrace) {
  const std::size_t n = 9;
  const double dt = 0.01;
  RestNoiseParams p;
  p.gm_var_mps2sq = 4e-6;
  p.gm_tau_s = 0.05;
  p.rw_var_mps3sq_per_hz = 9e-6;
  Eigen::MatrixXd X(n, 2);
  Eigen::MatrixXd gm(n, n), rw(n, n);
  const double phi = std::exp(-dt / p.gm_tau_s);
  for (std::size_t j = 0; j < n; ++j) {
    X(j, 0) = 1.0, X(j, 1) = static_cast<double>(j);
    for (std::size_t l = 0; l < n; ++l) {
      gm(j, l) = p.gm_var_mps2sq * std::pow(phi, std::abs(static_cast<double>(j) - static_cast<double>(l)));
      rw(j, l) = p.rw_var_mps3sq_per_hz * dt * static_cast<double>(std::min(j, l));
    }
  }
  const Eigen::MatrixXd M =
      Eigen::MatrixXd::Identity(n, n) - X * (X.transpose() * X).inverse() * X.transpose();
  const double t_gm = (M * gm).trace(), t_rw = (M * rw).trace();
  EXPECT_NEAR(coloured_line_rss(p, {true, false}, n, dt), t_gm, 1e-12 * t_gm);
  EXPECT_NEAR(coloured_line_rss(p, {false, true}, n, dt), t_rw, 1e-12 * t_rw);
  EXPECT_NEAR(coloured_line_rss(p, {true, true}, n, dt), t_gm + t_rw, 1e-12 * (t_gm + t_rw));
  EXPECT_EQ(coloured_line_rss(p, {false, false}, n, dt), 0.0);
  EXPECT_EQ(coloured_line_rss(p, {true, true}, 2, dt), 0.0);
}

}  // namespace
}  // namespace accelbench::calib
