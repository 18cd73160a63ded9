// Seeded Monte Carlo of known_pose_thermal on the shipped thermal scenarios: efficiency against
// the bound of its own measurement model and coverage of its 95 % intervals. Slow suite (the
// sanitizer stage skips it): about 10 s in Release on 2 cores (2,000 trials of each).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "cli_harness.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

// N trials. Efficiency = RMSE/CRLB has relative SE ≈ 1/√(2N); coverage has binomial SE
// √(0.95·0.05/N). Each figure must meet its target (efficiency ≤ 1.10, coverage in [0.93, 0.97])
// within 3 SE, and efficiency must not be below 1 by more than 3 SE (a wrong bound).
void check_study(const std::string& scenario, int N) {
  const auto sc = study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + scenario);
  study::RunOptions o;
  o.trials = N;
  o.threads = 2;
  o.out_dir = harness::fresh_test_dir("thermal_mc", scenario).string();
  o.plots = false;
  o.methods = {"known_pose_thermal"};
  const auto r = study::run_study(sc, o);
  ASSERT_TRUE(r.complete);
  const double se_eff = 1.0 / std::sqrt(2.0 * N), se_cov = std::sqrt(0.95 * 0.05 / N);
  const auto& m = r.summary["methods"]["known_pose_thermal"];
  EXPECT_EQ(m["failures"], 0) << scenario;
  ASSERT_EQ(m["parameters"].size(), 18u) << scenario;
  for (const auto& [p, pj] : m["parameters"].items()) {
    ASSERT_TRUE(pj["efficiency"].is_number()) << scenario << " " << p;
    const double eff = pj["efficiency"].get<double>(), cov = pj["coverage95"].get<double>();
    EXPECT_LE(eff, 1.10 + 3 * se_eff * eff) << scenario << " " << p;
    EXPECT_GE(eff, 1.0 - 3 * se_eff) << scenario << " " << p;
    EXPECT_GE(cov, 0.93 - 3 * se_cov) << scenario << " " << p;
    EXPECT_LE(cov, 0.97 + 3 * se_cov) << scenario << " " << p;
  }
}

}  // namespace

TEST(ThermalMonteCarloSlow, ChamberRecoversTbAndTsfAtTheBound) { check_study("thermal_chamber.yaml", 2000); }

TEST(ThermalMonteCarloSlow, WarmUpRampRecoversTbAndTsfAtTheBound) {
  check_study("temperature_ramp.yaml", 2000);
}
