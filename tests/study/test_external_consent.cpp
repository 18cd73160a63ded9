// External estimator programs: nothing runs without the user's consent (run, sweep, regress
// refuse before writing anything), a command runs by argv with each placeholder one argv word
// and never through a shell (the loader refuses a shell key and shell syntax),
// the scratch directory of a failed trial kept, and the stop flag that stops a running program's
// whole process group.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/scale/regress.hpp"
#include "accelbench/study/scale/sweep.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/progress.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/subprocess.hpp"
#include "study/hostile.hpp"

namespace accelbench::study {
namespace {

namespace fs = std::filesystem;
using test::ScratchDir;
using ::testing::HasSubstr;

const std::string kFixtures = std::string(ACCELBENCH_SOURCE_DIR) + "/tests/shell/fixtures/";

std::string read_text(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// A short study that names one external estimator.
std::string scenario_text(const std::string& command, const std::string& extra = "") {
  return "name: consent\nseed: 3\nschedule: {preset: dodecahedron_20, dwell_s: 3.0, transition_s: 1.0}\n"
         "sensor: {sample_rate_hz: 100, noise: {noise_density_ug_rthz: 1000}}\n"
         "calibration:\n  methods: [known_pose, external:prog]\n  external:\n    - {name: prog, command: " +
         yaml_scalar(command) + extra + "}\nmontecarlo: {trials: 2}\n";
}

// ---- consent --------------------------------------------------------------------------------

TEST(ExternalConsent, RunRefusesBeforeWritingAnythingNamingMethodAndProgram) {
  ScratchDir d("consent-run");
  const Scenario sc = load_scenario_text(scenario_text("python3 my_calib.py {readings} {out}"), "s.yaml");
  RunOptions o;
  o.out_dir = (d.path / "out").string();
  const std::string msg = error_of([&] { run_study(sc, o); });
  EXPECT_THAT(msg, HasSubstr("'external:prog' runs 'python3'"));
  EXPECT_THAT(msg, HasSubstr("python3 my_calib.py {readings} {out}"));
  EXPECT_THAT(msg, HasSubstr("--allow-external"));
  EXPECT_FALSE(fs::exists(o.out_dir)) << "a refused study wrote its directory";
  o.resume = true;  // a resumed study asks again
  EXPECT_THAT(error_of([&] { run_study(sc, o); }), HasSubstr("--allow-external"));
  // Without the external among the methods nothing needs consent.
  o.resume = false;
  o.methods = {"known_pose"};
  o.trials = 1;
  o.plots = false;
  EXPECT_TRUE(run_study(sc, o).complete);
}

TEST(ExternalConsent, TheRefusalNamesTheProgramAndItsWholeCommand) {
  const Scenario sc = load_scenario_text(scenario_text("my_calib --in {readings} --out {out}"), "s.yaml");
  EXPECT_THAT(
      error_of([&] { require_external_consent(sc.calibration, {}, false, "run"); }),
      HasSubstr("'external:prog' runs 'my_calib' (calibration.external 'prog', by argv: my_calib --in "
                "{readings} --out {out})"));
  EXPECT_NO_THROW(require_external_consent(sc.calibration, {}, true, "run"));
  EXPECT_NO_THROW(require_external_consent(sc.calibration, {"known_pose"}, false, "run"));
}

TEST(ExternalConsent, SweepAndRegressRefuseBeforeRunningAnything) {
  ScratchDir d("consent-scale");
  const fs::path scenario = d.path / "s.yaml";
  std::ofstream(scenario) << scenario_text("sh " + kFixtures +
                                           "external_mean_bias.sh {readings} {schedule} {out}");
  SweepOptions so;
  so.scenario_path = scenario.string();
  so.axes = {parse_vary("sensor.noise.noise_density_ug_rthz=500:1000:2")};
  so.out_dir = (d.path / "sweep").string();
  EXPECT_THAT(error_of([&] { run_sweep(so); }),
              HasSubstr("sweep: the scenario names external estimator programs"));
  EXPECT_FALSE(fs::exists(so.out_dir));
  RegressOptions ro;
  ro.scenarios = {scenario.string()};
  ro.baseline_path = (d.path / "baseline.json").string();
  ro.update = true;
  ro.out_dir = (d.path / "regress").string();
  EXPECT_THAT(error_of([&] { run_regress(ro); }),
              HasSubstr("regress: the scenario names external estimator programs"));
  EXPECT_FALSE(fs::exists(ro.out_dir));
  EXPECT_FALSE(fs::exists(ro.baseline_path));
}

// ---- argv, never a shell ----------------------------------------------------------------------

// Each placeholder's value is one argv word, whatever it holds, and is never parsed again: the
// program prints its arguments back exactly and nothing the values say runs.
TEST(ExternalArgv, PlaceholderValuesAreWholeWordsNeverParsed) {
  ScratchDir d("argv");
  const fs::path canary = d.path / "CANARY";
  const std::vector<std::string> values = {"a b",
                                           "it's",
                                           "$(touch " + canary.string() + ")",
                                           "`touch " + canary.string() + "`",
                                           "x\ny; touch " + canary.string(),
                                           "--opt=1",
                                           "",
                                           "%s %d \\",
                                           "*"};
  for (const auto& v : values) {
    const ExternalEstimatorSpec spec{"p", "printf '[%s]\\n' {out} --result={out} {readings}"};
    const auto argv = external_argv(spec, {{"out", v}, {"readings", "r"}});
    EXPECT_EQ(argv, (std::vector<std::string>{"printf", "[%s]\\n", v, "--result=" + v, "r"}));
    SubprocessOptions o;
    o.timeout_s = 30;
    const auto r = run_subprocess(argv, o);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, "[" + v + "]\n[--result=" + v + "]\n[r]\n") << printable(v);
  }
  EXPECT_FALSE(fs::exists(canary)) << "a placeholder value ran a command";
  EXPECT_THROW(external_argv({"p", "prog {nope} {out}"}, {{"out", "o"}}), Error);
  EXPECT_THROW(external_argv({"p", "prog {out} ; rm x"}, {{"out", "o"}}), Error);
  EXPECT_THROW(external_argv({"p", "   "}, {}), Error);
}

// No scenario can ask for a shell: the shell key is refused at load, true or false, and so is a
// command written for one, each naming its key and pointing to a script instead.
TEST(ExternalArgv, LoaderRefusesTheShellKeyAndShellSyntax) {
  const Scenario a = load_scenario_text(scenario_text("prog {readings} {out}"), "s.yaml");
  ASSERT_EQ(a.calibration.external.size(), 1u);
  EXPECT_EQ(a.calibration.external[0].command, "prog {readings} {out}");
  EXPECT_FALSE(a.resolved["calibration"]["external"][0].contains("shell"));
  for (const std::string value : {"true", "false"}) {
    const std::string msg = error_of(
        [&] { load_scenario_text(scenario_text("prog {readings} {out}", ", shell: " + value), "s.yaml"); });
    EXPECT_THAT(msg, HasSubstr("calibration.external[0].shell"));
    EXPECT_THAT(msg, HasSubstr("argv only"));
    EXPECT_THAT(msg, HasSubstr("script"));
  }
  const std::string msg =
      error_of([] { load_scenario_text(scenario_text("prog {readings} > {out}"), "s.yaml"); });
  EXPECT_THAT(msg, HasSubstr("calibration.external[0].command"));
  EXPECT_THAT(msg, HasSubstr("shell syntax"));
  EXPECT_THAT(msg, HasSubstr("script"));
  EXPECT_THAT(
      error_of([] { load_scenario_text(scenario_text("prog 'unclosed {readings} {out}"), "s.yaml"); }),
      HasSubstr("unclosed single quote"));
}

// ---- scratch directories ----------------------------------------------------------------------

TEST(ExternalScratch, AFailedTrialKeepsItsDirectoryASuccessfulOneDoesNot) {
  ScratchDir d("scratch");
  for (const bool fails : {true, false}) {
    const std::string cmd = fails ? "sh " + kFixtures + "external_garbage.sh {out} {readings}"
                                  : "sh " + kFixtures + "external_mean_bias.sh {readings} {schedule} {out}";
    const Scenario sc = load_scenario_text(scenario_text(cmd), "s.yaml");
    RunOptions o;
    o.out_dir = (d.path / (fails ? "fails" : "works")).string();
    o.plots = false;
    o.allow_external = true;
    const auto r = run_study(sc, o);
    ASSERT_TRUE(r.complete);
    EXPECT_EQ(r.summary["methods"]["external:prog"]["failures"], fails ? 2 : 0) << r.summary.dump();
    const fs::path work = fs::path(o.out_dir) / ".work" / file_name_component("external:prog");
    if (fails) {
      EXPECT_EQ(r.kept_trial_dirs, 2u);
      EXPECT_EQ(r.work_dir, (fs::path(o.out_dir) / ".work").string());
      for (const char* t : {"0", "1"}) {
        EXPECT_TRUE(fs::is_regular_file(work / t / "log.txt")) << (work / t);
        EXPECT_TRUE(fs::is_regular_file(work / t / "imu0.csv")) << (work / t);
        EXPECT_EQ(read_text(work / t / "result.json"), "this is not JSON\n");
      }
    } else {
      EXPECT_EQ(r.kept_trial_dirs, 0u);
      EXPECT_FALSE(fs::exists(fs::path(o.out_dir) / ".work"));
    }
  }
}

// ---- stopping -------------------------------------------------------------------------------

bool gone(pid_t pid) { return ::kill(pid, 0) != 0 && errno == ESRCH; }

// Setting the stop flag stops the running program and what it started (its process group)
// within the grace period; a flag set before the start starts nothing.
TEST(ExternalStop, TheStopFlagStopsTheWholeGroupFromTheWaitLoop) {
  ScratchDir d("stop");
  const fs::path pid_file = d.path / "sleeper.pid";
  std::atomic<bool> stop{false};
  SubprocessOptions o;
  o.timeout_s = 60;
  o.stop = &stop;
  o.stop_grace_s = 1.0;
  std::thread setter([&] {
    for (int i = 0; i < 2000 && !fs::exists(pid_file); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    stop = true;
  });
  const auto t0 = std::chrono::steady_clock::now();
  // The shell ignores SIGTERM, so only the SIGKILL after the grace period ends it.
  const auto r = run_subprocess(
      {"/bin/sh", "-c",
       "trap '' TERM; sleep 60 & echo $! > " + shell_quote(pid_file.string()) + "; wait; wait"},
      o);
  setter.join();
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(r.interrupted);
  EXPECT_FALSE(r.timed_out);
  EXPECT_LT(took_s, 20.0);
  const pid_t sleeper = std::atoi(read_text(pid_file).c_str());
  ASSERT_GT(sleeper, 0);
  for (int i = 0; i < 200 && !gone(sleeper); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  EXPECT_TRUE(gone(sleeper)) << "the program's child outlived the stop";

  const auto r2 = run_subprocess({"sh", "-c", "touch " + shell_quote((d.path / "ran").string())}, o);
  EXPECT_TRUE(r2.interrupted);
  EXPECT_FALSE(r2.started());
  EXPECT_FALSE(fs::exists(d.path / "ran"));
}

// A trial that throws Interrupted is not committed, nor any after it: the committed trials stay a
// prefix, and the loop stops taking trials even without a stop flag.
TEST(ExternalStop, AnInterruptedTrialEndsTheCommittedPrefix) {
  std::vector<std::uint64_t> committed;
  const auto n = run_ordered(
      0, 1000, 3,
      [](std::uint64_t t) -> TrialResult {
        if (t == 7) throw Interrupted("stopped");
        return TrialResult{};
      },
      [&](TrialResult&& r) { committed.push_back(r.trial); }, nullptr);
  EXPECT_EQ(n, 7u);
  ASSERT_EQ(committed.size(), 7u);
  for (std::uint64_t i = 0; i < 7; ++i) EXPECT_EQ(committed[i], i);
}

}  // namespace
}  // namespace accelbench::study
