// known_pose_gls and orientation_free_gls in a study: the linear family's whole-noise bound
// (bias instability, random walk, anti-alias filter, quantization) is a bound for them, they meet
// it, on the shipped coloured-noise scenarios.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "support/accuracy_targets.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "gls" / name;
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// N = 300 trials (the 2,000-trial figures are in docs/calibration.md). Targets: efficiency ≤ 1.10,
// coverage of the 95 % intervals in [0.93, 0.97]; sampling error at N: efficiency relative SE
// 1/√(2N) = 0.041, coverage √(0.95·0.05/N) = 0.013; each within 3 SE of its target, and
// efficiency not below 1 by more than 3 SE (the bound would be wrong).
void expect_gls_on_target(const std::string& scenario) {
  const auto sc =
      study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/" + scenario + ".yaml",
                           {"calibration.estimate_noise=false"});
  study::RunOptions o;
  const int N = 300;
  o.trials = N;
  o.threads = 2;
  o.out_dir = scratch(scenario).string();
  o.plots = false;
  const auto r = study::run_study(sc, o);
  ASSERT_TRUE(r.complete);
  for (const std::string method : {"known_pose_gls", "orientation_free_gls"}) {
    SCOPED_TRACE(scenario + " " + method);
    ASSERT_TRUE(r.summary["crlb"]["methods"][method]["is_bound"].get<bool>());
    const auto& m = r.summary["methods"][method];
    std::vector<std::string> names;
    for (const auto& [p, _] : m["parameters"].items()) names.push_back(p);
    ASSERT_GE(names.size(), 9u);
    accelbench::test::expect_on_target(m, names, N);
  }
}

}  // namespace

TEST(GlsAccuracySlow, TacticalGradeMeetsTheWholeNoiseBound) { expect_gls_on_target("tactical_grade"); }

TEST(GlsAccuracySlow, ConsumerMemsMeetsTheWholeNoiseBound) { expect_gls_on_target("consumer_mems"); }
