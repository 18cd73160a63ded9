// External estimator programs in a study: a working one, and a crashing, a hanging and a
// garbage-writing one, each a counted failure with its reason.
#include <gtest/gtest.h>

#include <filesystem>

#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scenario/loader.hpp"

using namespace accelbench;
namespace fs = std::filesystem;

namespace {
const std::string kTests = std::string(ACCELBENCH_SOURCE_DIR) + "/tests/shell/fixtures/";
}

TEST(ParallelMonteCarloExternal, ProgramsRunPerTrialAndFailuresAreCountedWithReasons) {
  auto sc = study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml");
  sc.calibration.external = {
      {"mean_bias", "sh " + kTests + "external_mean_bias.sh {readings} {schedule} {out}"},
      {"crash", "sh " + kTests + "external_crash.sh"},
      {"hang", "sh " + kTests + "external_hang.sh"},
      {"garbage", "sh " + kTests + "external_garbage.sh {out}"}};
  sc.calibration.external_timeout_s = 1.0;
  const fs::path out = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "external";
  fs::remove_all(out);
  study::RunOptions o;
  o.trials = 4;
  o.threads = 2;
  o.out_dir = out.string();
  o.plots = false;
  o.allow_external = true;
  o.methods = {"known_pose", "external:mean_bias", "external:crash", "external:hang", "external:garbage"};
  const auto r = study::run_study(sc, o);
  ASSERT_TRUE(r.complete);
  const auto& m = r.summary["methods"];
  EXPECT_EQ(m["known_pose"]["failures"], 0);
  const auto& mb = m["external:mean_bias"];
  EXPECT_EQ(mb["failures"], 0) << mb.dump();
  for (const char* p : {"b0", "b1", "b2"}) {
    ASSERT_TRUE(mb["parameters"].contains(p)) << mb.dump();
    // The pose-average is unbiased for the dodecahedron; with 4 trials only check that the
    // error is within a generous 6 reported standard errors (a wrong sign or unit would not be).
    const double err = mb["parameters"][p]["rmse"].get<double>(),
                 se = mb["parameters"][p]["se_rms"].get<double>();
    EXPECT_LT(err, 6 * se) << p;
    EXPECT_TRUE(mb["parameters"][p]["crlb_sd"].is_number());
  }
  const auto reason = [&](const char* method) {
    const auto& fr = m[method]["failure_reasons"];
    return fr.empty() ? std::string() : fr.begin().key();
  };
  EXPECT_EQ(m["external:crash"]["failures"], 4);
  EXPECT_NE(reason("external:crash").find("signal 11"), std::string::npos) << reason("external:crash");
  EXPECT_EQ(m["external:hang"]["failures"], 4);
  EXPECT_NE(reason("external:hang").find("timeout"), std::string::npos) << reason("external:hang");
  EXPECT_EQ(m["external:garbage"]["failures"], 4);
  EXPECT_NE(reason("external:garbage").find("unreadable output"), std::string::npos)
      << reason("external:garbage");
}

TEST(MonteCarloExternal, PlaceholdersAndResultForms) {
  // A placeholder is replaced by the raw value inside its word; an unknown or unclosed one is an
  // Error.
  EXPECT_EQ(study::external_argv({"p", "x --o={out} y"}, {{"out", "/a b/c'd"}}),
            (std::vector<std::string>{"x", "--o=/a b/c'd", "y"}));
  EXPECT_THROW(study::external_argv({"p", "x {nope}"}, {{"out", "o"}}), Error);
  EXPECT_THROW(study::external_argv({"p", "x {out"}, {{"out", "o"}}), Error);
  // The bench's own schema.
  auto j = nlohmann::json::parse(R"({"parameters": {"M": [[1,0,0],[0,1,0],[0,0,1]], "bias": [0.1, 0.2, 0.3]},
                                     "std_errors": {"M": [[1e-3,1e-3,1e-3],[1e-3,1e-3,1e-3],[1e-3,1e-3,1e-3]],
                                                    "bias": [0.01, 0.02, 0.03]}})");
  auto e = study::parse_external_result(j, "x");
  ASSERT_EQ(e.names.size(), 12u);
  EXPECT_EQ(e.names[11], "b2");
  EXPECT_DOUBLE_EQ(e.values[10], 0.2);
  EXPECT_DOUBLE_EQ(e.std_errors()[11], 0.03);
  // The intrinsic block only (angles in degrees there, radians inside).
  j = nlohmann::json::parse(
      R"({"intrinsic": {"gain": [1,1,1], "axis_angles_deg": {"xy": 90, "xz": 90, "yz": 89},
                                 "bias": [0,0,0]}})");
  e = study::parse_external_result(j, "x");
  ASSERT_EQ(e.names.size(), 9u);
  EXPECT_NEAR(e.values[e.index("angle_yz")], 89 * units::kDegToRad, 1e-15);
  EXPECT_TRUE(std::isnan(e.std_errors()[0]));
  EXPECT_THROW(study::parse_external_result(nlohmann::json::parse(R"({"foo": 1})"), "x"), Error);
  EXPECT_THROW(study::parse_external_result(
                   nlohmann::json::parse(R"({"parameters": {"M": [1,2], "bias": [1,2,3]}})"), "x"),
               Error);
}

TEST(MonteCarloExternal, NonZeroExitAndNoResultAreCountedFailuresWithReasons) {
  // A program that writes a well-formed result but exits 3, and one that exits 0 and writes
  // nothing: every trial a counted failure with its reason, the run itself complete. Caught
  // when broken: the exit status ignored (the identity result of exit3 would be accepted and
  // scored), a missing result file read as an empty estimate, stderr left out of the reason.
  auto sc = study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml");
  sc.calibration.external = {{"exit3", "sh " + kTests + "external_exit3.sh {out}"},
                             {"silent", "sh " + kTests + "external_silent.sh"}};
  const fs::path out = fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "external_exit";
  fs::remove_all(out);
  study::RunOptions o;
  o.trials = 2;
  o.threads = 1;
  o.out_dir = out.string();
  o.plots = false;
  o.allow_external = true;
  o.methods = {"known_pose", "external:exit3", "external:silent"};
  const auto r = study::run_study(sc, o);
  ASSERT_TRUE(r.complete);
  const auto& m = r.summary["methods"];
  EXPECT_EQ(m["known_pose"]["failures"], 0);
  for (const char* method : {"external:exit3", "external:silent"}) {
    EXPECT_EQ(m[method]["failures"], 2) << m[method].dump();
    ASSERT_EQ(m[method]["failure_reasons"].size(), 1u) << m[method].dump();
  }
  const std::string exit3 = m["external:exit3"]["failure_reasons"].begin().key();
  EXPECT_NE(exit3.find("exit status 3"), std::string::npos) << exit3;
  EXPECT_NE(exit3.find("solver diverged"), std::string::npos) << exit3;
  const std::string silent = m["external:silent"]["failure_reasons"].begin().key();
  EXPECT_NE(silent.find("no result file written"), std::string::npos) << silent;
}
