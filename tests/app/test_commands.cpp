// The single-run commands end to end, through the built CLI (ACCELBENCH_EXE): every shipped
// scenario through simulate and calibrate --method all; recovery of the injected parameters;
// the paper's case-1 table; one test per class of bad input (exit code and message).
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "cli_harness.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using ::testing::HasSubstr;

namespace {

using harness::CliRun;
using harness::q;
CliRun run(const std::string& args) { return harness::run_cli(args); }
fs::path out_dir(const std::string& name) { return harness::fresh_test_dir("cmd", name); }

std::string scenario(const std::string& name) {
  return (fs::path(ACCELBENCH_SOURCE_DIR) / "scenarios" / name).string();
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream f(p);
  f << text;
}

json read_json(const fs::path& p) {
  std::ifstream f(p);
  return json::parse(f);
}

std::vector<std::string> shipped_scenarios() {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(fs::path(ACCELBENCH_SOURCE_DIR) / "scenarios"))
    if (e.path().extension() == ".yaml") v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

// ---- every shipped scenario ----------------------------------------------------------------------

class ShippedScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, SimulatesAndCalibratesWithAllMethods) {
  const std::string file = GetParam();
  const fs::path d = out_dir("scn_" + fs::path(file).stem().string());
  const CliRun sim = run("simulate " + q(scenario(file)) + " --out " + q(d.string()));
  ASSERT_EQ(sim.code, 0) << sim.output;
  for (const char* f : {"imu.csv", "truth.csv", "injected.yaml", "schedule.csv", "scenario.json",
                        "readings.gp", "readings.dat"})
    EXPECT_TRUE(fs::exists(d / f)) << f;
  const CliRun cal =
      run("calibrate --data " + q((d / "imu.csv").string()) + " --schedule " +
          q((d / "schedule.csv").string()) + " --method all --out " + q((d / "calib").string()));
  ASSERT_EQ(cal.code, 0) << cal.output;
  const json summary = read_json(d / "calib" / "calibration.json");
  int ok = 0;
  for (const auto& m : summary["methods"]) ok += m["ok"].get<bool>();
  EXPECT_GE(ok, 1) << summary.dump(2);
  // the methods the scenario itself names must all have run and succeeded
  const json sc = read_json(d / "scenario.json");
  for (const auto& m : sc["calibration"]["methods"]) {
    // The spin methods are opt-in (not in `all`) and need the scenario's spins, which
    // schedule.csv does not carry: test_spin_cli.cpp runs them with --schedule SCENARIO.yaml.
    if (m.get<std::string>().rfind("spin_", 0) == 0) continue;
    // simulate writes EuRoC, which has no temperature column: the thermal method is tested on
    // imu_tk files with one (test_thermal_cli.cpp) and in the study (test_thermal_study.cpp)
    if (m == "known_pose_thermal") continue;
    // The GLS fits are opt-in (not in `all`): studies run them (test_gls_study.cpp).
    if (m == "known_pose_gls" || m == "orientation_free_gls") continue;
    bool found = false;
    for (const auto& r : summary["methods"])
      if (r["method"] == m) found = r["ok"].get<bool>();
    EXPECT_TRUE(found) << "scenario method " << m << " did not succeed: " << summary.dump(2);
  }
}

INSTANTIATE_TEST_SUITE_P(Scenarios, ShippedScenario, ::testing::ValuesIn(shipped_scenarios()),
                         [](const auto& info) {
                           std::string n = fs::path(info.param).stem().string();
                           for (auto& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// ---- recovery on the default scenario ------------------------------------------------------------

TEST(Commands, DodecahedronRecoversInjectedTwelveParametersWithinThreeSigma) {
  const fs::path d = out_dir("dodeca");
  ASSERT_EQ(
      run("simulate " + q(scenario("seed_3d_dodecahedron.yaml")) + " --out " + q(d.string()) + " --trial 0")
          .code,
      0);
  const CliRun cal =
      run("calibrate --data " + q((d / "imu.csv").string()) + " --schedule " +
          q((d / "schedule.csv").string()) + " --method known_pose --out " + q((d / "calib").string()));
  ASSERT_EQ(cal.code, 0) << cal.output;
  EXPECT_THAT(cal.output, HasSubstr("injected"));  // table compares with injected.yaml beside the data
  const json r = read_json(d / "calib" / "known_pose.json");
  // truth: the injected full M = (I + M_dev) C_SB and b = K0 + turn-on bias, from injected.yaml
  std::ifstream f(d / "injected.yaml");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string inj = ss.str();
  auto row_of = [&](const std::string& key) {
    const auto p = inj.find("  " + key + ": ");
    return inj.substr(p + key.size() + 4, inj.find('\n', p) - p - key.size() - 4);
  };
  const json M = json::parse(row_of("M"));
  const json b = json::parse(row_of("bias_mps2"));
  // Seeded: with 12 independent-ish parameters P(all within 3σ) ≈ 0.997^12 ≈ 0.97 for a correct
  // estimator and covariance; this seed is fixed, so the test is deterministic.
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const double est = r["parameters"]["M"][i][j], se = r["std_errors"]["M"][i][j], tru = M[i][j];
      EXPECT_LT(std::abs(est - tru), 3 * se)
          << "M" << i << j << " est " << est << " truth " << tru << " se " << se;
    }
    const double est = r["parameters"]["bias"][i], se = r["std_errors"]["bias"][i], tru = b[i];
    EXPECT_LT(std::abs(est - tru), 3 * se) << "b" << i << " est " << est << " truth " << tru << " se " << se;
  }
  EXPECT_EQ(r["units"]["bias"], "m/s^2");

  // apply, tilt and allan on the same data
  const CliRun ap = run("apply --calib " + q((d / "calib" / "known_pose.json").string()) + " --data " +
                        q((d / "imu.csv").string()) + " --out " + q((d / "corrected.csv").string()));
  ASSERT_EQ(ap.code, 0) << ap.output;
  EXPECT_TRUE(fs::exists(d / "corrected.csv"));
  const CliRun tl = run("tilt --calib " + q((d / "calib" / "known_pose.json").string()) + " --data " +
                        q((d / "imu.csv").string()) + " --out " + q((d / "tilt").string()));
  ASSERT_EQ(tl.code, 0) << tl.output;
  const json tj = read_json(d / "tilt" / "tilt.json");
  ASSERT_TRUE(tj.contains("tilt_error_rms_after_deg")) << tl.output;
  EXPECT_LT(tj["tilt_error_rms_after_deg"].get<double>(), tj["tilt_error_rms_before_deg"].get<double>());
  const CliRun al = run("allan --data " + q((d / "imu.csv").string()) + " --longest-static --out " +
                        q((d / "allan").string()));
  ASSERT_EQ(al.code, 0) << al.output;
  const json aj = read_json(d / "allan" / "allan.json");
  EXPECT_EQ(aj["noise_density"].size(), 3u);
  EXPECT_EQ(aj["units"]["noise_density"], "m/s^2/sqrt(Hz)");
  EXPECT_TRUE(fs::exists(d / "allan" / "allan.csv"));
}

// ---- the paper's case 1 as a table -----------------------------------------------------------

TEST(Commands, PaperCaseOneTableGivesItsKAndB) {
  const fs::path d = out_dir("case1");
  write(d / "case1.csv", "gx,gy,gz,x,y,z\n0,0,1,0,0,0.930700255\n0,0,-1,0,0,-1.081450567\n");
  const CliRun r = run("calibrate --data " + q((d / "case1.csv").string()) +
                       " --format table --units g --method two_point --out " + q((d / "out").string()));
  ASSERT_EQ(r.code, 0) << r.output;
  const json j = read_json(d / "out" / "two_point.json");
  EXPECT_NEAR(j["parameters"]["k"].get<double>(), 1.006075411, 1e-9);
  // the JSON is SI: b in m/s^2; the paper's b is in g
  EXPECT_NEAR(j["parameters"]["b"].get<double>() / 9.80665, -0.075375156, 1e-9);
  EXPECT_EQ(j["source"]["input_units"], "g");
}

// The throughput line of run: trials/s of wall time and the CPU time (all threads) per trial,
// the latter also in summary.json's timing.
TEST(Commands, RunPrintsTrialsPerSecondAndCpuPerTrial) {
  const fs::path d = out_dir("throughput");
  const CliRun r = run("run " + q(scenario("seed_3d_dodecahedron.yaml")) +
                       " --trials 12 --threads 2 --no-plots --quiet --out " + q((d / "out").string()));
  ASSERT_EQ(r.code, 0) << r.output;
  std::smatch m;
  const std::regex line(
      R"(12 trials in [0-9.]+ s \([0-9]+ trials/s, 2 threads, ([0-9]+) µs of CPU per trial\))");
  ASSERT_TRUE(std::regex_search(r.output, m, line)) << r.output;
  const double printed_us = std::stod(m[1].str());
  const double summary_us = read_json(d / "out" / "summary.json")["timing"]["trial_loop_cpu_us_per_trial"];
  EXPECT_GT(summary_us, 0.0);
  EXPECT_NEAR(printed_us, summary_us, 0.5 + 1e-9);
}

// ---- bad input: exit code and message naming the line and key/field ------------------------

TEST(CommandsBadInput, ScenarioUnknownKey) {
  const fs::path d = out_dir("bad_scn");
  write(d / "s.yaml", "name: x\nschedule:\n  preset: six_position\n  dwel_s: 3\n");
  const CliRun r = run("simulate " + q((d / "s.yaml").string()) + " --out " + q((d / "o").string()));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.output, HasSubstr("accelbench: error:"));
  EXPECT_THAT(r.output,
              HasSubstr("unknown key 'dwel_s' at schedule (line 4, col 3); did you mean 'dwell_s'?"));
}

TEST(CommandsBadInput, ScenarioWrongTypeAndRange) {
  const fs::path d = out_dir("bad_scn2");
  write(d / "t.yaml", "name: x\nschedule: {preset: six_position}\nsensor:\n  sample_rate_hz: fast\n");
  const CliRun r = run("simulate " + q((d / "t.yaml").string()) + " --out " + q((d / "o").string()));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.output, HasSubstr("sensor.sample_rate_hz (line 4, col 19): expected a number, got 'fast'"));
  write(d / "u.yaml", "name: x\nschedule: {preset: six_position, dwell_s: -1}\n");
  const CliRun r2 = run("simulate " + q((d / "u.yaml").string()) + " --out " + q((d / "o").string()));
  EXPECT_EQ(r2.code, 1);
  EXPECT_THAT(r2.output, HasSubstr("schedule.dwell_s (line 2"));
  EXPECT_THAT(r2.output, HasSubstr("out of range"));
}

TEST(CommandsBadInput, UnknownOverrideKey) {
  const fs::path d = out_dir("bad_set");
  const CliRun r = run("simulate " + q(scenario("six_position.yaml")) + " --out " + q(d.string()) +
                       " --set sensor.noise.noise_densty_ug_rthz=5");
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.output, HasSubstr("from --set 'sensor.noise.noise_densty_ug_rthz=5'"));
  EXPECT_THAT(r.output, HasSubstr("did you mean 'noise_density_ug_rthz'?"));
}

TEST(CommandsBadInput, DataFileNonNumericWrongColumnsOrderNaN) {
  const fs::path d = out_dir("bad_data");
  const std::string hdr =
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m "
      "s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
  const std::string ok = "0,0,0,0,0,0,9.8\n";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {ok + "10000000,0,0,0,0,oops,9.8\n", "bad.csv:3: field 6 (a_RS_S_y [m s^-2]) is not a number: 'oops'"},
      {ok + "10000000,0,0,0,0,9.8\n", "bad.csv:3: expected 7 comma-separated fields"},
      {ok + "0,0,0,0,0,0,9.8\n", "bad.csv:3: timestamp 0 ns is not after the previous one"},
      {ok + "10000000,0,0,0,nan,0,9.8\n", "bad.csv:3: field 5 (a_RS_S_x [m s^-2]) is not finite"},
  };
  for (const auto& [body, msg] : cases) {
    write(d / "bad.csv", hdr + body);
    const CliRun r = run("calibrate --data " + q((d / "bad.csv").string()) + " --format euroc --out " +
                         q((d / "o").string()));
    EXPECT_EQ(r.code, 1) << r.output;
    EXPECT_THAT(r.output, HasSubstr(msg));
  }
}

TEST(CommandsBadInput, TableUnknownColumnAndSkipFlag) {
  const fs::path d = out_dir("bad_table");
  write(d / "t.csv", "gx,gy,gz,x,y,zz\n0,0,1,0,0,1\n");
  const CliRun r =
      run("calibrate --data " + q((d / "t.csv").string()) + " --format table --out " + q((d / "o").string()));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.output, HasSubstr("t.csv:1: unknown column 'zz'"));
  // a bad row with --skip-bad-lines: skipped and counted, the rest calibrates
  write(d / "s.csv", "gx,gy,gz,x,y,z\n0,0,1,0,0,0.930700255\n0,0,1,0,0,x\n0,0,-1,0,0,-1.081450567\n");
  const CliRun s =
      run("calibrate --data " + q((d / "s.csv").string()) +
          " --format table --units g --method two_point --skip-bad-lines --out " + q((d / "o2").string()));
  EXPECT_EQ(s.code, 0) << s.output;
  EXPECT_THAT(s.output, HasSubstr("skipped 1 malformed line"));
  const CliRun n = run("calibrate --data " + q((d / "s.csv").string()) +
                       " --format table --units g --method two_point --out " + q((d / "o3").string()));
  EXPECT_EQ(n.code, 1);
  EXPECT_THAT(n.output, HasSubstr("s.csv:3: field 6 (z) is not a number: 'x'"));
}

TEST(CommandsBadInput, UnknownFormatAndMissingFile) {
  const fs::path d = out_dir("bad_misc");
  const CliRun r = run("calibrate --data " + q((d / "none.csv").string()) + " --format eurok --out " +
                       q((d / "o").string()));
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.output, HasSubstr("did you mean 'euroc'?"));
  const CliRun m = run("calibrate --data " + q((d / "none.csv").string()) + " --format euroc --out " +
                       q((d / "o").string()));
  EXPECT_EQ(m.code, 1);
  EXPECT_THAT(m.output, HasSubstr("none.csv"));
}
