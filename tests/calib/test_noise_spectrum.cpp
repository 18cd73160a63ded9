// The rest's spectral model (noise_spectrum.hpp): the expected periodogram against a direct sum
// of its autocovariance and against simulated noise, each process alone; the Fisher
// information against a numerical Hessian of the expected log-likelihood; recovery of B and K
// on long seeded records, and the likelihood-ratio tests dropping terms the record lacks.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "accelbench/calib/noise_spectrum.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/model/types.hpp"
#include "rest_synth.hpp"

namespace accelbench::calib {
namespace {

constexpr double kPi = 3.14159265358979323846;

/// Σ_{|h|<m} (1 − |h|/m) γ(h) cos(ω h) with γ of the differences as the header states it.
double direct_sum(const RestNoiseParams& p, std::size_t k, std::size_t m, double dt_s) {
  const double phi = std::exp(-dt_s / p.gm_tau_s), B2 = p.gm_var_mps2sq, s2 = p.white_var_mps2sq;
  const auto gamma = [&](std::size_t h) {
    if (h == 0) return 2 * s2 + 2 * B2 * (1 - phi) + p.rw_var_mps3sq_per_hz * dt_s;
    if (h == 1) return -s2 - B2 * (1 - phi) * (1 - phi);
    return -B2 * std::pow(phi, static_cast<double>(h - 1)) * (1 - phi) * (1 - phi);
  };
  const double w = 2 * kPi * static_cast<double>(k) / static_cast<double>(m);
  double S = gamma(0);
  for (std::size_t h = 1; h < m; ++h)
    S += 2 * (1 - static_cast<double>(h) / static_cast<double>(m)) * gamma(h) *
         std::cos(w * static_cast<double>(h));
  return S;
}

RestNoiseParams params(double s2, double B2, double tau, double K2) {
  return test::rest_params(s2, B2, tau, K2);
}

std::vector<double> simulate(std::uint64_t trial, std::size_t n, double dt_s, const RestNoiseParams& p) {
  return test::simulate_rest(91, trial, n, dt_s, p);
}

TEST(NoiseSpectrum, ExpectedPeriodogramIsTheDirectSumForEachProcess) {
  const double dt = 0.01;
  const std::size_t m = 96;
  for (const RestNoiseParams& p : {params(2.5e-5, 0, 1, 0), params(0, 4e-6, 0.3, 0), params(0, 4e-6, 5.0, 0),
                                   params(0, 0, 1, 1e-6), params(2.5e-5, 4e-6, 0.3, 1e-6)}) {
    for (std::size_t k = 1; k <= whittle_bins(m); ++k) {
      const double want = direct_sum(p, k, m, dt);
      EXPECT_NEAR(expected_periodogram(p, k, m, dt), want, 1e-9 * std::abs(want) + 1e-22)
          << "k " << k << " B2 " << p.gm_var_mps2sq << " tau " << p.gm_tau_s;
    }
  }
  // Levels (no walk): γ(0) = σ_w² + B², γ(h) = B² φ^|h|.
  for (const RestNoiseParams& p :
       {params(2.5e-5, 0, 1, 0), params(0, 4e-6, 0.3, 0), params(2.5e-5, 4e-6, 5.0, 0)}) {
    const double phi = std::exp(-dt / p.gm_tau_s);
    for (std::size_t k = 1; k <= whittle_bins(m); ++k) {
      const double w = 2 * kPi * static_cast<double>(k) / static_cast<double>(m);
      double want = p.white_var_mps2sq + p.gm_var_mps2sq;
      for (std::size_t h = 1; h < m; ++h)
        want += 2 * (1 - static_cast<double>(h) / static_cast<double>(m)) * p.gm_var_mps2sq *
                std::pow(phi, static_cast<double>(h)) * std::cos(w * static_cast<double>(h));
      EXPECT_NEAR(expected_periodogram(p, k, m, dt, true), want, 1e-9 * std::abs(want)) << "levels k " << k;
    }
  }
  // For long records S̄ → S(ω) of the header (mid band, leakage O(1/m)).
  const std::size_t big = 100000, k = 2000;
  const RestNoiseParams p = params(2.5e-5, 4e-6, 0.5, 1e-6);
  const double w = 2 * kPi * static_cast<double>(k) / static_cast<double>(big), phi = std::exp(-dt / 0.5);
  const double S =
      2 * (1 - std::cos(w)) * (2.5e-5 + 4e-6 * (1 - phi * phi) / (1 + phi * phi - 2 * phi * std::cos(w))) +
      1e-6 * dt;
  EXPECT_NEAR(expected_periodogram(p, k, big, dt) / S, 1.0, 1e-3);
}

// The model against simulated noise: the mean periodogram of R records per bin. I_k/S̄_k is
// close to Exp(1), so the mean of R has relative sd 1/√R (2.2 % at R = 2000); 4.5 sd per bin.
TEST(NoiseSpectrum, MeanPeriodogramOfSimulatedNoiseIsTheModel) {
  const double dt = 0.01;
  const int R = 2000;
  for (const RestNoiseParams& p : {params(2.5e-5, 0, 1, 0), params(1e-12, 4e-6, 0.2, 0),
                                   params(1e-12, 0, 1, 1e-4), params(2.5e-5, 4e-6, 0.2, 1e-4)}) {
    std::vector<double> mean, mean_levels;
    std::size_t m = 0;
    for (int r = 0; r < R; ++r) {
      const auto y = simulate(static_cast<std::uint64_t>(r), 65, dt, p);
      const RestSpectrum s = rest_spectrum(y.data(), y.size(), dt);
      m = s.m;
      if (mean.empty()) mean.assign(s.periodogram.size(), 0.0), mean_levels = mean;
      for (std::size_t k = 0; k < mean.size(); ++k)
        mean[k] += s.periodogram[k] / R, mean_levels[k] += s.level_periodogram[k] / R;
    }
    ASSERT_EQ(m, 64u);
    for (std::size_t k = 1; k <= mean.size(); ++k) {
      EXPECT_NEAR(mean[k - 1] / expected_periodogram(p, k, m, dt), 1.0, 4.5 / std::sqrt(R))
          << "k " << k << " B2 " << p.gm_var_mps2sq << " K2 " << p.rw_var_mps3sq_per_hz;
      if (p.rw_var_mps3sq_per_hz == 0) {  // levels: stationary without the walk
        EXPECT_NEAR(mean_levels[k - 1] / expected_periodogram(p, k, m, dt, true), 1.0, 4.5 / std::sqrt(R))
            << "levels k " << k << " B2 " << p.gm_var_mps2sq;
      }
    }
  }
}

// F = −E[∇²ℓ] at the truth, ℓ = −Σ [log S̄ + I/S̄] with E[I] = S̄(θ0): central second differences
// of the expected log-likelihood in the log parameters (step 1e-3: truncation ~1e-6 relative).
TEST(NoiseSpectrum, FisherInformationIsTheHessianOfTheExpectedLikelihood) {
  const double dt = 0.01;
  const std::size_t m = 3000;
  const RestNoiseParams p0 = params(2.5e-5, 4e-6, 0.5, 1e-6);
  const RestTerms all{true, true};
  const Eigen::MatrixXd F = whittle_information(p0, all, m, dt);
  ASSERT_EQ(F.rows(), 4);
  const auto at = [&](const Eigen::Vector4d& th) {
    return params(std::exp(th[0]), std::exp(th[1]), std::exp(th[2]), std::exp(th[3]));
  };
  const Eigen::Vector4d th0(std::log(2.5e-5), std::log(4e-6), std::log(0.5), std::log(1e-6));
  const Eigen::MatrixXd FL = whittle_information(params(2.5e-5, 4e-6, 0.5, 0), {true, false}, m, dt, true);
  ASSERT_EQ(FL.rows(), 3);
  for (const bool levels : {false, true}) {
    const int np = levels ? 3 : 4;
    const auto L = [&](const Eigen::Vector4d& th) {
      RestNoiseParams p = at(th), q = p0;
      if (levels) p.rw_var_mps3sq_per_hz = 0, q.rw_var_mps3sq_per_hz = 0;
      double l = 0;
      for (std::size_t k = 1; k <= whittle_bins(m); ++k) {
        const double S = expected_periodogram(p, k, m, dt, levels);
        l -= std::log(S) + expected_periodogram(q, k, m, dt, levels) / S;
      }
      return l;
    };
    const Eigen::MatrixXd& Fx = levels ? FL : F;
    const double h = 1e-3;
    for (int a = 0; a < np; ++a)
      for (int b = 0; b < np; ++b) {
        Eigen::Vector4d ea = Eigen::Vector4d::Zero(), eb = Eigen::Vector4d::Zero();
        ea[a] = h, eb[b] = h;
        const double H =
            (L(th0 + ea + eb) - L(th0 + ea - eb) - L(th0 - ea + eb) + L(th0 - ea - eb)) / (4 * h * h);
        EXPECT_NEAR(-H, Fx(a, b), 1e-4 * std::sqrt(Fx(a, a) * Fx(b, b)))
            << a << "," << b << " levels " << levels;
      }
  }
}

// One long record at the recoverability rows' settings (600 s, 100 Hz, N 50 µg/√Hz; B 200 µg,
// τ_c 5 s, or K 100 µg/s/√Hz): the estimate within 4 of its standard errors, the absent term
// dropped by its likelihood-ratio test, and the reported SE within 15 % of the bound at the truth.
TEST(NoiseSpectrum, RecoversBAndKOnLongRecords) {
  const double g = 9.80665, dt = 0.01;
  const double N = 50e-6 * g, B = 200e-6 * g, K = 100e-6 * g;
  const std::size_t n = 60000;
  {
    const RestNoiseParams truth = params(N * N / dt, B * B, 5.0, 0);
    const auto y = simulate(1, n, dt, truth);
    const RestSpectrum s = rest_spectrum(y.data(), n, dt);
    const RestNoiseEstimate e = rest_noise_estimate(s, whittle_start(s, nullptr, nullptr, nullptr));
    ASSERT_TRUE(e.fit.terms.gauss_markov) << e.why_no_gauss_markov;
    EXPECT_FALSE(e.fit.terms.random_walk);
    EXPECT_FALSE(e.why_no_random_walk.empty());
    ASSERT_EQ(e.covariance.rows(), 2);  // B and τ_c
    const double se = std::sqrt(e.covariance(0, 0)), se_tau = std::sqrt(e.covariance(1, 1));
    EXPECT_NEAR(std::sqrt(e.fit.params.gm_var_mps2sq), B, 4 * se);
    EXPECT_NEAR(e.fit.params.gm_tau_s, 5.0, 4 * se_tau);
    const Eigen::MatrixXd bound = rest_bk_bound(truth, {true, false}, s.m, dt);
    EXPECT_NEAR(se / std::sqrt(bound(0, 0)), 1.0, 0.15);
    EXPECT_NEAR(se_tau / std::sqrt(bound(1, 1)), 1.0, 0.15);
    EXPECT_LT(se / B, 0.15);       // the rest does resolve B
    EXPECT_LT(se_tau / 5.0, 0.3);  // and its correlation time
  }
  {
    const RestNoiseParams truth = params(N * N / dt, 0, 1, K * K);
    const auto y = simulate(2, n, dt, truth);
    const RestSpectrum s = rest_spectrum(y.data(), n, dt);
    const RestNoiseEstimate e = rest_noise_estimate(s, whittle_start(s, nullptr, nullptr, nullptr));
    ASSERT_TRUE(e.fit.terms.random_walk) << e.why_no_random_walk;
    EXPECT_FALSE(e.fit.terms.gauss_markov);
    ASSERT_EQ(e.covariance.rows(), 1);
    const double se = std::sqrt(e.covariance(0, 0));
    EXPECT_NEAR(std::sqrt(e.fit.params.rw_var_mps3sq_per_hz), K, 4 * se);
    const double bound = std::sqrt(rest_bk_bound(truth, {false, true}, s.m, dt)(0, 0));
    EXPECT_NEAR(se / bound, 1.0, 0.15);
  }
  {
    const auto y = simulate(3, n, dt, params(N * N / dt, 0, 1, 0));
    const RestSpectrum s = rest_spectrum(y.data(), n, dt);
    const RestNoiseEstimate e = rest_noise_estimate(s, whittle_start(s, nullptr, nullptr, nullptr));
    EXPECT_FALSE(e.fit.terms.gauss_markov);
    EXPECT_FALSE(e.fit.terms.random_walk);
    EXPECT_EQ(e.covariance.size(), 0);
  }
}

TEST(NoiseSpectrum, LengthsAndErrors) {
  EXPECT_EQ(smooth_length(60000), 60000u);
  EXPECT_EQ(smooth_length(59999), 59535u);  // 3^5 · 5 · 7^2
  EXPECT_EQ(whittle_length(65), 64u);
  EXPECT_EQ(whittle_bins(64), 31u);
  EXPECT_EQ(whittle_bins(63), 31u);
  std::vector<double> y(7, 1.0);
  EXPECT_THROW(rest_spectrum(y.data(), y.size(), 0.01), Error);
  y.resize(20);
  EXPECT_THROW(rest_spectrum(y.data(), y.size(), 0.0), Error);
}

}  // namespace
}  // namespace accelbench::calib
