// docs/security.md (output directories) end to end, through the built CLI run by argv: every command with
// hostile names (spaces, quotes, a newline, `../`, $(...) and backticks) in its paths and in the
// scenario leaves everything outside its --out as it was; two runs into one --out; a failed run
// into an interrupted study; --force and stale figures; simulate killed mid-way; apply onto its
// input; out of memory; the answers that must say they are not what they look.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/time.h>

#include <nlohmann/json.hpp>

#include "cli_harness.hpp"

namespace fs = std::filesystem;
using harness::Proc;
using nlohmann::json;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::string kExe = ACCELBENCH_EXE;
const std::string kSrc = ACCELBENCH_SOURCE_DIR;
const std::string kSix = kSrc + "/scenarios/six_position.yaml";
const std::string kDodeca = kSrc + "/scenarios/seed_3d_dodecahedron.yaml";

/// A name with everything a shell, a YAML or gnuplot string or a path join could trip on.
const std::string kHostile = "we'ird \"q\" $(touch PWNED) `touch PWNED2` ;x\nnl";

fs::path fresh(const std::string& name) {
  const fs::path p =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / ("outcli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << text;
}

/// Old, fixed times on every file, so that a rewrite with the same bytes still shows.
void age(const fs::path& root) {
  const timespec t[2] = {{978307200, 0}, {978307200, 0}};  // 2001-01-01
  for (fs::recursive_directory_iterator it(root), end; it != end; ++it)
    if (!it->is_symlink()) ::utimensat(AT_FDCWD, it->path().c_str(), t, AT_SYMLINK_NOFOLLOW);
}

/// The canary tree around the outputs and the hostile inputs:
///   ROOT/canary/...            files, a directory with quotes, a symlink, a name with a newline
///   ROOT/in/<hostile>/s.yaml   six_position with a hostile scenario name
struct Bench {
  fs::path root, in, scenario, scenario_plain_name, scenario_benign;
  explicit Bench(const std::string& name) {
    root = fresh(name);
    put(root / "canary" / "a.txt", "alpha\n");
    put(root / "canary" / "sub dir" / "b.bin", std::string("\0\1\2binary", 9));
    put(root / "canary" / "it's \"q\"" / "c.txt", "gamma\n");
    put(root / "canary" / "new\nline.txt", "delta\n");
    fs::create_symlink("a.txt", root / "canary" / "link");
    in = root / "in" / kHostile;
    std::string text = harness::slurp(kSix);
    const auto p = text.find("name: six_position");
    text.replace(p, 18, "name: \"evil'\\\"$(touch PWNED)`touch PWNED2`\\n../../x\"");
    scenario = in / "s.yaml";
    put(scenario, text);
    // regress uses the name as a directory: the same without '/'
    std::string plain = harness::slurp(kSix);
    plain.replace(plain.find("name: six_position"), 18,
                  "name: \"evil'\\\"$(touch PWNED)`touch PWNED2`\\nnl\"");
    scenario_plain_name = in / "plain.yaml";
    put(scenario_plain_name, plain);
    // the data the data commands read: injected.yaml beside it quotes the scenario's name
    scenario_benign = in / "benign.yaml";
    put(scenario_benign, harness::slurp(kSix));
    age(root);
  }
  /// --out given through `../`: ROOT/in/../NAME
  std::string out(const std::string& what) const {
    return (root / "in" / ".." / (what + " " + kHostile)).string();
  }
  static fs::path real(const std::string& p) { return fs::path(p).lexically_normal(); }
  Proc cli(std::vector<std::string> args) const {
    args.insert(args.begin(), kExe);
    return harness::run(args, root);
  }
  /// Runs args and checks that nothing outside allowed changed and nothing was executed.
  void expect_only(const std::vector<std::string>& args, const std::vector<fs::path>& allowed,
                   int code = 0) const {
    const harness::Tree before = harness::snapshot(root);
    const Proc r = cli(args);
    EXPECT_EQ(r.code, code) << r.out;
    EXPECT_THAT(r.out, Not(HasSubstr("internal error")));
    const harness::Tree after = harness::snapshot(root);
    const auto changed = harness::changes_outside(before, after, allowed);
    EXPECT_TRUE(changed.empty()) << ::testing::PrintToString(changed) << "\n" << r.out;
    for (const auto& [p, n] : after) {
      const std::string f = fs::path(p).filename().string();
      EXPECT_TRUE(f != "PWNED" && f != "PWNED2") << "something ran: " << p;
    }
  }
  /// A simulated record to read: ROOT/<name>
  fs::path simulated() const {
    const fs::path d = root / ("sim " + kHostile);
    const Proc r = cli({"simulate", scenario_benign.string(), "--out", d.string()});
    EXPECT_EQ(r.code, 0) << r.out;
    age(root);
    return d;
  }
  fs::path calibrated(const fs::path& sim) const {
    const fs::path d = root / ("cal " + kHostile);
    const Proc r = cli({"calibrate", "--data", (sim / "imu.csv").string(), "--schedule",
                        (sim / "schedule.csv").string(), "--method", "known_pose", "--out", d.string()});
    EXPECT_EQ(r.code, 0) << r.out;
    age(root);
    return d / "known_pose.json";
  }
};

json read_json(const fs::path& p) { return json::parse(harness::slurp(p)); }

json untimed(json s) {
  for (const char* k : {"threads", "wall_s", "trials_per_second", "timing"}) s.erase(k);
  return s;
}

std::vector<std::string> staging_beside(const fs::path& dir) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(dir.parent_path())) {
    const std::string n = e.path().filename().string();
    if (n.find("accelbench-staging") != std::string::npos || n.find(".tmp.") != std::string::npos)
      v.push_back(n);
  }
  return v;
}

}  // namespace

// ---- every command with hostile names: nothing outside --out changes --------------------------

TEST(HostileNames, Simulate) {
  const Bench b("h_sim");
  const std::string out = b.out("sim");
  b.expect_only({"simulate", b.scenario.string(), "--out", out}, {Bench::real(out)});
  EXPECT_TRUE(fs::exists(Bench::real(out) / "imu.csv"));
  EXPECT_TRUE(staging_beside(Bench::real(out)).empty());
}

TEST(HostileNames, Calibrate) {
  const Bench b("h_cal");
  const fs::path sim = b.simulated();
  const std::string out = b.out("cal");
  b.expect_only(
      {"calibrate", "--data", (sim / "imu.csv").string(), "--schedule", b.scenario.string(), "--out", out},
      {Bench::real(out)});
  EXPECT_TRUE(fs::exists(Bench::real(out) / "calibration.json"));
}

TEST(HostileNames, Apply) {
  const Bench b("h_apply");
  const fs::path sim = b.simulated();
  const fs::path cal = b.calibrated(sim);
  const std::string out = b.out("applied") + ".csv";
  b.expect_only({"apply", "--calib", cal.string(), "--data", (sim / "imu.csv").string(), "--out", out},
                {Bench::real(out)});
  EXPECT_TRUE(fs::is_regular_file(Bench::real(out)));
}

TEST(HostileNames, Tilt) {
  const Bench b("h_tilt");
  const fs::path sim = b.simulated();
  const fs::path cal = b.calibrated(sim);
  const std::string out = b.out("tilt");
  b.expect_only({"tilt", "--calib", cal.string(), "--data", (sim / "imu.csv").string(), "--out", out},
                {Bench::real(out)});
  EXPECT_TRUE(fs::exists(Bench::real(out) / "tilt.json"));
}

TEST(HostileNames, Allan) {
  const Bench b("h_allan");
  const fs::path sim = b.simulated();
  const std::string out = b.out("allan");
  b.expect_only({"allan", "--data", (sim / "imu.csv").string(), "--longest-static", "--out", out},
                {Bench::real(out)});
  EXPECT_TRUE(fs::exists(Bench::real(out) / "allan.json"));
}

TEST(HostileNames, Run) {
  const Bench b("h_run");
  const std::string out = b.out("run");  // with figures: the name reaches gnuplot's titles
  b.expect_only({"run", b.scenario.string(), "--trials", "3", "--quiet", "--out", out}, {Bench::real(out)});
  EXPECT_EQ(read_json(Bench::real(out) / "summary.json")["trials"], 3);
}

TEST(HostileNames, Sweep) {
  const Bench b("h_sweep");
  const std::string out = b.out("sweep");
  b.expect_only({"sweep", b.scenario.string(), "--vary", "sensor.noise.noise_density_ug_rthz=200:400:2",
                 "--trials", "2", "--quiet", "--out", out},
                {Bench::real(out)});
  EXPECT_TRUE(fs::exists(Bench::real(out) / "sweep.csv"));
}

TEST(HostileNames, Regress) {
  const Bench b("h_regress");
  const std::string out = b.out("regress");
  const std::string base = b.out("baseline") + ".json";
  b.expect_only({"regress", b.scenario_plain_name.string(), "--baseline", base, "--update", "--trials", "2",
                 "--out", out},
                {Bench::real(out), Bench::real(base)});
  // comparing, without --out: a temporary directory of its own, outside this tree, removed after
  b.expect_only({"regress", b.scenario_plain_name.string(), "--baseline", base}, {});
  // a scenario name with '/' and '..': its study directory is a safe name directly inside --out
  const std::string out2 = out + "2";
  b.expect_only({"regress", b.scenario.string(), "--baseline", base, "--update", "--overwrite", "--trials",
                 "2", "--out", out2},
                {Bench::real(out2), Bench::real(base)});
  std::vector<std::string> dirs;
  for (const auto& e : fs::directory_iterator(Bench::real(out2)))
    if (e.is_directory()) dirs.push_back(e.path().filename().string());
  ASSERT_EQ(dirs.size(), 1u);
  EXPECT_EQ(dirs[0].find('/'), std::string::npos);
  EXPECT_EQ(dirs[0].rfind("evil", 0), 0u) << dirs[0];
  EXPECT_TRUE(fs::exists(Bench::real(out2) / dirs[0] / "summary.json"));
}

TEST(HostileNames, Merge) {
  const Bench b("h_merge");
  const std::string s1 = b.out("shard1"), s2 = b.out("shard2"), out = b.out("merged");
  for (const auto& [dir, shard] : {std::pair{s1, "1/2"}, std::pair{s2, "2/2"}}) {
    const Proc r = b.cli({"run", b.scenario.string(), "--trials", "4", "--shard", shard, "--no-plots",
                          "--quiet", "--out", dir});
    ASSERT_EQ(r.code, 0) << r.out;
  }
  age(b.root);
  b.expect_only({"merge", s2, s1, "--out", out, "--quiet"}, {Bench::real(out)});
  EXPECT_EQ(read_json(Bench::real(out) / "summary.json")["trials"], 4);
  // --out one of the shards: refused, the shard intact
  b.expect_only({"merge", s1, s2, "--out", s1, "--quiet"}, {}, 1);
}

TEST(HostileNames, Slurm) {
  const Bench b("h_slurm");
  // #SBATCH lines take no whitespace or quotes: the rest of the hostile set
  const std::string out = (b.root / "in" / ".." / "slurm$(touch${IFS}PWNED)`touch${IFS}PWNED2`;x").string();
  // the scenario's path goes into the scripts' bodies, quoted: every hostile byte but a control
  // character (a control character in any Slurm value is refused: the last case)
  const fs::path scenario = b.root / "in" / "s we'ird \"q\" $(touch PWNED) `touch PWNED2` ;x" / "s.yaml";
  fs::create_directories(scenario.parent_path());
  fs::copy_file(b.scenario, scenario);
  b.expect_only({"slurm", scenario.string(), "--shards", "2", "--trials", "4", "--out", out},
                {Bench::real(out)});
  EXPECT_TRUE(fs::exists(Bench::real(out) / "slurm" / "array.sbatch"));
  // the full hostile name: refused by name, nothing written
  b.expect_only({"slurm", scenario.string(), "--shards", "2", "--out", b.out("slurm")}, {}, 1);
  // a newline in the scenario's path: refused, nothing written
  b.expect_only({"slurm", b.scenario.string(), "--shards", "2", "--trials", "4", "--out", out + "2"}, {}, 1);
}

// ---- one --out, one process -------------------------------------------------------------------

TEST(OutputTransactions, ASecondRunIntoTheSameOutIsRefusedNamingThePid) {
  const fs::path root = fresh("concurrent");
  const fs::path out = root / "out";
  const pid_t first = harness::start(
      {kExe, "run", kSix, "--trials", "10000000", "--no-plots", "--quiet", "--out", out.string()}, root,
      root / "first.log");
  ASSERT_TRUE(harness::wait_until([&] { return harness::lines_of(out / "trials.csv") > 20; }, 120));
  const Proc second = harness::run_for(
      {kExe, "run", kSix, "--trials", "10000000", "--no-plots", "--quiet", "--out", out.string()}, root, 60);
  ::kill(first, SIGINT);
  const Proc r1 = harness::finish(first, root / "first.log");
  EXPECT_EQ(second.code, 1);
  EXPECT_THAT(second.out, HasSubstr("in use by another accelbench process (PID " + std::to_string(first)));
  EXPECT_EQ(r1.code, 130) << r1.out;
  // the first run's trials.csv is whole: every row complete, trials in order
  std::ifstream csv(out / "trials.csv");
  std::string line;
  std::getline(csv, line);
  long last = -1;
  std::size_t rows = 0;
  while (std::getline(csv, line)) {
    ++rows;
    const long t = std::stol(line.substr(0, line.find(',')));
    EXPECT_GE(t, last);
    EXPECT_EQ(std::count(line.begin(), line.end(), ','), 10) << line;
    last = t;
  }
  EXPECT_EQ(read_json(out / "summary.json")["trials"].get<long>(), last + 1);
  EXPECT_GT(rows, 0u);
}

TEST(OutputTransactions, AFailedRunIntoAnInterruptedStudyLeavesItToResume) {
  const fs::path root = fresh("interrupted");
  const std::vector<std::string> study = {"--trials", "5000", "--no-plots", "--quiet"};
  auto args = [&](std::vector<std::string> a, const fs::path& out, const std::string& threads) {
    a.insert(a.begin(), kExe);
    a.insert(a.end(), study.begin(), study.end());
    a.insert(a.end(), {"--threads", threads, "--out", out.string()});
    return a;
  };
  ASSERT_EQ(harness::run(args({"run", kSix}, root / "ref", "2"), root).code, 0);
  const fs::path out = root / "study";
  const pid_t pid = harness::start(args({"run", kSix}, out, "1"), root, root / "study.log");
  ASSERT_TRUE(harness::wait_until([&] { return harness::lines_of(out / "trials.csv") > 200; }, 120));
  ::kill(pid, SIGINT);
  ASSERT_EQ(harness::finish(pid, root / "study.log").code, 130);
  const std::string input = harness::slurp(out / "run_input.json");
  const std::string rows = harness::slurp(out / "trials.csv");
  // another scenario with a bad option: fails before --out is touched
  const std::string flip = kSrc + "/scenarios/seed_1d_flip.yaml";
  const Proc bad = harness::run({kExe, "run", flip, "--trials", "0", "--out", out.string()}, root);
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.out, HasSubstr("--trials 0 out of range"));
  // another scenario, valid: refused, the interrupted study is another one
  const Proc other = harness::run({kExe, "run", flip, "--trials", "5", "--out", out.string()}, root);
  EXPECT_EQ(other.code, 1);
  EXPECT_THAT(other.out, HasSubstr("holds the output of another run"));
  EXPECT_EQ(harness::slurp(out / "run_input.json"), input);
  EXPECT_EQ(harness::slurp(out / "trials.csv"), rows);
  // and --resume finishes exactly the uninterrupted study
  const Proc resumed =
      harness::run({kExe, "run", "--resume", out.string(), "--threads", "2", "--quiet", "--no-plots"}, root);
  ASSERT_EQ(resumed.code, 0) << resumed.out;
  EXPECT_EQ(untimed(read_json(out / "summary.json")), untimed(read_json(root / "ref" / "summary.json")));
  EXPECT_EQ(harness::slurp(out / "trials.csv"), harness::slurp(root / "ref" / "trials.csv"));
}

TEST(OutputTransactions, ForceReplacesAnotherStudyAndLeavesNoStaleFigure) {
  const fs::path root = fresh("force");
  const fs::path out = root / "out";
  ASSERT_EQ(
      harness::run({kExe, "run", kDodeca, "--trials", "2", "--quiet", "--out", out.string()}, root).code, 0);
  ASSERT_TRUE(fs::exists(out / "hist_orientation_free_gain.gp"));
  put(out / "my notes.txt", "kept");
  const harness::Tree before = harness::snapshot(out);
  const Proc refused = harness::run(
      {kExe, "run", kDodeca, "--trials", "2", "--method", "known_pose", "--quiet", "--out", out.string()},
      root);
  EXPECT_EQ(refused.code, 1);
  EXPECT_THAT(refused.out, HasSubstr("--force"));
  EXPECT_TRUE(harness::changes_outside(before, harness::snapshot(out), {}).empty());
  const Proc forced = harness::run({kExe, "run", kDodeca, "--trials", "2", "--method", "known_pose",
                                    "--quiet", "--force", "--out", out.string()},
                                   root);
  ASSERT_EQ(forced.code, 0) << forced.out;
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find("orientation_free"), std::string::npos) << e.path();
  EXPECT_TRUE(fs::exists(out / "hist_known_pose_bias.gp"));
  EXPECT_EQ(harness::slurp(out / "my notes.txt"), "kept");
  EXPECT_EQ(read_json(out / "summary.json")["methods"].size(), 2u);  // known_pose and noise
}

TEST(OutputTransactions, OutThatIsAFileIsAClearError) {
  const fs::path root = fresh("outfile");
  put(root / "f", "x");
  const std::string f = (root / "f").string();
  for (const auto& args : std::vector<std::vector<std::string>>{
           {kExe, "run", kSix, "--trials", "2", "--out", f},
           {kExe, "sweep", kSix, "--vary", "sensor.noise.noise_density_ug_rthz=200:400:2", "--trials", "2",
            "--out", f},
           {kExe, "simulate", kSix, "--out", f}}) {
    const Proc r = harness::run(args, root);
    EXPECT_EQ(r.code, 1) << args[1];
    EXPECT_THAT(r.out, HasSubstr("is a regular file, not a directory")) << args[1];
    EXPECT_THAT(r.out, Not(HasSubstr("internal error")));
  }
  EXPECT_EQ(harness::slurp(root / "f"), "x");
}

// ---- simulate as one transaction ---------------------------------------------------------------

TEST(OutputTransactions, SimulateKilledMidwayLeavesTheOldDirectoryAndNoTemporaryFiles) {
  const fs::path root = fresh("simkill");
  const fs::path out = root / "sim";
  ASSERT_EQ(harness::run({kExe, "simulate", kSix, "--out", out.string()}, root).code, 0);
  const harness::Tree old = harness::snapshot(root);
  // a long simulation replacing it (--force), killed while it writes
  for (const bool existing : {true, false}) {
    const fs::path target = existing ? out : root / "fresh";
    const pid_t pid = harness::start({kExe, "simulate", kDodeca, "--set", "rig.physics_rate_hz=20000",
                                      "--force", "--out", target.string()},
                                     root, root / "kill.log");
    ASSERT_TRUE(harness::wait_until([&] { return !staging_beside(target).empty(); }, 60)) << existing;
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // the truth is being simulated or written
    ::kill(pid, SIGKILL);
    const Proc r = harness::finish(pid, root / "kill.log");
    EXPECT_EQ(r.signal, SIGKILL);
    EXPECT_TRUE(harness::wait_until([&] { return staging_beside(target).empty(); }, 30))
        << ::testing::PrintToString(staging_beside(target));
    fs::remove(root / "kill.log");
    const auto changed = harness::changes_outside(old, harness::snapshot(root), {});
    EXPECT_TRUE(changed.empty()) << ::testing::PrintToString(changed);  // the old sim/ whole; no fresh/
  }
  // and finished, the new one in place: imu.csv and injected.yaml of the same simulation
  ASSERT_EQ(harness::run({kExe, "simulate", kDodeca, "--force", "--out", out.string()}, root).code, 0);
  EXPECT_THAT(harness::slurp(out / "scenario.json"), HasSubstr("seed_3d_dodecahedron"));
  EXPECT_THAT(harness::slurp(out / "injected.yaml"), HasSubstr("seed_3d_dodecahedron"));
  EXPECT_TRUE(staging_beside(out).empty());
  // without --force an earlier output is kept
  const Proc again = harness::run({kExe, "simulate", kSix, "--out", out.string()}, root);
  EXPECT_EQ(again.code, 1);
  EXPECT_THAT(again.out, HasSubstr("--force"));
  EXPECT_THAT(harness::slurp(out / "scenario.json"), HasSubstr("seed_3d_dodecahedron"));
}

// ---- apply's one output file --------------------------------------------------------------------

TEST(OutputTransactions, ApplyNeverWritesOverItsInputOrANonRegularFile) {
  const Bench b("apply");
  const fs::path sim = b.simulated();
  const fs::path cal = b.calibrated(sim);
  const fs::path data = sim / "imu.csv";
  fs::create_symlink(data, b.root / "link.csv");
  fs::create_hard_link(data, b.root / "hard.csv");
  ASSERT_EQ(::mkfifo((b.root / "fifo").c_str(), 0644), 0);
  age(b.root);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {data.string(), "is the input"},
      {(b.root / "hard.csv").string(), "is the input"},
      {(b.root / "link.csv").string(), "symbolic link"},
      {(b.root / "fifo").string(), "a FIFO"},
      {"/dev/null", "a device file"}};
  for (const auto& [out, said] : cases) {
    const harness::Tree before = harness::snapshot(b.root);
    const Proc r = b.cli({"apply", "--calib", cal.string(), "--data", data.string(), "--out", out});
    EXPECT_EQ(r.code, 1) << out;
    EXPECT_THAT(r.out, HasSubstr(said)) << out;
    EXPECT_TRUE(harness::changes_outside(before, harness::snapshot(b.root), {}).empty()) << out;
  }
  // --data through a link to the --out file
  const Proc r = b.cli(
      {"apply", "--calib", cal.string(), "--data", (b.root / "link.csv").string(), "--out", data.string()});
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.out, HasSubstr("is the input"));
}

// ---- resources ----------------------------------------------------------------------------------

TEST(Resources, SizesBeyondTheLimitAreRefusedBeforeAnythingIsWritten) {
  const fs::path root = fresh("memory");
  const Proc big = harness::run(
      {kExe, "simulate", kDodeca, "--set", "rig.physics_rate_hz=500000", "--max-memory", "2G", "--out", "o"},
      root);
  EXPECT_EQ(big.code, 1);
  EXPECT_THAT(big.out, HasSubstr("simulate: needs about"));
  EXPECT_THAT(big.out, HasSubstr("rig.physics_rate_hz"));
  const Proc trials = harness::run({kExe, "run", kSix, "--trials", "100000001", "--out", "o"}, root);
  EXPECT_EQ(trials.code, 1);
  EXPECT_THAT(trials.out, HasSubstr("[1, 100000000]"));
  const Proc slurm =
      harness::run({kExe, "slurm", kSix, "--shards", "2", "--trials", "100000001", "--out", "o"}, root);
  EXPECT_EQ(slurm.code, 1);
  EXPECT_THAT(slurm.out, HasSubstr("[1, 100000000]"));
  put(root / "imu.csv",
      "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],"
      "a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n0,0,0,0,0,0,9.8\n");
  const Proc data =
      harness::run({kExe, "allan", "--data", "imu.csv", "--max-memory", "1K", "--out", "o"}, root);
  EXPECT_EQ(data.code, 1);
  EXPECT_THAT(data.out, HasSubstr("allan: needs about"));
  EXPECT_FALSE(fs::exists(root / "o"));
}

TEST(Resources, OutOfMemoryIsSaidSoNotAnInternalError) {
#if ACCELBENCH_TEST_SANITIZED  // tests/CMakeLists.txt: 1 in an ACCELBENCH_SANITIZE build, whatever the
                               // compiler
  GTEST_SKIP() << "an address-space limit does not go with a sanitizer's shadow memory";
#endif
  const fs::path root = fresh("oom");
  // the estimate is let through (--max-memory), the address space is not
  const Proc r = harness::run({kExe, "run", kDodeca, "--set", "rig.physics_rate_hz=200000", "--max-memory",
                               "100G", "--trials", "1", "--out", "o"},
                              root, rlim_t{1536} << 20);
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_THAT(r.out, HasSubstr("accelbench run: out of memory"));
  EXPECT_THAT(r.out, Not(HasSubstr("internal error")));
}

// ---- answers that must say what they are ----------------------------------------------------------

TEST(HonestAnswers, AllanOnARecordWithMotionWarns) {
  const Bench b("allan_motion");
  const fs::path sim = b.simulated();
  const Proc moving =
      b.cli({"allan", "--data", (sim / "imu.csv").string(), "--out", (b.root / "a").string()});
  ASSERT_EQ(moving.code, 0) << moving.out;
  EXPECT_THAT(moving.out, HasSubstr("warning: the record is not static"));
  EXPECT_THAT(moving.out, HasSubstr("--longest-static"));
  EXPECT_THAT(harness::slurp(b.root / "a" / "allan.json"), HasSubstr("\"warnings\""));
  const Proc still = b.cli(
      {"allan", "--data", (sim / "imu.csv").string(), "--longest-static", "--out", (b.root / "b").string()});
  ASSERT_EQ(still.code, 0) << still.out;
  EXPECT_THAT(still.out, Not(HasSubstr("warning")));
}

TEST(HonestAnswers, RunMethodAllRunsEverySupportedMethod) {
  const fs::path root = fresh("all");
  const Proc r =
      harness::run({kExe, "run", kSix, "--method", "all", "--trials", "2", "--no-plots", "--out", "o"}, root);
  ASSERT_EQ(r.code, 0) << r.out;
  const json s = read_json(root / "o" / "summary.json");
  EXPECT_EQ(s["methods"].size(), 4u) << s["methods"].dump();  // and noise, in every study
  EXPECT_TRUE(s["methods"].contains("two_point") && s["methods"].contains("planar_four") &&
              s["methods"].contains("known_pose"));
}

TEST(HonestAnswers, NoiseFreeStudySaysNeesIsNotMeaningful) {
  const fs::path root = fresh("noisefree");
  const Proc r = harness::run({kExe, "run", kDodeca, "--set", "sensor.noise.noise_density_ug_rthz=0",
                               "--trials", "3", "--no-plots", "--out", "o"},
                              root);
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("mean NEES not meaningful"));
  EXPECT_TRUE(
      read_json(root / "o" / "summary.json")["methods"]["known_pose"]["se_at_rounding_level"].get<bool>());
}

TEST(HonestAnswers, ScenarioMessagesNameTheFileLineAndKey) {
  const fs::path root = fresh("messages");
  put(root / "inf.yaml", "name: x\nschedule:\n  preset: six_position\n  dwell_s: .inf\n");
  put(root / "typo.yaml", "name: x\nseed: 1\nschedul:\n  preset: six_position\n");
  const Proc inf = harness::run({kExe, "simulate", "inf.yaml", "--out", "o"}, root);
  EXPECT_THAT(inf.out, HasSubstr("inf.yaml: schedule.dwell_s (line 4, col 12): expected a finite number"));
  const Proc typo = harness::run({kExe, "run", "typo.yaml", "--out", "o"}, root);
  EXPECT_THAT(typo.out,
              HasSubstr("unknown key 'schedul' at top level (line 3, col 1); did you mean 'schedule'?"));
  EXPECT_FALSE(fs::exists(root / "o"));
}
