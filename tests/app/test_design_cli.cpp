// `accelbench design` end to end: the outputs, --verify beside the prediction, the hand-held
// instructions, a designed schedule that calibrate takes, and an output directory that is
// replaced only by the same design.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_harness.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

namespace {

using harness::CliRun;
using harness::q;

// --verify: the Monte Carlo RMSE of the design is its predicted sd within the sampling error of
// 200 trials (relative se 1/√400 = 5 %; 4 se allowed per parameter).
void expect_verified(const json& design) {
  ASSERT_TRUE(design["design"].contains("rmse"));
  for (const auto& [name, pred] : design["design"]["predicted_sd"].items()) {
    const double rmse = design["design"]["rmse"][name].get<double>();
    EXPECT_NEAR(rmse / pred.get<double>(), 1.0, 4 * 0.05) << name;
  }
}

// The designed scenario simulates, and calibrate takes the designed schedule with `method`.
CliRun calibrate_designed(const fs::path& d, const std::string& method) {
  const CliRun sim =
      harness::run_cli("simulate " + q(d / "design" / "scenario.yaml") + " --out " + q(d / "sim"));
  EXPECT_EQ(sim.code, 0) << sim.output;
  return harness::run_cli("calibrate --data " + q(d / "sim" / "imu.csv") + " --schedule " +
                          q(d / "design" / "schedule.csv") + " --method " + method + " --no-plots --out " +
                          q(d / "cal"));
}

TEST(DesignCli, VerifiedDesignHandHeldAndCalibrateTakesItsSchedule) {
  const fs::path d = harness::fresh_test_dir("design", "cli");
  const std::string scenario = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";
  const std::string args =
      "design " + q(scenario) +
      " --set schedule.transition_s=4 --budget-s 140 --verify 200 --threads 2 --hand-held --out " +
      q(d / "design");
  const CliRun r = harness::run_cli(args);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("design for known_pose"));
  EXPECT_THAT(r.output, HasSubstr("by hand:"));
  EXPECT_THAT(r.output, HasSubstr("face up"));
  for (const char* f :
       {"schedule.csv", "scenario.yaml", "design.json", "instructions.txt", "verify/design/summary.json"})
    EXPECT_TRUE(fs::exists(d / "design" / f)) << f;

  const json j = json::parse(harness::slurp(d / "design" / "design.json"));
  expect_verified(j);
  const std::string best = j["best_preset"].get<std::string>();
  EXPECT_TRUE(fs::exists(d / "design" / "verify" / best / "summary.json")) << best;

  const CliRun cal = calibrate_designed(d, "known_pose");
  ASSERT_EQ(cal.code, 0) << cal.output;

  // The same design again replaces its outputs; another one is refused without --force and
  // leaves them as they were.
  const std::string before = harness::slurp(d / "design" / "design.json");
  const CliRun other = harness::run_cli("design " + q(scenario) + " --budget-s 100 --out " + q(d / "design"));
  EXPECT_NE(other.code, 0) << other.output;
  EXPECT_EQ(harness::slurp(d / "design" / "design.json"), before);
  const CliRun forced =
      harness::run_cli("design " + q(scenario) + " --budget-s 100 --force --out " + q(d / "design"));
  ASSERT_EQ(forced.code, 0) << forced.output;
  EXPECT_FALSE(fs::exists(d / "design" / "verify"));
  EXPECT_FALSE(fs::exists(d / "design" / "instructions.txt"));
}

TEST(DesignCli, TumbleDesignVerifiesAndCalibrateTakesItsSchedule) {
  // The tumble's count and dwell, verified at the means level: its Monte Carlo RMSE is the
  // predicted (sample-level) sd within the sampling error of 200 trials (4 se of 5 % per
  // parameter), and ieee1293_tumble calibrates the designed schedule's recording.
  const fs::path d = harness::fresh_test_dir("design", "tumble");
  const std::string scenario = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/ieee_tumble_12.yaml";
  const CliRun r = harness::run_cli("design " + q(scenario) +
                                    " --method ieee1293_tumble --budget-s 200 --verify 200 --threads 2 "
                                    "--fidelity means --no-plots --out " +
                                    q(d / "design"));
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("design for ieee1293_tumble"));
  EXPECT_THAT(r.output, HasSubstr("tumble_12"));
  const json j = json::parse(harness::slurp(d / "design" / "design.json"));
  ASSERT_TRUE(j["design"]["predicted_sd"].contains("K3_0"));
  // Verified at the means level, and its studies say so.
  EXPECT_EQ(j["verify_fidelity"], "means");
  EXPECT_EQ(json::parse(harness::slurp(d / "design" / "verify" / "design" / "summary.json"))["fidelity"],
            "means");
  expect_verified(j);
  const CliRun cal = calibrate_designed(d, "ieee1293_tumble");
  ASSERT_EQ(cal.code, 0) << cal.output;
  EXPECT_THAT(cal.output, HasSubstr("K3_0"));
}

TEST(DesignCli, BadTargetIsNamed) {
  const fs::path d = harness::fresh_test_dir("design", "bad");
  const std::string scenario = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";
  const CliRun r = harness::run_cli("design " + q(scenario) + " --target b0=0.5 --out " + q(d / "out"));
  EXPECT_NE(r.code, 0);
  EXPECT_THAT(r.output, HasSubstr("--target 'b0=0.5'"));
  EXPECT_FALSE(fs::exists(d / "out"));
}

}  // namespace
