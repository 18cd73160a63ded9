// calibrate --method spin_size_effect on a simulated recording with spin segments: the rate from
// the recording's gyro columns, the lever arm and size effect within their standard errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_harness.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

namespace {

using harness::CliRun;
using harness::q;

TEST(SpinCli, CalibrateRecoversLeverArmAndSizeEffectFromASimulatedRecording) {
  const fs::path d = harness::fresh_test_dir("cmd", "spin");
  const std::string sc = (fs::path(ACCELBENCH_SOURCE_DIR) / "scenarios" / "spin_size_effect.yaml").string();
  const CliRun sim = harness::run_cli("simulate " + q(sc) + " --out " + q(d.string()) + " --trial 0");
  ASSERT_EQ(sim.code, 0) << sim.output;
  const CliRun cal =
      harness::run_cli("calibrate --data " + q((d / "imu.csv").string()) + " --schedule " + q(sc) +
                       " --method spin_size_effect --out " + q((d / "calib").string()));
  ASSERT_EQ(cal.code, 0) << cal.output;
  EXPECT_THAT(cal.output, HasSubstr("rate from gyro"));  // imu.csv carries the body rate
  std::ifstream f(d / "calib" / "spin_size_effect.json");
  const json r = json::parse(f);
  // The scenario's mounting.lever_arm_m and size_effect_m (the x axis's row is zero).
  const std::vector<std::pair<std::string, double>> truth = {
      {"lever_x", 0.09},    {"lever_y", -0.03},  {"lever_z", 0.05},
      {"size_y_x", 0.004},  {"size_y_y", 0.010}, {"size_y_z", -0.003},
      {"size_z_x", -0.006}, {"size_z_y", 0.002}, {"size_z_z", 0.008}};
  // Seeded (trial 0 is fixed): nine parameters within 4 standard errors (P ≈ 0.9994 each for a
  // correct estimator and covariance).
  for (const auto& [name, t] : truth) {
    ASSERT_TRUE(r["parameters"].contains(name)) << name << "\n" << r.dump(2);
    const double est = r["parameters"][name], se = r["std_errors"][name];
    EXPECT_GT(se, 0.0) << name;
    EXPECT_LT(se, 1e-3) << name;  // the spins see every component well (0.1 mm class)
    EXPECT_LT(std::abs(est - t), 4 * se) << name << " est " << est << " truth " << t << " se " << se;
  }
  EXPECT_EQ(r["parameter_units"]["lever_x"], "m");
}

TEST(SpinCli, WithoutSpinsInTheScheduleTheMethodFailsByName) {
  const fs::path d = harness::fresh_test_dir("cmd", "spin_none");
  const std::string sc =
      (fs::path(ACCELBENCH_SOURCE_DIR) / "scenarios" / "seed_3d_dodecahedron.yaml").string();
  ASSERT_EQ(harness::run_cli("simulate " + q(sc) + " --out " + q(d.string()) + " --trial 0").code, 0);
  const CliRun cal =
      harness::run_cli("calibrate --data " + q((d / "imu.csv").string()) + " --schedule " + q(sc) +
                       " --method spin_size_effect --out " + q((d / "calib").string()));
  EXPECT_THAT(cal.output, HasSubstr("spin_size_effect"));
  EXPECT_THAT(cal.output, HasSubstr("no spins"));
}

}  // namespace
