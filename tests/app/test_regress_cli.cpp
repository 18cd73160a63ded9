// accelbench regress through the command line: each exit code (0 nothing worse, 1 bad input,
// 3 worse, 4 pairing broken) and --update (refuses an existing baseline without --overwrite,
// leaves nothing but the baseline behind).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_harness.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;

namespace {

using harness::q;
const std::string kScenario = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";
const std::string kShipped =
    std::string(ACCELBENCH_SOURCE_DIR) + "/tests/baselines/regress_dodecahedron.json";

harness::CliRun regress(const std::string& baseline, const std::string& extra) {
  return harness::run_cli("regress " + q(kScenario) + " --baseline " + q(baseline) + " --threads 2 " + extra);
}

}  // namespace

TEST(RegressCli, ShippedBaselinePassesUnchangedAndFailsForALongerTrim) {
  auto r = regress(kShipped, "");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("paired comparison"));
  EXPECT_THAT(r.output, HasSubstr("nothing worse"));
  r = regress(kShipped, "--set calibration.detector.trim_s=0.3");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("rmse ratio"));
}

namespace {
/// A fresh 20-trial baseline of the dodecahedron, written by --update.
std::string small_baseline(const std::string& name) {
  const fs::path d = harness::fresh_test_dir("regress", name);
  const std::string base = (d / "b.json").string();
  const auto r = regress(base, "--update --trials 20");
  EXPECT_EQ(r.code, 0) << r.output;
  return base;
}
}  // namespace

TEST(RegressCli, UpdateWritesTheBaselineAndRefusesToOverwriteWithoutTheFlag) {
  const std::string base = small_baseline("update");
  const auto b = nlohmann::json::parse(harness::slurp(base));
  EXPECT_EQ(b["accelbench_regression_baseline"], 2);
  EXPECT_EQ(b["scenarios"]["seed_3d_dodecahedron"]["methods"]["known_pose"]["trial_errors"]["b0"].size(),
            20u);
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(fs::path(base).parent_path()))
    files.push_back(e.path().filename().string());
  EXPECT_EQ(files, std::vector<std::string>{"b.json"});  // written in place of a temporary, no leftovers

  const std::string before = harness::slurp(base);
  auto r = regress(base, "--update --trials 20 --set calibration.detector.trim_s=1.2");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("--overwrite"));
  EXPECT_EQ(harness::slurp(base), before);
  r = regress(base, "--update --overwrite --trials 20 --set calibration.detector.trim_s=1.2");
  EXPECT_EQ(r.code, 0) << r.output;
  EXPECT_NE(harness::slurp(base), before);
  r = regress(base, "--set calibration.detector.trim_s=1.2");  // the new baseline is the reference
  EXPECT_EQ(r.code, 0) << r.output;
}

TEST(RegressCli, ExitCodesForPassWorseAndBrokenPairing) {
  const std::string base = small_baseline("codes");
  auto r = regress(base, "");  // the baseline's 20 trials and seed
  EXPECT_EQ(r.code, 0) << r.output;
  r = regress(base, "--set calibration.detector.trim_s=1.2");
  EXPECT_EQ(r.code, 3) << r.output;
  r = regress(base, "--set schedule.dwell_s=5.5");
  EXPECT_EQ(r.code, 4) << r.output;
  EXPECT_THAT(r.output, HasSubstr("pairing broken"));
}

// One method's pairing broken does not hide another's paired regression: the baseline's
// noise-method errors reversed in trial order (no longer this build's draws) and its known_pose
// errors halved (so this build's are twice as large) give 3, naming both.
TEST(RegressCli, AWorseMethodIsWorseWhenAnotherMethodsPairingBroke) {
  const std::string base = small_baseline("mixed");
  auto b = nlohmann::ordered_json::parse(harness::slurp(base));
  auto& methods = b["scenarios"]["seed_3d_dodecahedron"]["methods"];
  ASSERT_TRUE(methods.contains("noise"));
  for (auto& [name, row] : methods["noise"]["trial_errors"].items()) std::reverse(row.begin(), row.end());
  for (auto& [name, row] : methods["known_pose"]["trial_errors"].items())
    for (auto& v : row)
      if (v.is_number()) v = 0.5 * v.get<double>();
  std::ofstream(base) << b.dump();
  const auto r = regress(base, "");
  EXPECT_EQ(r.code, 3) << r.output;
  EXPECT_THAT(r.output, HasSubstr("noise: pairing broken"));
  EXPECT_THAT(r.output, HasSubstr("the others' findings below stand"));
  EXPECT_THAT(r.output, HasSubstr("known_pose"));
}

TEST(RegressCli, HostileBaselineIsBadInputNamingFileAndKey) {
  const fs::path d = harness::fresh_test_dir("regress", "hostile");
  auto b = nlohmann::ordered_json::parse(harness::slurp(kShipped));
  b["scenarios"]["seed_3d_dodecahedron"]["methods"]["orientation_free"]["truth_sum"][5] = true;
  const std::string path = (d / "b.json").string();
  std::ofstream(path) << b.dump();
  const auto r = regress(path, "");
  EXPECT_EQ(r.code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr(path));
  EXPECT_THAT(r.output, HasSubstr("methods.orientation_free.truth_sum[5]"));
}
