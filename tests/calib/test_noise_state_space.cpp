// The rest's exact likelihood (noise_state_space.hpp): the Kalman filter against the dense
// Gaussian log-density of the differences for each model with a coloured term, the
// steady-state shortcut against the full filter, and recovery of K on one long seeded record.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "accelbench/calib/noise_spectrum.hpp"
#include "accelbench/calib/noise_state_space.hpp"
#include "accelbench/model/rng.hpp"
#include "accelbench/model/types.hpp"
#include "rest_synth.hpp"

namespace accelbench::calib {
namespace {

RestNoiseParams params(double s2, double B2, double tau, double K2) {
  return test::rest_params(s2, B2, tau, K2);
}

std::vector<double> simulate(std::uint64_t trial, std::size_t n, double dt_s, const RestNoiseParams& p) {
  return test::simulate_rest(92, trial, n, dt_s, p);
}

/// −½ (log det Σ + xᵀ Σ⁻¹ x) of the n − 1 differences, Σ Toeplitz in the autocovariance of
/// noise_spectrum.hpp (written out here from the processes, not taken from the library).
double dense_loglik(const std::vector<double>& y, double dt_s, const RestNoiseParams& p) {
  const Eigen::Index m = static_cast<Eigen::Index>(y.size()) - 1;
  const double phi = std::exp(-dt_s / p.gm_tau_s), B2 = p.gm_var_mps2sq, s2 = p.white_var_mps2sq;
  const auto gamma = [&](Eigen::Index h) {
    if (h == 0) return 2 * s2 + 2 * B2 * (1 - phi) + p.rw_var_mps3sq_per_hz * dt_s;
    if (h == 1) return -s2 - B2 * (1 - phi) * (1 - phi);
    return -B2 * std::pow(phi, static_cast<double>(h - 1)) * (1 - phi) * (1 - phi);
  };
  Eigen::MatrixXd S(m, m);
  Eigen::VectorXd x(m);
  for (Eigen::Index i = 0; i < m; ++i) {
    x[i] = y[static_cast<std::size_t>(i) + 1] - y[static_cast<std::size_t>(i)];
    for (Eigen::Index j = 0; j < m; ++j) S(i, j) = gamma(std::abs(i - j));
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(S);
  EXPECT_EQ(llt.info(), Eigen::Success);
  const Eigen::MatrixXd L = llt.matrixL();
  const double logdet = 2.0 * L.diagonal().array().log().sum();
  const Eigen::VectorXd z = llt.matrixL().solve(x);
  return -0.5 * (logdet + z.squaredNorm());
}

const double kG = 9.80665, kDt = 0.01;
const double kS2 = std::pow(50e-6 * kG, 2) / kDt, kB2 = std::pow(200e-6 * kG, 2),
             kK2 = std::pow(100e-6 * kG, 2);

TEST(NoiseStateSpace, FilterIsTheDenseGaussianDensityOfTheDifferences) {
  struct Case {
    RestNoiseParams p;
    RestTerms t;
  };
  // τ_c 0.3 s (30 samples): the Gauss–Markov term's correlation spans the 200 samples.
  for (const Case& c :
       {Case{params(kS2, 0, 1, kK2 * 100), {false, true}}, Case{params(kS2, kB2, 0.3, 0), {true, false}},
        Case{params(kS2, kB2, 0.3, kK2 * 100), {true, true}}}) {
    for (std::uint64_t trial : {1u, 2u}) {
      const auto y = simulate(trial, 200, kDt, c.p);
      const double want = dense_loglik(y, kDt, c.p);
      for (const bool steady : {false, true}) {
        const double got = rest_exact_loglik(y.data(), y.size(), kDt, c.p, c.t, steady);
        EXPECT_NEAR(got, want, 1e-9 * std::abs(want))
            << "gm " << c.t.gauss_markov << " rw " << c.t.random_walk << " steady " << steady;
      }
    }
  }
  // The likelihood is of the differences: a constant offset of the levels leaves it unchanged.
  auto y = simulate(3, 200, kDt, params(kS2, kB2, 0.3, kK2));
  const double l0 = rest_exact_loglik(y.data(), y.size(), kDt, params(kS2, kB2, 0.3, kK2), {true, true});
  for (auto& v : y) v -= 9.8;
  EXPECT_NEAR(rest_exact_loglik(y.data(), y.size(), kDt, params(kS2, kB2, 0.3, kK2), {true, true}), l0,
              1e-10 * std::abs(l0));
}

// A 600 s rest at 100 Hz: the shortcut (held gain once P settles) against the filter run to the end.
TEST(NoiseStateSpace, SteadyStateShortcutKeepsTheLikelihood) {
  const std::size_t n = 60001;
  for (const auto& [p, t] : {std::pair{params(kS2, 0, 1, kK2), RestTerms{false, true}},
                             std::pair{params(kS2, kB2, 5.0, kK2), RestTerms{true, true}}}) {
    const auto y = simulate(4, n, kDt, p);
    const double full = rest_exact_loglik(y.data(), n, kDt, p, t, false);
    const double fast = rest_exact_loglik(y.data(), n, kDt, p, t, true);
    EXPECT_NEAR(fast, full, 1e-9 * std::abs(full)) << "gm " << t.gauss_markov;
    EXPECT_NE(fast, full);  // the shortcut did run (bitwise equality would mean it never switched)
  }
}

// One long record at the recoverability row's settings (600 s, N 50 µg/√Hz, K 100 µg/s/√Hz):
// rest_noise_estimate's final fit is the exact maximum (a step in any log parameter lowers ℓ),
// and K̂ is within 4 sd of the truth (sd the bound at the truth, about 3.6 % of K here).
TEST(NoiseStateSpace, ExactFitRecoversKOnALongRecord) {
  const std::size_t n = 60001;
  const RestNoiseParams truth = params(kS2, 0, 1, kK2);
  const auto y = simulate(5, n, kDt, truth);
  const RestSpectrum s = rest_spectrum(y.data(), n, kDt);
  ASSERT_EQ(s.levels.size(), s.m + 1);
  const RestNoiseEstimate e = rest_noise_estimate(s, whittle_start(s, nullptr, nullptr, nullptr));
  ASSERT_TRUE(e.fit.terms.random_walk) << e.why_no_random_walk;
  ASSERT_FALSE(e.fit.terms.gauss_markov);
  ASSERT_TRUE(e.exact);
  const RestTerms t = e.fit.terms;
  const double at = rest_exact_loglik(s.levels.data(), s.levels.size(), kDt, e.fit.params, t);
  EXPECT_DOUBLE_EQ(at, e.exact_loglik);
  const Eigen::VectorXd th = rest_log_params(e.fit.params, t);
  for (Eigen::Index j = 0; j < th.size(); ++j)
    for (const double d : {-1e-3, 1e-3}) {
      Eigen::VectorXd tn = th;
      tn[j] += d;
      EXPECT_LT(
          rest_exact_loglik(s.levels.data(), s.levels.size(), kDt, rest_params_at(tn, t, e.fit.params), t),
          at)
          << "parameter " << j << " step " << d;
    }
  const double sd = std::sqrt(rest_bk_bound(truth, t, s.m, kDt)(0, 0));
  EXPECT_LT(sd / std::sqrt(kK2), 0.05);
  EXPECT_NEAR(std::sqrt(e.fit.params.rw_var_mps3sq_per_hz), std::sqrt(kK2), 4 * sd);
  EXPECT_NEAR(std::sqrt(e.fit.params.white_var_mps2sq / kS2), 1.0, 0.02);
}

// The bound of K with a walk (rest_bk_bound: spectral_information, S itself) against the exact
// Fisher information, E[score scoreᵀ] of the exact likelihood at the truth over R seeded records
// (score by central differences). 6,000 samples with K² ten times the row's keep its leakage
// ratio 2σ_w²/(m K²Δt) ≈ 8 %. The sd of K from R records has relative sampling sd about
// 1/√(2R) (1.1 % at R = 4000): the spectral bound within 3 of it; the Whittle information with
// S̄, whose leakage term the exact likelihood does not have, is about 7 % wider.
TEST(NoiseStateSpace, SpectralInformationIsTheExactInformation) {
  const std::size_t n = 6001;
  const int R = 4000;
  const RestNoiseParams p = params(kS2, 0, 1, 10 * kK2);
  const RestTerms t{false, true};
  const Eigen::VectorXd th = rest_log_params(p, t);
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (int r = 0; r < R; ++r) {
    const auto y = simulate(100 + static_cast<std::uint64_t>(r), n, kDt, p);
    Eigen::Vector2d score;
    for (Eigen::Index j = 0; j < 2; ++j) {
      Eigen::VectorXd a = th, b = th;
      a[j] += 1e-4, b[j] -= 1e-4;
      score[j] = (rest_exact_loglik(y.data(), n, kDt, rest_params_at(a, t, p), t) -
                  rest_exact_loglik(y.data(), n, kDt, rest_params_at(b, t, p), t)) /
                 2e-4;
    }
    C += score * score.transpose() / R;
  }
  const double exact = std::sqrt(rest_bk_covariance(p, t, C)(0, 0));
  const double spectral = std::sqrt(rest_bk_bound(p, t, n - 1, kDt)(0, 0));
  const double whittle = std::sqrt(rest_bk_covariance(p, t, whittle_information(p, t, n - 1, kDt))(0, 0));
  const double se = 1.0 / std::sqrt(2.0 * R);
  EXPECT_NEAR(spectral / exact, 1.0, 3 * se);
  EXPECT_GT(whittle / exact, 1.0 + 3 * se);
}

// spectral_information's derivatives against central differences of log S(ω_k), S written out
// here from the header of noise_spectrum.hpp (step 1e-5 in the log parameters: ~1e-10 truncation).
TEST(NoiseStateSpace, SpectralInformationIsTheOuterProductOfTheSpectrumsGradient) {
  const std::size_t m = 3000;
  const RestNoiseParams p0 = params(kS2, kB2, 0.5, kK2);
  const RestTerms all{true, true};
  const auto logS = [&](const Eigen::Vector4d& th, std::size_t k) {
    const double s2 = std::exp(th[0]), B2 = std::exp(th[1]), phi = std::exp(-kDt / std::exp(th[2]));
    const double w = 2 * 3.14159265358979323846 * static_cast<double>(k) / static_cast<double>(m);
    return std::log(2 * (1 - std::cos(w)) *
                        (s2 + B2 * (1 - phi * phi) / (1 + phi * phi - 2 * phi * std::cos(w))) +
                    std::exp(th[3]) * kDt);
  };
  const Eigen::Vector4d th0 = rest_log_params(p0, all);
  Eigen::Matrix4d want = Eigen::Matrix4d::Zero();
  for (std::size_t k = 1; k <= whittle_bins(m); ++k) {
    Eigen::Vector4d grad;
    for (int j = 0; j < 4; ++j) {
      Eigen::Vector4d a = th0, b = th0;
      a[j] += 1e-5, b[j] -= 1e-5;
      grad[j] = (logS(a, k) - logS(b, k)) / 2e-5;
    }
    want += grad * grad.transpose();
  }
  const Eigen::MatrixXd got = spectral_information(p0, all, m, kDt);
  ASSERT_EQ(got.rows(), 4);
  for (int a = 0; a < 4; ++a)
    for (int b = 0; b < 4; ++b)
      EXPECT_NEAR(got(a, b), want(a, b), 1e-6 * std::sqrt(want(a, a) * want(b, b))) << a << "," << b;
}

TEST(NoiseStateSpace, Errors) {
  std::vector<double> y(1, 0.0);
  EXPECT_THROW(rest_exact_loglik(y.data(), y.size(), kDt, params(kS2, 0, 1, kK2), {false, true}), Error);
  y.resize(10, 0.0);
  EXPECT_THROW(rest_exact_loglik(y.data(), y.size(), 0.0, params(kS2, 0, 1, kK2), {false, true}), Error);
  // A non-positive innovation variance is no likelihood.
  EXPECT_EQ(rest_exact_loglik(y.data(), y.size(), kDt, params(0, 0, 1, 0), {false, true}),
            -std::numeric_limits<double>::infinity());
}

}  // namespace
}  // namespace accelbench::calib
