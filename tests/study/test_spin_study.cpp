// spin_size_effect in a study: the truth family "spin" gives truth and bound, and the estimator
// meets them on scenarios/spin_size_effect.yaml (white noise).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "accelbench/sim/rig.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/spin_windows.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "support/accuracy_targets.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

const std::string kSpin = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/spin_size_effect.yaml";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "spin" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

TEST(SpinWindows, FollowThePlanOfTheSchedule) {
  const auto sc = study::load_scenario(kSpin);
  const sim::NominalSchedule nominal = sim::plan(sc.rig, sc.schedule, sc.seed);
  const auto w = study::spin_windows(sc.schedule, nominal);
  ASSERT_EQ(w.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    const auto& pose = nominal.poses[6 + k];
    EXPECT_EQ(w[k].start_ns, pose.dwell_end_ns + nominal.dt_ns);
    EXPECT_EQ(w[k].steady_start_ns - w[k].start_ns, 500'000'000);  // ramp_s = 0.5
    EXPECT_EQ(w[k].steady_end_ns - w[k].steady_start_ns, 6'000'000'000 - nominal.dt_ns);
    EXPECT_LT((*w[k].up_B - w[k].axis_B).norm(), 1e-12);
    // The next pose's move starts after the spin-down.
    if (6 + k + 1 < nominal.poses.size()) {
      EXPECT_LT(w[k].end_ns, nominal.poses[6 + k + 1].dwell_start_ns);
    }
  }
}

// Held by the simulator's truth: with the step's acceleration in the body axes of the step's
// start (not its middle), six of the nine parameters carried a bias of about one bound sd.
TEST(SpinSizeEffectAccuracy, MeetsTheBoundOnTheSpinScenario) {
  // N = 400 trials (the 2,000-trial figures are in docs/calibration.md). Targets: efficiency
  // ≤ 1.10, coverage of the 95 % intervals in [0.93, 0.97]. Sampling error at N: efficiency
  // (RMSE/CRLB) relative SE ≈ 1/√(2N) = 0.035, coverage binomial SE √(0.95·0.05/N) = 0.011;
  // each figure within 3 SE of its target, and efficiency not below 1 by more than 3 SE (the
  // bound would be wrong).
  const auto sc = study::load_scenario(kSpin);
  study::RunOptions o;
  o.trials = 400;
  o.threads = 2;
  o.out_dir = scratch("accuracy").string();
  o.plots = false;
  const auto r = study::run_study(sc, o);
  ASSERT_TRUE(r.complete);
  const int N = 400;
  const auto& m = r.summary["methods"]["spin_size_effect"];
  ASSERT_EQ(m["parameters"].size(), 9u);
  std::vector<std::string> names;
  for (const auto& [p, _] : m["parameters"].items()) names.push_back(p);
  accelbench::test::expect_on_target(m, names, N);
}

}  // namespace
