#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "accelbench/model/rng.hpp"
#include "accelbench/model/ziggurat_tables.hpp"

using accelbench::model::RandomStream;

TEST(Rng, SameKeySameSequence) {
  RandomStream a(7, 3, "white", 1), b(7, 3, "white", 1);
  for (int k = 0; k < 1000; ++k) {
    ASSERT_EQ(a.next_u64(), b.next_u64());
    ASSERT_EQ(a.normal(), b.normal());
    ASSERT_EQ(a.uniform(), b.uniform());
  }
}

TEST(Rng, FillMatchesSingleDraws) {
  RandomStream a(7, 3, "white", 1), b(7, 3, "white", 1);
  std::vector<double> block(777);
  a.fill_normal(block.data(), block.size());
  for (double v : block) ASSERT_EQ(v, b.normal());
  // And the state continues identically afterwards.
  EXPECT_EQ(a.next_u64(), b.next_u64());
  a.fill_uniform(block.data(), 10);
  for (int k = 0; k < 10; ++k) ASSERT_EQ(block[static_cast<std::size_t>(k)], b.uniform());
  a.fill_normal(block.data(), 10, 2.5);
  for (int k = 0; k < 10; ++k) ASSERT_EQ(block[static_cast<std::size_t>(k)], 2.5 * b.normal());
}

TEST(Rng, DifferentKeysDiffer) {
  const std::uint64_t ref = RandomStream(7, 3, "white", 1).next_u64();
  EXPECT_NE(ref, RandomStream(8, 3, "white", 1).next_u64());
  EXPECT_NE(ref, RandomStream(7, 4, "white", 1).next_u64());
  EXPECT_NE(ref, RandomStream(7, 3, "walk", 1).next_u64());
  EXPECT_NE(ref, RandomStream(7, 3, "white", 2).next_u64());
  // Swapping seed and trial must not collide either (the hash is not symmetric).
  EXPECT_NE(RandomStream(3, 7, "white", 1).next_u64(), ref);
}

TEST(Rng, NeighbouringStreamsAreUncorrelated) {
  // Correlation of n pairs from adjacent trials: sd 1/√n; 5 sd bound.
  const int n = 200000;
  RandomStream a(1, 0, "white", 0), b(1, 1, "white", 0);
  double s = 0;
  for (int k = 0; k < n; ++k) s += a.normal() * b.normal();
  EXPECT_LT(std::abs(s / n), 5.0 / std::sqrt(n));
}

TEST(Rng, NormalMomentsWithinSamplingError) {
  // n draws: mean has sd 1/√n, the sample variance sd √(2/n), fourth moment (3) sd √(96/n).
  // Bounds at 5 sd: a fixed seed cannot be flaky, and a broken sampler misses by far more.
  const std::size_t n = 1 << 21;
  std::vector<double> x(n);
  RandomStream(42, 0, "moments").fill_normal(x.data(), n);
  double s1 = 0, s2 = 0, s4 = 0;
  for (double v : x) {
    s1 += v;
    s2 += v * v;
    s4 += v * v * v * v;
  }
  const double dn = static_cast<double>(n);
  const double mean = s1 / dn, var = s2 / dn - mean * mean;
  EXPECT_LT(std::abs(mean), 5.0 / std::sqrt(dn));
  EXPECT_LT(std::abs(var - 1.0), 5.0 * std::sqrt(2.0 / dn));
  EXPECT_LT(std::abs(s4 / dn - 3.0), 5.0 * std::sqrt(96.0 / dn));
}

TEST(Rng, UniformMomentsWithinSamplingError) {
  // U[0,1): mean 1/2 with sd √(1/12n), variance 1/12 with sd √(1/180n).
  const std::size_t n = 1 << 20;
  RandomStream r(42, 0, "uniform");
  double s1 = 0, s2 = 0, lo = 1, hi = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double u = r.uniform();
    s1 += u;
    s2 += u * u;
    lo = std::min(lo, u);
    hi = std::max(hi, u);
  }
  const double dn = static_cast<double>(n);
  const double mean = s1 / dn, var = s2 / dn - mean * mean;
  EXPECT_LT(std::abs(mean - 0.5), 5.0 * std::sqrt(1.0 / (12.0 * dn)));
  EXPECT_LT(std::abs(var - 1.0 / 12.0), 5.0 * std::sqrt(1.0 / (180.0 * dn)));
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
}

// Bit-exact first draws of one key. A change in the engines, the ziggurat or its tables, or the
// key hash changes every simulated data set; this test makes that visible instead of silent.
TEST(Rng, GoldenValues) {
  RandomStream r(1, 0, "white", 0);
  const std::uint64_t u0 = r.next_u64();
  const double n0 = r.normal(), n1 = r.normal(), n2 = r.normal();
  const double v0 = r.uniform();
  if (std::getenv("ACCELBENCH_PRINT_GOLDEN"))
    std::printf("%#llxULL %a %a %a %a\n", static_cast<unsigned long long>(u0), n0, n1, n2, v0);
  EXPECT_EQ(u0, 0x14beb391e219eef8ULL);
  EXPECT_EQ(n0, 0x1.415223a34adcap+0);
  EXPECT_EQ(n1, -0x1.c5822f7ad6703p-11);
  EXPECT_EQ(n2, 0x1.0ce98aeb9818p+0);
  EXPECT_EQ(v0, 0x1.250bf6c0fe128p-4);
  // And a million normals, about 15,000 of them through the wedge test or the tail: FNV-1a over
  // their bytes, the same drawn by fill_normal in blocks of 777 and by normal() one at a time.
  const auto hash_of = [](bool blocks) {
    RandomStream s(1, 0, "golden-million", 0);
    std::vector<double> x(1'000'000);
    for (std::size_t done = 0; done < x.size(); done += 777) {
      const std::size_t n = std::min<std::size_t>(777, x.size() - done);
      if (blocks)
        s.fill_normal(x.data() + done, n);
      else
        for (std::size_t k = 0; k < n; ++k) x[done + k] = s.normal();
    }
    return accelbench::model::fnv1a64(
        std::string_view(reinterpret_cast<const char*>(x.data()), x.size() * sizeof(double)));
  };
  const std::uint64_t h = hash_of(true);
  if (std::getenv("ACCELBENCH_PRINT_GOLDEN")) std::printf("%#llxULL\n", static_cast<unsigned long long>(h));
  EXPECT_EQ(h, hash_of(false));
  EXPECT_EQ(h, 0x36f900cf3ed65675ULL);
}

// The ziggurat's tables (generated, ziggurat_tables.hpp) are what they say: edges falling from
// X[0] = V / f(R) through X[1] = R to X[256] = 0, F = f(X), and every layer of area V, the base
// strip with its tail and the cap included. An edge or a value wrong in its last digits would
// tilt the distribution by far less than the χ² test below can see; this sees it.
TEST(Rng, ZigguratTablesAreLayersOfEqualArea) {
  using namespace accelbench::model::ziggurat;
  const auto f = [](double x) { return std::exp(-0.5 * x * x); };
  EXPECT_EQ(kZigX[1], kZigR);
  EXPECT_EQ(kZigX[256], 0.0);
  EXPECT_EQ(kZigF[256], 1.0);
  EXPECT_NEAR(kZigX[0], kZigV / f(kZigR), 1e-15 * kZigX[0]);
  // The base strip and the tail: R f(R) + ∫_R^∞ f.
  EXPECT_NEAR(kZigR * f(kZigR) + std::sqrt(M_PI / 2.0) * std::erfc(kZigR / std::sqrt(2.0)), kZigV, 1e-15);
  for (int i = 0; i < 256; ++i) {
    EXPECT_GT(kZigX[i], kZigX[i + 1]) << i;
    // F is f of the exact edge; f of the rounded edge differs by x² times its rounding (2⁻⁵³
    // relative), and exp and the rounding of F add an ulp each.
    EXPECT_NEAR(kZigF[i], f(kZigX[i]), (kZigX[i] * kZigX[i] * 0x1p-53 + 0x1p-51) * kZigF[i]) << i;
    if (i >= 1) {
      EXPECT_NEAR(kZigX[i] * (kZigF[i + 1] - kZigF[i]), kZigV, 1e-13 * kZigV) << "layer " << i;
    }
  }
}

namespace {

// χ²(dof) upper quantile at 1 − 1e-6 (Wilson–Hilferty; z = 4.753), the bound of the goodness-of-
// fit tests below; a fixed seed cannot flake.
double chi2_bound(double dof) {
  const double z = 4.753, a = 2.0 / (9.0 * dof);
  return dof * std::pow(1.0 - a + z * std::sqrt(a), 3.0);
}

double normal_cdf(double x) { return 0.5 * std::erfc(-x / std::sqrt(2.0)); }

}  // namespace

TEST(RngSlow, NormalityOfOneHundredMillionDraws) {
  // Binned χ² against Φ: bins 0.05 wide on [−6, 6) and a tail bin each side, bins merged until
  // every one expects at least 1,000 draws (the χ² approximation then holds), 10⁸ draws in
  // blocks. The ziggurat's layers are 256 strips of the density, an error in one shows in the
  // bins it covers: a sampler 0.2 % too wide with 0.5 % of one bin's draws moved elsewhere gives
  // χ² ≈ 1,000 against the bound of 263 (tried).
  const std::size_t n = 100'000'000, block = 1 << 16;
  const double lo = -6.0, width = 0.05;
  const int bins = 240;
  std::vector<double> count(bins + 2, 0.0);  // [0]: x < lo, [bins + 1]: x ≥ 6
  std::vector<double> x(block);
  RandomStream r(2026, 0, "normality");
  double beyond4 = 0, beyond5 = 0;
  for (std::size_t done = 0; done < n; done += block) {
    r.fill_normal(x.data(), block);
    for (double v : x) {
      const double f = (v - lo) / width;
      const int b = f < 0 ? 0 : (f >= bins ? bins + 1 : static_cast<int>(f) + 1);
      count[static_cast<std::size_t>(b)] += 1.0;
      beyond4 += std::abs(v) > 4.0;
      beyond5 += std::abs(v) > 5.0;
    }
  }
  const double dn = static_cast<double>((n + block - 1) / block * block);
  std::vector<double> expect(bins + 2);
  expect[0] = dn * normal_cdf(lo);
  expect[bins + 1] = dn * normal_cdf(lo);
  for (int b = 0; b < bins; ++b)
    expect[static_cast<std::size_t>(b + 1)] =
        dn * (normal_cdf(lo + (b + 1) * width) - normal_cdf(lo + b * width));
  double chi2 = 0.0, e_acc = 0.0, o_acc = 0.0;
  int cells = 0;
  for (std::size_t b = 0; b < expect.size(); ++b) {
    e_acc += expect[b];
    o_acc += count[b];
    if (e_acc >= 1000.0 || b + 1 == expect.size()) {
      chi2 += (o_acc - e_acc) * (o_acc - e_acc) / e_acc;
      ++cells;
      e_acc = o_acc = 0.0;
    }
  }
  ASSERT_GT(cells, 150);
  EXPECT_LT(chi2, chi2_bound(cells - 1)) << cells << " cells";
  // The tails the ziggurat draws by its own algorithm: counts beyond 4 and 5 sd against their
  // binomial sd (5 sd allowed).
  const double p4 = 2.0 * normal_cdf(-4.0), p5 = 2.0 * normal_cdf(-5.0);
  EXPECT_NEAR(beyond4, dn * p4, 5.0 * std::sqrt(dn * p4));
  EXPECT_NEAR(beyond5, dn * p5, 5.0 * std::sqrt(dn * p5));
}

TEST(RngSlow, StreamsOfEveryKeyPartAreIndependent) {
  // Pairs of streams that differ in one part of the key (seed, trial, stream name, axis) and one
  // stream against itself at lags 1–8: the correlation of n pairs has sd 1/√n (5 sd allowed),
  // and the joint distribution of the pairs, binned 10 × 10 by the normal deciles, is the
  // product of its margins (χ² on 81 dof, bound at 1 − 1e-6).
  const std::size_t n = 4'000'000;
  const auto decile = [](double v) {
    static const double q[9] = {-1.2815516, -0.8416212, -0.5244005, -0.2533471, 0.0,
                                0.2533471,  0.5244005,  0.8416212,  1.2815516};
    return static_cast<int>(std::upper_bound(q, q + 9, v) - q);
  };
  const auto check = [&](const std::vector<double>& a, const std::vector<double>& b, const char* what) {
    double s = 0.0;
    std::vector<double> cell(100, 0.0);
    for (std::size_t k = 0; k < a.size(); ++k) {
      s += a[k] * b[k];
      cell[static_cast<std::size_t>(10 * decile(a[k]) + decile(b[k]))] += 1.0;
    }
    const double dn = static_cast<double>(a.size());
    EXPECT_LT(std::abs(s / dn), 5.0 / std::sqrt(dn)) << what;
    std::vector<double> ra(10, 0.0), rb(10, 0.0);
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) {
        ra[static_cast<std::size_t>(i)] += cell[static_cast<std::size_t>(10 * i + j)];
        rb[static_cast<std::size_t>(j)] += cell[static_cast<std::size_t>(10 * i + j)];
      }
    double chi2 = 0.0;
    for (int i = 0; i < 10; ++i)
      for (int j = 0; j < 10; ++j) {
        const double e = ra[static_cast<std::size_t>(i)] * rb[static_cast<std::size_t>(j)] / dn;
        const double o = cell[static_cast<std::size_t>(10 * i + j)];
        chi2 += (o - e) * (o - e) / e;
      }
    EXPECT_LT(chi2, chi2_bound(81.0)) << what;
  };
  const auto draws = [&](std::uint64_t seed, std::uint64_t trial, const char* stream, int axis) {
    std::vector<double> v(n);
    RandomStream(seed, trial, stream, axis).fill_normal(v.data(), n);
    return v;
  };
  const auto ref = draws(1, 0, "white", 0);
  check(ref, draws(2, 0, "white", 0), "seed");
  check(ref, draws(1, 1, "white", 0), "trial");
  check(ref, draws(1, 0, "instability", 0), "stream name");
  check(ref, draws(1, 0, "white", 1), "axis");
  check(ref, draws(0, 1, "white", 0), "seed and trial swapped");
  for (std::size_t lag = 1; lag <= 8; ++lag) {
    const std::vector<double> a(ref.begin(), ref.end() - static_cast<std::ptrdiff_t>(lag));
    const std::vector<double> b(ref.begin() + static_cast<std::ptrdiff_t>(lag), ref.end());
    check(a, b, ("lag " + std::to_string(lag)).c_str());
  }
}
