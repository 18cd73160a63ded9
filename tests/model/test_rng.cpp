#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "accelbench/model/rng.hpp"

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

// Bit-exact first draws of one key. A change in pcg-cpp, Boost.Random's ziggurat or the key
// hash changes every simulated data set; this test makes that visible instead of silent.
TEST(Rng, GoldenValues) {
  RandomStream r(1, 0, "white", 0);
  const std::uint64_t u0 = r.next_u64();
  const double n0 = r.normal(), n1 = r.normal(), n2 = r.normal();
  const double v0 = r.uniform();
  if (std::getenv("ACCELBENCH_PRINT_GOLDEN"))
    std::printf("%#llxULL %a %a %a %a\n", static_cast<unsigned long long>(u0), n0, n1, n2, v0);
  EXPECT_EQ(u0, 0x6f6626f952e94e7cULL);
  EXPECT_EQ(n0, 0x1.148de5ebd3d99p+0);
  EXPECT_EQ(n1, 0x1.48183968d2d29p-2);
  EXPECT_EQ(n2, 0x1.1687cadaf0e55p-1);
  EXPECT_EQ(v0, 0x1.6c7128768be48p-1);
}
