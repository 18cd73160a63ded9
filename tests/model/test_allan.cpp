#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/allan.hpp"
#include "accelbench/model/rng.hpp"

using namespace accelbench;
using namespace accelbench::model;

namespace {

// Readings of a still sensor (zero specific force) with the given noise, axis 0 only.
std::vector<double> noise_axis0(const Stochastic& noise, double rate_hz, double duration_s,
                                std::uint64_t seed) {
  SensorParams p;
  p.noise = noise;
  p.acq.sample_rate_hz = rate_hz;
  MotionSeries m;
  m.dt_ns = static_cast<std::int64_t>(std::llround(1e9 / rate_hz));  // physics rate = sample rate
  m.f_B_mps2.assign(static_cast<std::size_t>(duration_s * rate_hz), Vec3::Zero());
  const Readings r = simulate_readings(p, m, {seed, 0});
  std::vector<double> y(r.size());
  for (std::size_t k = 0; k < r.size(); ++k) y[k] = r.y_mps2[k](0);
  return y;
}

Stochastic only_axis0(double N, double B, double tau, double K) {
  Stochastic s;
  s.noise_density_mps2_rthz(0) = N;
  s.bias_instability_mps2(0) = B;
  s.bias_instability_tau_s(0) = tau;
  s.random_walk_mps3_rthz(0) = K;
  return s;
}

bool verbose() { return std::getenv("ACCELBENCH_ALLAN_VERBOSE") != nullptr; }

void expect_within(const std::optional<double>& got, double truth, double rel, const char* what, double rate,
                   std::uint64_t seed) {
  ASSERT_TRUE(got.has_value()) << what << " not seen at " << rate << " Hz, seed " << seed;
  if (verbose())
    std::printf("%-8s %5.0f Hz seed %llu: rel error %+.4f\n", what, rate, (unsigned long long)seed,
                *got / truth - 1);
  EXPECT_NEAR(*got / truth, 1.0, rel) << what << " at " << rate << " Hz, seed " << seed;
}

const std::uint64_t kSeeds[] = {1, 2, 3, 4, 5};
const double kRates[] = {100.0, 400.0};

}  // namespace

TEST(Allan, WhiteNoiseIsExactOnAConstantAndScalesAsOneOverRootTau) {
  const std::vector<double> flat(1000, 9.80665);
  const AllanCurve c0 = allan_deviation(flat, 100.0);
  for (double a : c0.adev) EXPECT_LT(a, 1e-12);
  // A deterministic alternating series ±1: at m = 1 the second difference is ±2·... by hand:
  // block means of one sample differ by 2 → σ² = ½·4 = 2; at even m block means are equal → 0.
  std::vector<double> alt(1024);
  for (std::size_t k = 0; k < alt.size(); ++k) alt[k] = (k % 2) ? 1.0 : -1.0;
  const AllanCurve c1 = allan_deviation(alt, 10.0);
  EXPECT_EQ(c1.m[0], 1u);
  EXPECT_NEAR(c1.adev[0], std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(c1.adev[1], 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(c1.tau_s[1], 0.2);
  EXPECT_EQ(c1.m.back(), 256u);  // octaves up to n/4
}

TEST(Allan, WhiteNoiseSlopeIsMinusOneHalfWithinItsError) {
  // The 1/√τ scaling the test above names, on generated white noise: per seed, the weighted
  // least-squares slope of ln σ against ln τ over the octaves with rel_error ≤ 5 % (weights
  // 1/rel_error²; σ's relative error is the error of ln σ). The octaves share samples, so the
  // per-seed slope's error is taken from its spread over S = 20 seeds, not from the fit: the
  // mean slope must be −1/2 within 4 sd/√S, and that sd must be small enough (< 0.02) for the
  // check to mean something. Caught when broken: σ² normalised by 2m(n−2m+1) instead of
  // 2m²(n−2m+1) (slope 0), τ = (m − 1)/f_s (slope bends at small m), a slope of −0.45
  // (a 10 % error in the exponent is 25 sd here).
  const int S = 20;
  std::vector<double> slope;
  for (int seed = 1; seed <= S; ++seed) {
    const auto y = noise_axis0(only_axis0(1e-3, 0, 0, 0), 100.0, 200, static_cast<std::uint64_t>(seed));
    const AllanCurve c = allan_deviation(y, 100.0);
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    int used = 0;
    for (std::size_t k = 0; k < c.m.size(); ++k) {
      if (c.rel_error[k] > 0.05) continue;
      const double w = 1 / (c.rel_error[k] * c.rel_error[k]), x = std::log(c.tau_s[k]),
                   v = std::log(c.adev[k]);
      sw += w;
      sx += w * x;
      sy += w * v;
      sxx += w * x * x;
      sxy += w * x * v;
      ++used;
    }
    ASSERT_GE(used, 6) << "seed " << seed;
    slope.push_back((sw * sxy - sx * sy) / (sw * sxx - sx * sx));
  }
  double mean = 0, var = 0;
  for (double s : slope) mean += s / S;
  for (double s : slope) var += (s - mean) * (s - mean) / (S - 1);
  const double sd = std::sqrt(var);
  if (verbose()) std::printf("white-noise Allan slope: mean %+.5f, sd over seeds %.5f\n", mean, sd);
  EXPECT_LT(sd, 0.02);
  EXPECT_NEAR(mean, -0.5, 4 * sd / std::sqrt(static_cast<double>(S)));
}

TEST(Allan, FitReadsAnExactCurve) {
  // σ² = N²/τ + (0.664 B)² + K² τ/3 sampled on a fine grid with tiny errors.
  const double N = 1e-3, B = 2e-4, K = 1e-6;
  AllanCurve c;
  c.sample_rate_hz = 100;
  c.n = 1'000'000'000;
  for (int k = 0; k < 30 * 8; ++k) {
    const std::size_t m = static_cast<std::size_t>(std::llround(std::exp2(k / 8.0)));
    if (!c.m.empty() && m == c.m.back()) continue;
    const double tau = static_cast<double>(m) / 100.0;
    c.m.push_back(m);
    c.tau_s.push_back(tau);
    c.adev.push_back(std::sqrt(N * N / tau + std::pow(0.664 * B, 2) + K * K * tau / 3));
    c.rel_error.push_back(1 / std::sqrt(2.0 * (1e9 / static_cast<double>(m) - 1)));
  }
  const NoiseFit f = fit_noise(c);
  ASSERT_TRUE(f.white_noise_density && f.bias_instability && f.random_walk);
  EXPECT_NEAR(*f.white_noise_density / N, 1.0, 0.01);
  EXPECT_NEAR(*f.bias_instability / B, 1.0, 0.01);
  EXPECT_NEAR(*f.random_walk / K, 1.0, 0.01);
  EXPECT_FALSE(f.gauss_markov_sd);
}

// Allan deviation of generated noise recovers the model's N, σ_GM (with τ_c) and K, each in
// its own τ region, at every seed and both sample rates. Record lengths: the coefficient's
// region must hold points with rel_error ≲ 2 % (see each test). Tolerances: about 5 × the rms
// relative error observed over the 10 (seed, rate) cases of each test (ACCELBENCH_ALLAN_VERBOSE
// prints them), rounded up; where that would be looser than the earlier 10 % the 10 % stays
// (τ_c: rms 3.2 %, K(+N): rms 1.9 %).
TEST(Allan, RecoversWhiteNoiseDensity) {
  // 500 s: the white run starts at m = 1 (rel_error ≈ 0.3 % at 100 Hz).
  const double N = 1e-3;
  for (double rate : kRates)
    for (std::uint64_t seed : kSeeds) {
      const auto y = noise_axis0(only_axis0(N, 0, 0, 0), rate, 500, seed);
      const NoiseFit f = fit_noise(allan_deviation(y, rate));
      expect_within(f.white_noise_density, N, 0.01, "N", rate, seed);  // rms 0.16 %
      EXPECT_FALSE(f.random_walk) << "pure white noise shows no +1/2 region";
      EXPECT_FALSE(f.bias_instability);
      EXPECT_FALSE(f.gauss_markov_sd);
    }
}

TEST(Allan, RecoversRandomWalk) {
  // Random walk alone: slope +1/2 from the first m ≥ 8 point (rel_error ≈ 0.6 % at 100 Hz).
  const double K = 1e-4;
  for (double rate : kRates)
    for (std::uint64_t seed : kSeeds) {
      const auto y = noise_axis0(only_axis0(0, 0, 0, K), rate, 1000, seed);
      const NoiseFit f = fit_noise(allan_deviation(y, rate));
      expect_within(f.random_walk, K, 0.03, "K", rate, seed);  // rms 0.54 %
      EXPECT_FALSE(f.white_noise_density);
    }
}

TEST(Allan, RecoversGaussMarkovInstabilityAndCorrelationTime) {
  // Small white noise plus a Gauss–Markov bias (σ_GM = B, τ_c = 1 s). The peak is at 1.9 s;
  // 4000 s gives n/m ≈ 2100 there (rel_error ≈ 1.5 %) and the joint fit uses the whole bump.
  const double N = 2e-4, B = 2e-3, tau_c = 1.0;
  for (double rate : kRates)
    for (std::uint64_t seed : kSeeds) {
      const auto y = noise_axis0(only_axis0(N, B, tau_c, 0), rate, 4000, seed);
      const NoiseFit f = fit_noise(allan_deviation(y, rate, 4));
      expect_within(f.gauss_markov_sd, B, 0.06, "B_GM", rate, seed);          // rms 1.1 %
      expect_within(f.gauss_markov_tau_s, tau_c, 0.10, "tau_c", rate, seed);  // rms 3.2 %
      expect_within(f.white_noise_density, N, 0.01, "N(+GM)", rate, seed);    // rms 0.14 %
      EXPECT_FALSE(f.random_walk) << "the rise of a bump is not a random walk";
      EXPECT_FALSE(f.bias_instability);
    }
}

TEST(Allan, RecoversWhiteAndRandomWalkTogether) {
  // N and K with crossover at τ = 3 N²/K² = 0.33 s: the white run covers m = 1.. (τ ≲ 0.05 s),
  // the +1/2 run starts near 3 s; 5000 s gives n/m ≥ 500 up to 10 s (rel_error ≤ 3 %).
  const double N = 1e-3, K = 3e-3;
  for (double rate : kRates)
    for (std::uint64_t seed : kSeeds) {
      const auto y = noise_axis0(only_axis0(N, 0, 0, K), rate, 5000, seed);
      const NoiseFit f = fit_noise(allan_deviation(y, rate));
      expect_within(f.white_noise_density, N, 0.005, "N(+K)", rate, seed);  // rms 0.06 %
      expect_within(f.random_walk, K, 0.10, "K(+N)", rate, seed);           // rms 1.9 %
      EXPECT_FALSE(f.bias_instability) << "a bare crossover is not a floor";
    }
}

TEST(Allan, TooShortARecordLeavesCoefficientsUnseen) {
  // Crossover at 3 s but only 10 s of data (m ≤ n/4 → τ ≤ 2.5 s): K cannot be seen.
  const auto y = noise_axis0(only_axis0(1e-3, 0, 0, 1e-3), 100, 10, 1);
  const NoiseFit f = fit_noise(allan_deviation(y, 100));
  EXPECT_TRUE(f.white_noise_density);
  EXPECT_FALSE(f.random_walk);
  EXPECT_THROW(allan_deviation(std::vector<double>(5, 0.0), 100.0), Error);
}

TEST(Allan, PerAxisFromReadings) {
  SensorParams p;
  p.noise.noise_density_mps2_rthz = Vec3(1e-3, 2e-3, 4e-3);
  MotionSeries m;
  m.f_B_mps2.assign(1'000'000, Vec3(0, 0, 9.80665));  // gravity on z: removed with the mean
  const auto curves = allan_deviation(simulate_readings(p, m, {7, 0}));
  for (int i = 0; i < 3; ++i) {
    const NoiseFit f = fit_noise(curves[static_cast<std::size_t>(i)]);
    ASSERT_TRUE(f.white_noise_density);
    EXPECT_NEAR(*f.white_noise_density / p.noise.noise_density_mps2_rthz(i), 1.0, 0.10);
  }
}

namespace {

// The defining formula over the whole array of cumulative sums (the header's equation as first
// implemented): allan_deviation rebuilds S tile by tile instead and must match it to the bit.
std::vector<double> whole_array_adev(const std::vector<double>& y, int points_per_octave) {
  const std::size_t n = y.size();
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) mean += y[k];
  mean /= static_cast<double>(n);
  std::vector<double> S(n + 1);
  S[0] = 0.0;
  for (std::size_t k = 0; k < n; ++k) S[k + 1] = S[k] + (y[k] - mean);
  std::vector<double> adev;
  std::size_t last = 0;
  for (int step = 0;; ++step) {
    const auto m =
        static_cast<std::size_t>(std::llround(std::exp2(static_cast<double>(step) / points_per_octave)));
    if (m > n / 4) break;
    if (m == last) continue;
    last = m;
    const std::size_t terms = n - 2 * m + 1;
    double acc = 0.0;
    for (std::size_t j = 0; j < terms; ++j) {
      const double d = S[j + 2 * m] - 2.0 * S[j + m] + S[j];
      acc += d * d;
    }
    const double dm = static_cast<double>(m);
    adev.push_back(std::sqrt(acc / (2.0 * dm * dm * static_cast<double>(terms))));
  }
  return adev;
}

// White noise plus a slow drift (large cumulative sums, where a re-associated sum would differ).
std::vector<double> drifting_series(std::size_t n, std::uint64_t seed) {
  RandomStream rng(seed, 0, "allan-test");
  std::vector<double> y(n);
  for (std::size_t k = 0; k < n; ++k) y[k] = 9.80665 + 1e-6 * static_cast<double>(k) + 0.02 * rng.normal();
  return y;
}

}  // namespace

TEST(Allan, TiledSumsAreTheWholeArrayFormulaToTheBit) {
  // n/4 above the tile (8192 terms): both the shared rebuild (m <= tile) and the far segments
  // (m > tile, from checkpoints not on a tile boundary) are used; n not a multiple of either.
  for (const std::size_t n : {std::size_t{8}, std::size_t{1001}, std::size_t{100'003}}) {
    const std::vector<double> y = drifting_series(n, 11 + n);
    const AllanCurve c = allan_deviation(y, 200.0, 4);
    const std::vector<double> ref = whole_array_adev(y, 4);
    ASSERT_EQ(c.adev.size(), ref.size()) << n << " samples";
    for (std::size_t k = 0; k < ref.size(); ++k)
      EXPECT_EQ(c.adev[k], ref[k]) << n << " samples, m = " << c.m[k];
  }
}

TEST(ParallelDeterminism, AllanOfALongRecordIsTheWholeArrayFormulaPerAxis) {
  // Past 2^20 samples two threads take alternate cluster sizes; each axis a lane of its own.
  const std::size_t n = (std::size_t{1} << 20) + 77;
  Readings r;
  r.sample_rate_hz = 100.0;
  std::array<std::vector<double>, 3> axis;
  for (int i = 0; i < 3; ++i)
    axis[static_cast<std::size_t>(i)] = drifting_series(n, 100 + static_cast<std::uint64_t>(i));
  for (std::size_t k = 0; k < n; ++k) r.y_mps2.emplace_back(axis[0][k], axis[1][k], axis[2][k]);
  const auto curves = allan_deviation(r, 2);
  for (std::size_t i = 0; i < 3; ++i) {
    const std::vector<double> ref = whole_array_adev(axis[i], 2);
    ASSERT_EQ(curves[i].adev.size(), ref.size());
    for (std::size_t k = 0; k < ref.size(); ++k)
      EXPECT_EQ(curves[i].adev[k], ref[k]) << "axis " << i << ", m = " << curves[i].m[k];
  }
}
