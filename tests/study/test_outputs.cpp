// The data-safety guarantees of docs/security.md (output directories) at library level: output directories as
// transactions (lock, contents, staging), output files, memory limits, honest summaries, messages.
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "accelbench/study/engine/memory_estimate.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/engine/simulate_output.hpp"
#include "accelbench/study/engine/summary.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/memory.hpp"
#include "accelbench/study/sys/output_dir.hpp"
#include "accelbench/study/sys/text.hpp"

using namespace accelbench;
namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path p =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_scratch" / "outputs" /
      (std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

const study::OutputKind kKind{"test", {"result.csv", "fig_*"}, {"keep_me"}, false};

study::OutputDirOptions id(const std::string& identity, bool force = false) {
  study::OutputDirOptions o;
  o.identity = identity;
  o.force = force;
  return o;
}

const std::string kSix = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/six_position.yaml";
const std::string kDodeca = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";

study::RunOptions quick_run(const fs::path& out, int trials = 2) {
  study::RunOptions o;
  o.trials = trials;
  o.out_dir = out.string();
  o.plots = false;
  return o;
}

}  // namespace

// ---- the lock ---------------------------------------------------------------------------------

TEST(OutputDirLock, ASecondHolderIsRefusedNamingThePidAndTheLockGoesWithTheHolder) {
  const fs::path d = scratch("d");
  {
    const study::OutputDir first(d.string(), kKind, id("a"));
    EXPECT_TRUE(fs::exists(d / ".accelbench.lock"));
    EXPECT_THAT(slurp(d / ".accelbench.lock"), HasSubstr(std::to_string(::getpid()) + " test"));
    // another open file description, as another process would have: refused, naming the holder
    const std::string e = error_of([&] { study::OutputDir second(d.string(), kKind, id("a")); });
    EXPECT_THAT(e, HasSubstr("in use by another accelbench process (PID " + std::to_string(::getpid())));
  }
  EXPECT_FALSE(fs::exists(d / ".accelbench.lock"));  // released and removed
  // a lock file left by a killed process is no lock: flock died with it
  put(d / ".accelbench.lock", "999999 run\n");
  EXPECT_NO_THROW(study::OutputDir again(d.string(), kKind, id("a")));
}

TEST(OutputDirLock, SharedHoldersCoexistAndExcludeAnExclusiveOne) {
  const fs::path d = scratch("d");
  study::OutputDirOptions sh = id("a");
  sh.shared = true;
  const study::OutputDir a(d.string(), kKind, sh);
  EXPECT_NO_THROW(study::OutputDir b(d.string(), kKind, sh));
  EXPECT_THAT(error_of([&] { study::OutputDir c(d.string(), kKind, id("a")); }), HasSubstr("in use"));
}

// ---- contents ---------------------------------------------------------------------------------

TEST(OutputDirContents, AnExistingFileIsNotADirectory) {
  const fs::path d = scratch("d");
  put(d / "file", "x");
  EXPECT_THAT(error_of([&] { study::OutputDir o((d / "file").string(), kKind, id("a")); }),
              HasSubstr("exists and is a regular file, not a directory"));
  EXPECT_EQ(slurp(d / "file"), "x");
}

TEST(OutputDirContents, ForeignFilesAreRefusedUnlessForcedAndThenLeftAlone) {
  const fs::path d = scratch("d");
  put(d / "notes.txt", "mine");
  put(d / "keep_me", "tolerated");
  const std::string e = error_of([&] { study::OutputDir o(d.string(), kKind, id("a")); });
  EXPECT_THAT(e, HasSubstr("holds entries test does not write (notes.txt)"));
  EXPECT_THAT(e, Not(HasSubstr("keep_me")));
  put(d / "result.csv", "old");
  { const study::OutputDir o(d.string(), kKind, id("a", true)); }
  EXPECT_EQ(slurp(d / "notes.txt"), "mine");
  EXPECT_EQ(slurp(d / "keep_me"), "tolerated");
  EXPECT_FALSE(fs::exists(d / "result.csv"));  // this command's own output removed first
}

TEST(OutputDirContents, AnotherIdentityIsRefusedTheSameIsReplacedOrKept) {
  const fs::path d = scratch("d");
  { const study::OutputDir o(d.string(), kKind, id("study A")); }
  put(d / "result.csv", "A");
  put(d / "fig_old.png", "A");
  const std::string e = error_of([&] { study::OutputDir o(d.string(), kKind, id("study B")); });
  EXPECT_THAT(e, HasSubstr("holds the output of another test (result.csv, fig_old.png)"));
  EXPECT_THAT(e, HasSubstr("--force"));
  EXPECT_EQ(slurp(d / "result.csv"), "A");
  {  // the same study again: replaced cleanly (no stale figure)
    const study::OutputDir o(d.string(), kKind, id("study A"));
    EXPECT_THAT(o.note(), HasSubstr("replaced the earlier output of the same test"));
  }
  EXPECT_FALSE(fs::exists(d / "fig_old.png"));
  put(d / "result.csv", "A2");
  study::OutputKind keep = kKind;
  keep.keep_same = true;
  { const study::OutputDir o(d.string(), keep, id("study A")); }
  EXPECT_EQ(slurp(d / "result.csv"), "A2");
  { const study::OutputDir o(d.string(), kKind, id("study B", true)); }  // --force
  EXPECT_FALSE(fs::exists(d / "result.csv"));
  // outputs with no identity recorded (an older version's): refused too
  const fs::path u = scratch("u");
  put(u / "result.csv", "?");
  EXPECT_THAT(error_of([&] { study::OutputDir o(u.string(), kKind, id("x")); }), HasSubstr("did not record"));
}

TEST(OutputDirContents, AnInputAmongTheOutputsIsNeverRemoved) {
  const fs::path d = scratch("d");
  { const study::OutputDir o(d.string(), kKind, id("A")); }
  put(d / "result.csv", "the only copy");
  const fs::path elsewhere = scratch("e") / "data.csv";
  fs::create_hard_link(d / "result.csv", elsewhere);
  study::OutputDirOptions o = id("B", true);
  o.inputs = {elsewhere.string()};
  EXPECT_THAT(error_of([&] { study::OutputDir out(d.string(), kKind, o); }),
              HasSubstr("an input of this test"));
  EXPECT_EQ(slurp(d / "result.csv"), "the only copy");
}

// ---- staging (simulate) -----------------------------------------------------------------------

namespace {
std::vector<std::string> beside(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    if (e.path().filename().string().find("accelbench-staging") != std::string::npos)
      v.push_back(e.path().string());
  return v;
}
}  // namespace

TEST(StagedOutputDir, CommitReplacesAndFailureLeavesTheOldDirectoryAndNothingBeside) {
  const fs::path root = scratch("r");
  const fs::path d = root / "sim";
  const study::OutputKind k{"simulate", {"imu.csv", "injected.yaml"}, {}, false};
  {
    study::StagedOutputDir s(d.string(), k, false, {});
    EXPECT_FALSE(fs::exists(d));  // nothing at --out until commit
    put(fs::path(s.path()) / "imu.csv", "old imu");
    put(fs::path(s.path()) / "injected.yaml", "old truth");
    s.commit();
  }
  EXPECT_EQ(slurp(d / "imu.csv"), "old imu");
  EXPECT_TRUE(beside(d).empty());
  // an earlier output is replaced only with force
  EXPECT_THAT(error_of([&] { study::StagedOutputDir s(d.string(), k, false, {}); }), HasSubstr("--force"));
  // a failure half-way (an exception): the old directory whole, no staging left
  try {
    study::StagedOutputDir s(d.string(), k, true, {});
    put(fs::path(s.path()) / "imu.csv", "new imu");
    throw Error("failed before injected.yaml");
  } catch (const Error&) {
  }
  EXPECT_EQ(slurp(d / "imu.csv"), "old imu");
  EXPECT_EQ(slurp(d / "injected.yaml"), "old truth");
  EXPECT_TRUE(beside(d).empty());
  EXPECT_FALSE(fs::exists(d / ".accelbench.lock"));
  {
    study::StagedOutputDir s(d.string(), k, true, {});
    put(fs::path(s.path()) / "imu.csv", "new imu");
    put(fs::path(s.path()) / "injected.yaml", "new truth");
    s.commit();
  }
  EXPECT_EQ(slurp(d / "imu.csv"), "new imu");
  EXPECT_EQ(slurp(d / "injected.yaml"), "new truth");
  EXPECT_TRUE(beside(d).empty());
  // anything else in the directory would be lost by replacing it: refused even with force
  put(d / "calib" / "known_pose.json", "{}");
  EXPECT_THAT(error_of([&] { study::StagedOutputDir s(d.string(), k, true, {}); }),
              HasSubstr("would be lost"));
  EXPECT_TRUE(fs::exists(d / "calib" / "known_pose.json"));
}

// ---- output files (apply) ---------------------------------------------------------------------

TEST(OutputFile, RefusesTheInputByAnyNameAndAnythingButARegularFile) {
  const fs::path d = scratch("d");
  put(d / "data.csv", "raw");
  fs::create_symlink("data.csv", d / "link.csv");
  fs::create_hard_link(d / "data.csv", d / "hard.csv");
  ASSERT_EQ(::mkfifo((d / "fifo").c_str(), 0644), 0);
  const std::vector<std::string> in = {(d / "data.csv").string()};
  EXPECT_THAT(error_of([&] { study::check_output_file((d / "data.csv").string(), in, "apply"); }),
              HasSubstr("is the input"));
  EXPECT_THAT(error_of([&] { study::check_output_file((d / "hard.csv").string(), in, "apply"); }),
              HasSubstr("is the input"));
  EXPECT_THAT(error_of([&] { study::check_output_file((d / "link.csv").string(), in, "apply"); }),
              HasSubstr("a symbolic link"));
  EXPECT_THAT(error_of([&] { study::check_output_file((d / "fifo").string(), in, "apply"); }),
              HasSubstr("a FIFO"));
  EXPECT_THAT(error_of([&] { study::check_output_file("/dev/null", in, "apply"); }),
              HasSubstr("a device file"));
  EXPECT_THAT(error_of([&] { study::check_output_file(d.string(), in, "apply"); }), HasSubstr("a directory"));
  // the input reached through a symlink is the same file
  EXPECT_THAT(error_of([&] {
                study::check_output_file((d / "data.csv").string(), {(d / "link.csv").string()}, "apply");
              }),
              HasSubstr("through a link"));
  EXPECT_NO_THROW(study::check_output_file((d / "new.csv").string(), in, "apply"));
  EXPECT_EQ(slurp(d / "data.csv"), "raw");
}

TEST(OutputFile, AtomicWriteNeverReplacesASymlinkOrFifo) {
  const fs::path d = scratch("d");
  put(d / "target", "kept");
  fs::create_symlink("target", d / "out.json");
  EXPECT_THAT(error_of([&] { study::write_file_atomic((d / "out.json").string(), "x"); }),
              HasSubstr("symbolic link"));
  EXPECT_TRUE(fs::is_symlink(d / "out.json"));
  EXPECT_EQ(slurp(d / "target"), "kept");
  ASSERT_EQ(::mkfifo((d / "f").c_str(), 0644), 0);
  EXPECT_THAT(error_of([&] { study::write_file_atomic((d / "f").string(), "x"); }), HasSubstr("FIFO"));
}

// ---- run into its --out -----------------------------------------------------------------------

TEST(RunOutputs, EveryOptionIsCheckedBeforeOutIsTouched) {
  const auto sc = study::load_scenario(kSix);
  const fs::path root = scratch("r");
  const fs::path out = root / "never";
  auto o = quick_run(out);
  o.trials = 200'000'000;  // above montecarlo.trials' cap
  EXPECT_THAT(error_of([&] { study::run_study(sc, o); }), HasSubstr("[1, 100000000]"));
  o.trials = 2;
  o.methods = {"no_such"};
  EXPECT_THAT(error_of([&] { study::run_study(sc, o); }), HasSubstr("no_such"));
  o.methods = {};
  o.shard = {3, 4};
  EXPECT_THAT(error_of([&] { study::run_study(sc, o); }), HasSubstr("every shard needs at least one trial"));
  o.shard = {};
  o.max_memory = "1M";
  EXPECT_THAT(error_of([&] { study::run_study(sc, o); }), HasSubstr("more than 1.0 MiB (--max-memory 1M)"));
  EXPECT_FALSE(fs::exists(out));
  put(root / "file", "x");
  o = quick_run(root / "file");
  EXPECT_THAT(error_of([&] { study::run_study(sc, o); }), HasSubstr("is a regular file, not a directory"));
}

TEST(RunOutputs, AnotherStudyIsRefusedTheSameReplacedAndForceLeavesNoStaleFigure) {
  const fs::path out = scratch("run");
  const auto dodeca = study::load_scenario(kDodeca);
  auto o = quick_run(out, 2);
  o.plots = true;  // hist_*.gp/.dat are written with or without gnuplot
  study::run_study(dodeca, o);
  ASSERT_TRUE(fs::exists(out / "hist_orientation_free_gain.gp"));
  const std::string summary = slurp(out / "summary.json");
  // another study: refused, nothing changed
  auto other = o;
  other.methods = {"known_pose"};
  EXPECT_THAT(error_of([&] { study::run_study(dodeca, other); }),
              HasSubstr("holds the output of another run"));
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  // with force: replaced, and the figures of the method it no longer has are gone
  other.force = true;
  study::run_study(dodeca, other);
  EXPECT_FALSE(fs::exists(out / "hist_orientation_free_gain.gp"));
  EXPECT_TRUE(fs::exists(out / "hist_known_pose_bias.gp"));
  // the same study again is replaced cleanly
  other.force = false;
  const auto r = study::run_study(dodeca, other);
  EXPECT_THAT(r.note, HasSubstr("replaced the earlier output of the same run"));
}

TEST(RunOutputs, MethodAllIsEveryMethodTheScheduleSupports) {
  const auto sc = study::load_scenario(kSix);
  auto o = quick_run(scratch("all"));
  o.methods = {"all"};
  const auto r = study::run_study(sc, o);
  std::vector<std::string> names;
  for (const auto& [m, _] : r.summary["methods"].items()) names.push_back(m);
  EXPECT_EQ(names, (std::vector<std::string>{"two_point", "planar_four", "known_pose", "noise"}));
  for (const auto& n : names) EXPECT_EQ(r.summary["methods"][n]["failures"], 0) << n;
  // the same in the scenario file
  const auto yaml = study::load_scenario_text(
      "name: a\nschedule: {preset: dodecahedron_20}\ncalibration: {methods: all}\n", "a.yaml");
  // its +z and -z poses make a flip for two_point too
  EXPECT_EQ(study::study_methods(yaml, yaml.calibration.methods),
            (std::vector<std::string>{"two_point", "known_pose", "orientation_free", "noise"}));
  // and without the noise method when the scenario says so
  const auto quiet = study::load_scenario_text(
      "name: a\nschedule: {preset: dodecahedron_20}\ncalibration: {methods: all, estimate_noise: false}\n",
      "a.yaml");
  EXPECT_EQ(study::study_methods(quiet, quiet.calibration.methods),
            (std::vector<std::string>{"two_point", "known_pose", "orientation_free"}));
}

// ---- memory -----------------------------------------------------------------------------------

TEST(Memory, SizesParseAndTheDefaultIsHalfTheMachine) {
  EXPECT_EQ(study::parse_memory_size("2G"), 2ull << 30);
  EXPECT_EQ(study::parse_memory_size("512M"), 512ull << 20);
  EXPECT_EQ(study::parse_memory_size("1.5GiB"), 3ull << 29);
  EXPECT_EQ(study::parse_memory_size("4096"), 4096u);
  for (const char* bad : {"", "0", "-1G", "2X", "G", "nan", "1e30T"})
    EXPECT_THROW(study::parse_memory_size(bad), Error) << bad;
  std::ifstream mi("/proc/meminfo");
  std::string key;
  unsigned long long kb = 0;
  mi >> key >> kb;
  ASSERT_EQ(key, "MemTotal:");
  const auto lim = study::memory_limit("");
  EXPECT_LE(lim.bytes, kb * 1024 / 2);  // at most half (less under a cgroup limit)
  EXPECT_THAT(lim.origin, HasSubstr("half of this machine's"));
}

TEST(Memory, ARigRateInsideTheDocumentedRangeIsRefusedBeforeAllocating) {
  // 500 kHz is inside rig.physics_rate_hz's [10, 1e6]; 20 dodecahedron poses make 70 million steps
  const auto sc = study::load_scenario(kDodeca, {"rig.physics_rate_hz=500000"});
  const auto e = study::study_memory_estimate(sc, 2);
  EXPECT_GT(e.total(), 9e9);
  const std::string msg = error_of([&] { study::check_memory("run", e, study::memory_limit("4G")); });
  EXPECT_THAT(msg, HasSubstr("run: needs about"));
  EXPECT_THAT(msg, HasSubstr("physics steps"));
  EXPECT_THAT(msg, HasSubstr("rig.physics_rate_hz (500000 Hz)"));
  EXPECT_THAT(msg, HasSubstr("raise --max-memory"));
  // simulate too, with its text outputs, before --out exists
  const fs::path out = scratch("sim") / "sim";
  study::SimulateRequest req;
  req.scenario_path = kDodeca;
  req.sets = {"rig.physics_rate_hz=500000"};
  req.out_dir = out.string();
  req.max_memory = "4G";
  EXPECT_THAT(error_of([&] { study::write_simulation(req); }), HasSubstr("truth and truth.csv"));
  EXPECT_FALSE(fs::exists(out));
}

TEST(Memory, DataFilesAreCountedByLines) {
  const fs::path d = scratch("d");
  std::string text;
  for (int i = 0; i < 1000; ++i) text += std::to_string(i) + ",0,0,0,0,0,9.8\n";
  put(d / "imu.csv", text);
  const auto e = study::data_memory_estimate("calibrate", {(d / "imu.csv").string()});
  EXPECT_THAT(e.parts.back().what, HasSubstr("1000 lines"));
  EXPECT_THAT(error_of([&] { study::check_data_memory("calibrate", {(d / "imu.csv").string()}, "64M"); }),
              HasSubstr("calibrate: needs about"));
}

// ---- honest summaries -------------------------------------------------------------------------

TEST(HonestSummary, FailureReasonsThatDifferOnlyInNumbersAreOneKindWithAnExample) {
  study::SummaryAccumulator acc({"m"});
  for (int t = 0; t < 100; ++t) {
    study::TrialResult r;
    r.trial = static_cast<std::uint64_t>(t);
    study::MethodResult m;
    m.method = "m";
    m.reason = "readings: a timestamp gap of " + std::to_string(1.0 + t * 0.01) + " s between samples " +
               std::to_string(17 * t) + " and " + std::to_string(17 * t + 1);
    r.methods.push_back(m);
    study::MethodResult c;  // a reason that never changes keeps its text as the key
    c.method = "c";
    c.reason = "deliberate failure of M01";
    r.methods.push_back(c);
    acc.add(r);
  }
  const auto j = acc.methods_json();
  ASSERT_EQ(j["m"]["failure_reasons"].size(), 1u) << j["m"].dump();
  EXPECT_EQ(j["m"]["failure_reasons"]["readings: a timestamp gap of # s between samples # and #"], 100);
  EXPECT_THAT(j["m"]["failure_examples"].begin().value().get<std::string>(), HasSubstr("gap of 1.000000 s"));
  EXPECT_EQ(j["c"]["failure_reasons"]["deliberate failure of M01"], 100);
  // reasons of more kinds than kept: the rest under one key
  study::SummaryAccumulator many({"m"});
  for (int t = 0; t < 50; ++t) {
    study::TrialResult r;
    r.trial = static_cast<std::uint64_t>(t);
    study::MethodResult m;
    m.method = "m";
    m.reason = "kind " + std::string(1, static_cast<char>('A' + t % 26)) +
               std::string(1, static_cast<char>('a' + t / 26));
    r.methods.push_back(m);
    many.add(r);
  }
  EXPECT_LE(many.methods_json()["m"]["failure_reasons"].size(), study::kMaxFailureKinds + 1);
  EXPECT_TRUE(many.methods_json()["m"]["failure_reasons"].contains(study::kOtherFailures));
}

TEST(HonestSummary, NoiseFreeDataFlagsNeesAndCoverageAsNotMeaningful) {
  const auto clean = study::load_scenario(kDodeca, {"sensor.noise.noise_density_ug_rthz=0"});
  const auto r = study::run_study(clean, quick_run(scratch("clean"), 3));
  for (const char* m : {"known_pose", "orientation_free"}) {
    const auto& mj = r.summary["methods"][m];
    EXPECT_EQ(mj["failures"], 0) << m;
    EXPECT_TRUE(mj["se_at_rounding_level"].get<bool>()) << mj.dump();
    EXPECT_THAT(mj["note"].get<std::string>(), HasSubstr("not meaningful"));
  }
  const std::string table = study::format_summary_table(r.summary);
  EXPECT_THAT(table, HasSubstr("mean NEES not meaningful"));
  EXPECT_THAT(table, HasSubstr("n/m"));
  const auto noisy = study::run_study(study::load_scenario(kDodeca), quick_run(scratch("noisy"), 3));
  EXPECT_FALSE(noisy.summary["methods"]["known_pose"]["se_at_rounding_level"].get<bool>());
  EXPECT_FALSE(noisy.summary["methods"]["known_pose"].contains("note"));
}

TEST(MaskNumbers, NumbersBecomeAPlaceholderNamesStay) {
  EXPECT_EQ(study::mask_numbers("only 3 poses at -1.5e-06 s, pose 12."), "only # poses at # s, pose #.");
  EXPECT_EQ(study::mask_numbers("M01 and gain0 and b2_3 are names"), "M01 and gain0 and b2_3 are names");
  EXPECT_EQ(study::mask_numbers("range [0.5, 2] and 1-2"), "range [#, #] and #-#");
  EXPECT_EQ(study::mask_numbers("no numbers"), "no numbers");
}

// ---- messages ---------------------------------------------------------------------------------

namespace {
std::string load_error(const std::string& text) {
  return error_of([&] { study::load_scenario_text(text, "s.yaml"); });
}
}  // namespace

TEST(ScenarioMessages, NonFiniteNumbersAreRefusedWithFileLineAndKey) {
  EXPECT_THAT(load_error("name: x\nschedule:\n  preset: six_position\n  dwell_s: .inf\n"),
              HasSubstr("s.yaml: schedule.dwell_s (line 4, col 12): expected a finite number, got '.inf'"));
  EXPECT_THAT(load_error("name: x\nschedule: {preset: six_position}\nsensor: {range_g: .inf}\n"),
              HasSubstr("sensor.range_g (line 3"));
  EXPECT_THAT(load_error("name: x\nschedule: {preset: six_position, transition_s: nan}\n"),
              HasSubstr("schedule.transition_s (line 2"));
  EXPECT_THAT(load_error("name: x\nschedule: {preset: six_position}\ngravity_mps2: -.inf\n"),
              HasSubstr("gravity_mps2 (line 3"));
}

TEST(ScenarioMessages, AMisspeltRequiredKeyIsUnknownWithItsNearestName) {
  EXPECT_THAT(load_error("name: x\nseed: 3\nschedul:\n  preset: six_position\n"),
              HasSubstr("unknown key 'schedul' at top level (line 3, col 1); did you mean 'schedule'?"));
  EXPECT_THAT(load_error("nme: x\nschedule: {preset: six_position}\n"), HasSubstr("did you mean 'name'?"));
  EXPECT_THAT(load_error("name: x\nschedule:\n  preest: six_position\n"),
              HasSubstr("unknown key 'preest' at schedule (line 3, col 3); did you mean 'preset'?"));
  EXPECT_THAT(load_error("name: x\nschedule:\n  preset: six_position\n  spins: [{after_pose: 1, rate_dp: 10, "
                         "duration_s: 1}]\n"),
              HasSubstr("did you mean 'rate_dps'?"));
  EXPECT_THAT(
      load_error("name: x\nschedule: {preset: six_position}\nmontecarlo:\n  draw:\n    sensor.bias_mg: {dst: "
                 "normal, mean: 0, sd: 1}\n"),
      HasSubstr("did you mean 'dist'?"));
  // a section that is really missing is still said to be missing
  EXPECT_THAT(load_error("name: x\n"), HasSubstr("missing required key 'schedule'"));
}
