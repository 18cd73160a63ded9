#pragma once
// The accuracy targets of a Monte Carlo study's method, as the accuracy tests check them.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace accelbench::test {

/// No failures, and per parameter: efficiency ≤ 1.10 and coverage in [0.93, 0.97], each within
/// 3 sampling SE at N trials (efficiency 1/√(2N) relative, coverage √(0.95·0.05/N)); an
/// efficiency below 1 by more than 3 SE would mean the bound is wrong.
inline void expect_on_target(const nlohmann::json& m, const std::vector<std::string>& names, int N) {
  const double se_eff = 1.0 / std::sqrt(2.0 * N), se_cov = std::sqrt(0.95 * 0.05 / N);
  EXPECT_EQ(m["failures"], 0);
  for (const auto& p : names) {
    const auto& pj = m["parameters"][p];
    ASSERT_TRUE(pj["efficiency"].is_number()) << p;
    const double eff = pj["efficiency"].get<double>(), cov = pj["coverage95"].get<double>();
    EXPECT_LE(eff, 1.10 + 3 * se_eff * eff) << p;
    EXPECT_GE(eff, 1.0 - 3 * se_eff) << p;
    EXPECT_GE(cov, 0.93 - 3 * se_cov) << p;
    EXPECT_LE(cov, 0.97 + 3 * se_cov) << p;
  }
}

}  // namespace accelbench::test
