// `accelbench calibrate --method noise --antialias`: a record simulated from consumer_mems (its
// order-2 filter at 40 Hz, 1 kHz physics, 100 Hz out) gives the injected density when the filter
// is given, a note naming the option when it is not, and a clear refusal of a filter that does
// not fit the file, before --out is made.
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
using ::testing::Not;

namespace {

using harness::CliRun;
using harness::q;

TEST(AntialiasCli, WhitenedDensityAndNoteAndRefusal) {
  const fs::path d = harness::fresh_test_dir("antialias", "consumer");
  const std::string scenario = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/consumer_mems.yaml";
  const CliRun sim = harness::run_cli("simulate " + q(scenario) + " --out " + q(d / "sim"));
  ASSERT_EQ(sim.code, 0) << sim.output;
  const std::string data = " --data " + q(d / "sim" / "imu.csv") + " --method noise --no-plots";

  const CliRun with = harness::run_cli("calibrate" + data + " --antialias 2,40,1000 --out " + q(d / "with"));
  ASSERT_EQ(with.code, 0) << with.output;
  EXPECT_THAT(with.output,
              HasSubstr("whitened for the anti-alias filter (Butterworth order 2, 40 Hz at 1000 Hz"));
  EXPECT_THAT(with.output, Not(HasSubstr("the samples are correlated")));
  std::ifstream f(d / "with" / "noise.json");
  const json j = json::parse(f);
  // Injected 220 ug/rtHz, plus the 0.488 mg LSB's LSB^2/12 through the whitening (gain 1.19).
  const double Nd = 220e-6 * 9.80665, lsb = 0.488e-3 * 9.80665;
  const double truth = std::sqrt(Nd * Nd + lsb * lsb / 12.0 * 1.19 / 100.0);
  for (const char* p : {"N_x", "N_y", "N_z"}) {
    const double v = j["values"][p]["value"].get<double>(), se = j["values"][p]["std_error"].get<double>();
    EXPECT_NEAR(v, truth, 4 * se) << p;
  }

  const CliRun without = harness::run_cli("calibrate" + data + " --out " + q(d / "without"));
  ASSERT_EQ(without.code, 0) << without.output;
  EXPECT_THAT(without.output,
              HasSubstr("the samples are correlated (lag-1 autocorrelation of the residuals x 0."));
  EXPECT_THAT(without.output, HasSubstr("--antialias ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ"));

  const CliRun rate = harness::run_cli("calibrate" + data + " --antialias 2,40,1050 --out " + q(d / "rate"));
  EXPECT_NE(rate.code, 0);
  EXPECT_THAT(rate.output, HasSubstr("--antialias"));
  EXPECT_THAT(rate.output, HasSubstr("not a whole multiple of the sample rate 100 Hz"));
  EXPECT_THAT(rate.output, HasSubstr("imu.csv"));
  EXPECT_FALSE(fs::exists(d / "rate"));

  // A cutoff absurdly far below the physics rate: refused by size, not computed for minutes.
  const CliRun far =
      harness::run_cli("calibrate" + data + " --antialias 2,0.001,100000000 --out " + q(d / "far"));
  EXPECT_NE(far.code, 0);
  EXPECT_THAT(far.output, HasSubstr("--antialias: anti-alias filter:"));
  EXPECT_THAT(far.output, HasSubstr("physics samples"));
  EXPECT_FALSE(fs::exists(d / "far"));

  const CliRun form = harness::run_cli("calibrate" + data + " --antialias 2,40 --out " + q(d / "form"));
  EXPECT_NE(form.code, 0);
  EXPECT_THAT(form.output,
              HasSubstr("--antialias '2,40': 2 field(s): expected ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ"));
  EXPECT_FALSE(fs::exists(d / "form"));
}

}  // namespace
