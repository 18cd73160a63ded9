// stats::kth_smallest selects by the bits of the doubles; it must find exactly the value
// std::nth_element finds, for every rank, on data that exercise each of its paths: small inputs,
// one binade and many, ties, zeros, denormals, a single repeated value and a negative value
// (the fallback).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "accelbench/calib/stats.hpp"
#include "accelbench/model/rng.hpp"

namespace accelbench::calib {
namespace {

double reference(std::vector<double> v, std::size_t k) {
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

std::vector<std::vector<double>> cases() {
  model::RandomStream rng(7, 0, "kth_smallest");
  std::vector<std::vector<double>> out;
  for (const std::size_t n : {1, 2, 63, 64, 65, 100, 2326, 5000}) {
    std::vector<double> chi2(n), wide(n), ties(n);
    for (std::size_t j = 0; j < n; ++j) {
      const double z = rng.normal();
      chi2[j] = 1e-4 * (1.0 + 0.3 * z) * (1.0 + 0.3 * z);  // window variances: one binade or two
      wide[j] = std::exp(40.0 * rng.uniform() - 20.0);     // many binades
      ties[j] = std::floor(8.0 * rng.uniform()) * 0.25;    // eight values, zero among them
    }
    out.push_back(chi2);
    out.push_back(wide);
    out.push_back(ties);
  }
  std::vector<double> odd(300, 3.5);  // one value repeated
  out.push_back(odd);
  for (std::size_t j = 0; j < 100; ++j)
    odd[j] = std::numeric_limits<double>::denorm_min() * static_cast<double>(j);
  odd[150] = std::numeric_limits<double>::max();
  out.push_back(odd);
  odd[7] = -1.0;  // the fallback
  out.push_back(odd);
  return out;
}

TEST(KthSmallest, FindsWhatNthElementFindsAtEveryRank) {
  int checked = 0;
  for (const auto& v : cases()) {
    const std::size_t step = std::max<std::size_t>(1, v.size() / 97);
    for (std::size_t k = 0; k < v.size(); k += step) {
      std::vector<double> w = v;
      const double got = stats::kth_smallest(w, k);
      ASSERT_EQ(got, reference(v, k)) << "n " << v.size() << " k " << k;
      ++checked;
    }
    std::vector<double> w = v;
    ASSERT_EQ(stats::kth_smallest(w, v.size() - 1), reference(v, v.size() - 1)) << "n " << v.size();
  }
  EXPECT_GT(checked, 1500);  // the ranks above were all compared
}

}  // namespace
}  // namespace accelbench::calib
