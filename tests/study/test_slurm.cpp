// Slurm scale-out: the shard of an array task from Slurm's variables, the generated scripts
// (executed with bash against a stand-in accelbench), submission and waiting against stand-in
// sbatch/scontrol programs. The live-cluster test is tests/shell/slurm_integration.sh.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/scale/slurm.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

EnvLookup env_of(std::map<std::string, std::string> vars) {
  return [vars = std::move(vars)](const std::string& name) -> std::optional<std::string> {
    const auto it = vars.find(name);
    if (it == vars.end()) return std::nullopt;
    return it->second;
  };
}

std::map<std::string, std::string> array_env(int id, int min, int count) {
  return {{"SLURM_JOB_ID", "77"},
          {"SLURM_ARRAY_JOB_ID", "70"},
          {"SLURM_ARRAY_TASK_ID", std::to_string(id)},
          {"SLURM_ARRAY_TASK_MIN", std::to_string(min)},
          {"SLURM_ARRAY_TASK_MAX", std::to_string(min + count - 1)},
          {"SLURM_ARRAY_TASK_COUNT", std::to_string(count)}};
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

std::string read_text(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "accelbench-slurm-test-XXXXXX").string();
    path = mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name, const std::string& text, bool exec = false) const {
    const auto p = (path / name).string();
    std::ofstream(p) << text;
    if (exec) fs::permissions(p, fs::perms::owner_all, fs::perm_options::add);
    return p;
  }
};

// --- the shard of an array task -------------------------------------------------------------

TEST(SlurmShard, OneBasedArrayTaskIsItsOwnShard) {
  const auto s = shard_from_slurm_env(env_of(array_env(3, 1, 4)));
  EXPECT_EQ(s.index, 3);
  EXPECT_EQ(s.count, 4);
}

TEST(SlurmShard, ZeroBasedAndOffsetArraysMapOntoOneToN) {
  EXPECT_EQ(shard_from_slurm_env(env_of(array_env(0, 0, 4))).index, 1);
  EXPECT_EQ(shard_from_slurm_env(env_of(array_env(3, 0, 4))).index, 4);
  const auto s = shard_from_slurm_env(env_of(array_env(102, 101, 4)));  // --array=101-104
  EXPECT_EQ(s.index, 2);
  EXPECT_EQ(s.count, 4);
}

TEST(SlurmShard, EveryTaskOfAnArrayGetsADistinctShardCoveringOneToN) {
  for (int min : {0, 1, 7, 1000})
    for (int count : {1, 2, 5, 64}) {
      std::set<int> seen;
      for (int id = min; id < min + count; ++id) {
        const auto s = shard_from_slurm_env(env_of(array_env(id, min, count)));
        EXPECT_EQ(s.count, count);
        seen.insert(s.index);
      }
      ASSERT_EQ(static_cast<int>(seen.size()), count) << "min " << min << " count " << count;
      EXPECT_EQ(*seen.begin(), 1);
      EXPECT_EQ(*seen.rbegin(), count);
    }
}

TEST(SlurmShard, MaxIsOptional) {
  auto vars = array_env(5, 5, 2);
  vars.erase("SLURM_ARRAY_TASK_MAX");
  EXPECT_EQ(shard_from_slurm_env(env_of(vars)).index, 1);
}

TEST(SlurmShard, OutsideAnyJobSaysSo) {
  const auto msg = error_of([] { shard_from_slurm_env(env_of({})); });
  EXPECT_THAT(msg, HasSubstr("SLURM_ARRAY_TASK_ID is not set"));
  EXPECT_THAT(msg, HasSubstr("not running inside a Slurm job array"));
}

TEST(SlurmShard, PlainJobIsNotAnArray) {
  const auto msg = error_of([] { shard_from_slurm_env(env_of({{"SLURM_JOB_ID", "42"}})); });
  EXPECT_THAT(msg, HasSubstr("Slurm job 42 is not an array job"));
}

TEST(SlurmShard, MissingCompanionVariableIsNamed) {
  for (const char* name : {"SLURM_ARRAY_TASK_COUNT", "SLURM_ARRAY_TASK_MIN"}) {
    auto vars = array_env(2, 1, 4);
    vars.erase(name);
    const auto msg = error_of([&] { shard_from_slurm_env(env_of(vars)); });
    EXPECT_THAT(msg, HasSubstr(std::string(name) + " is not set")) << msg;
  }
}

TEST(SlurmShard, NonIntegerValueIsNamedWithItsValue) {
  for (const char* bad : {"", "x3", "-1", "3.0", "2 ", "99999999999"}) {
    auto vars = array_env(2, 1, 4);
    vars["SLURM_ARRAY_TASK_COUNT"] = bad;
    const auto msg = error_of([&] { shard_from_slurm_env(env_of(vars)); });
    EXPECT_THAT(msg, HasSubstr("SLURM_ARRAY_TASK_COUNT='" + std::string(bad) + "'")) << msg;
  }
}

TEST(SlurmShard, InconsistentVariablesAreRefused) {
  auto outside = array_env(2, 1, 4);
  outside["SLURM_ARRAY_TASK_ID"] = "9";
  EXPECT_THAT(error_of([&] { shard_from_slurm_env(env_of(outside)); }),
              HasSubstr("SLURM_ARRAY_TASK_ID=9 is outside the array 1-4"));
  auto below = array_env(2, 1, 4);
  below["SLURM_ARRAY_TASK_ID"] = "0";
  EXPECT_THAT(error_of([&] { shard_from_slurm_env(env_of(below)); }), HasSubstr("outside the array 1-4"));
  // --array=1-9:2 has tasks 1,3,5,7,9: COUNT=5 but MAX-MIN+1=9.
  const auto stepped = env_of({{"SLURM_ARRAY_TASK_ID", "3"},
                               {"SLURM_ARRAY_TASK_MIN", "1"},
                               {"SLURM_ARRAY_TASK_MAX", "9"},
                               {"SLURM_ARRAY_TASK_COUNT", "5"}});
  EXPECT_THAT(error_of([&] { shard_from_slurm_env(stepped); }), HasSubstr("not contiguous"));
  auto zero = array_env(0, 0, 1);
  zero["SLURM_ARRAY_TASK_COUNT"] = "0";
  zero.erase("SLURM_ARRAY_TASK_MAX");
  EXPECT_THAT(error_of([&] { shard_from_slurm_env(env_of(zero)); }), HasSubstr("SLURM_ARRAY_TASK_COUNT=0"));
}

// --- scripts -----------------------------------------------------------------------------------

SlurmStudy example_study(const std::string& out) {
  SlurmStudy s;
  s.accelbench_exe = "/opt/accel bench/bin/accelbench";
  s.scenario_path = "/data/it's a scenario.yaml";
  s.out_dir = out;
  s.shards = 4;
  s.trials = 200;
  s.seed = 7;
  s.set_overrides = {"sensor.noise_density_ug_rthz=80", "montecarlo.trials=5"};
  return s;
}

TEST(SlurmScripts, ArrayScriptFixesOutputsAndRunsTheSlurmShard) {
  const auto s = example_study("/scratch/study");
  const auto t = slurm_array_script(s);
  EXPECT_THAT(t, HasSubstr("#SBATCH --array=1-4\n"));
  EXPECT_THAT(t, HasSubstr("#SBATCH --output=/scratch/study/logs/shard-%a.out\n"));
  EXPECT_THAT(t, HasSubstr("#SBATCH --error=/scratch/study/logs/shard-%a.err\n"));
  EXPECT_THAT(t, HasSubstr("#SBATCH --chdir=/scratch/study\n"));
  EXPECT_THAT(t, HasSubstr("#SBATCH --cpus-per-task=1\n"));
  EXPECT_THAT(t, HasSubstr("--shard slurm"));
  EXPECT_THAT(t, Not(HasSubstr("--partition")));
  EXPECT_THAT(t, Not(HasSubstr("--time")));
  EXPECT_EQ(t.rfind("#!/bin/bash\n", 0), 0u);
}

TEST(SlurmScripts, PartitionAndTimeAppearOnlyWhenGiven) {
  auto s = example_study("/scratch/study");
  s.partition = "short";
  s.time_limit = "0:30:00";
  s.cpus_per_task = 8;
  for (const auto& t : {slurm_array_script(s), slurm_merge_script(s)}) {
    EXPECT_THAT(t, HasSubstr("#SBATCH --partition=short\n"));
    EXPECT_THAT(t, HasSubstr("#SBATCH --time=0:30:00\n"));
  }
  EXPECT_THAT(slurm_array_script(s), HasSubstr("#SBATCH --cpus-per-task=8\n"));
  EXPECT_THAT(slurm_array_script(s), HasSubstr("--threads 8"));
}

TEST(SlurmScripts, MergeScriptIsCancelledWhenAShardFails) {
  const auto t = slurm_merge_script(example_study("/scratch/study"));
  EXPECT_THAT(t, HasSubstr("#SBATCH --kill-on-invalid-dep=yes\n"));
  EXPECT_THAT(t, HasSubstr("#SBATCH --output=/scratch/study/logs/merge.out\n"));
  EXPECT_THAT(t, Not(HasSubstr("--array")));
  const auto submit = slurm_submit_script(example_study("/scratch/study"));
  EXPECT_THAT(submit, HasSubstr("--dependency=afterok:\"$array\""));
}

TEST(SlurmScripts, ValidationNamesTheField) {
  auto s = example_study("/scratch/my study");
  EXPECT_THAT(error_of([&] { validate(s); }), HasSubstr("--out '/scratch/my study' contains ' '"));
  s = example_study("/scratch/100%");
  EXPECT_THAT(error_of([&] { validate(s); }), HasSubstr("contains '%'"));
  s = example_study("/scratch/study");
  s.time_limit = "1h";
  EXPECT_THAT(error_of([&] { validate(s); }), HasSubstr("--time '1h' is not a Slurm time limit"));
  for (const char* ok : {"30", "30:00", "1:00:00", "2-12", "2-12:30", "2-12:30:00", "UNLIMITED"}) {
    s.time_limit = ok;
    EXPECT_NO_THROW(validate(s)) << ok;
  }
  s = example_study("/scratch/study");
  s.shards = 0;
  EXPECT_THAT(error_of([&] { validate(s); }), HasSubstr("--shards 0"));
  s = example_study("/scratch/study");
  s.trials = 3;
  EXPECT_THAT(error_of([&] { validate(s); }), HasSubstr("--trials 3 is fewer than --shards 4"));
  s = example_study("/scratch/study");
  s.partition = "a b";
  EXPECT_THAT(error_of([&] { validate(s); }), HasSubstr("--partition 'a b'"));
}

TEST(SlurmScripts, ShellQuoteSurvivesAShell) {
  for (const std::string text : {"plain", "with space", "it's", "'", "$HOME `x` \"q\" \\ ;|&*?", ""}) {
    const auto r = run_command({"bash", "-c", "printf %s " + shell_quote(text)}, 10.0);
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out, text);
  }
}

// The scripts, run by bash with the variables Slurm sets, call accelbench with the right
// arguments: a stand-in accelbench records them, one per line.
TEST(SlurmScripts, ScriptsRunTheRightCommandsUnderBash) {
  TempDir dir;
  const auto record = (dir.path / "args").string();
  auto s = example_study((dir.path / "study").string());
  s.accelbench_exe =
      dir.file("fake accelbench", "#!/bin/bash\nprintf '%s\\n' \"$@\" > " + shell_quote(record) + "\n", true);
  const auto layout = write_slurm_scripts(s);
  for (const auto& d : {layout.logs_dir, layout.shards_dir, layout.slurm_dir})
    EXPECT_TRUE(fs::is_directory(d));
  EXPECT_NE(fs::status(layout.submit_script).permissions() & fs::perms::owner_exec, fs::perms::none);

  const auto r = run_command({"env", "SLURM_ARRAY_TASK_ID=3", "SLURM_ARRAY_TASK_MIN=1",
                              "SLURM_ARRAY_TASK_COUNT=4", "bash", layout.array_script},
                             10.0);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(
      read_text(record),
      "run\n/data/it's a scenario.yaml\n--shard\nslurm\n--threads\n1\n--no-plots\n--trials\n200\n--seed\n7\n"
      "--set\nsensor.noise_density_ug_rthz=80\n--set\nmontecarlo.trials=5\n--out\n" +
          layout.shard_dir(3) + "\n");

  const auto m = run_command({"bash", layout.merge_script}, 10.0);
  ASSERT_EQ(m.exit_code, 0) << m.err;
  std::string expected = "merge\n";
  for (int i = 1; i <= 4; ++i) expected += layout.shard_dir(i) + "\n";
  expected += "--out\n" + s.out_dir + "\n";
  EXPECT_EQ(read_text(record), expected);
}

// --- child processes ---------------------------------------------------------------------------

TEST(SlurmCommands, RunCommandCapturesBothStreamsAndTheExitCode) {
  const auto r = run_command({"bash", "-c", "echo out; echo err >&2; exit 3"}, 10.0);
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.out, "out\n");
  EXPECT_EQ(r.err, "err\n");
  EXPECT_FALSE(r.timed_out);
}

TEST(SlurmCommands, RunCommandKillsAChildThatHangs) {
  const auto r = run_command({"sleep", "30"}, 0.3);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.exit_code, 128 + 9);
}

TEST(SlurmCommands, MissingProgramIsAnError) {
  EXPECT_THAT(error_of([] { run_command({"accelbench-no-such-program"}, 5.0); }),
              HasSubstr("cannot run 'accelbench-no-such-program'"));
}

TEST(SlurmCommands, SbatchParsableOutput) {
  EXPECT_EQ(parse_sbatch_job_id("1234\n"), "1234");
  EXPECT_EQ(parse_sbatch_job_id("1234;cluster\n"), "1234");
  EXPECT_THAT(error_of([] { parse_sbatch_job_id("Submitted batch job 5\n"); }),
              HasSubstr("expected a job id"));
  EXPECT_THAT(error_of([] { parse_sbatch_job_id(""); }), HasSubstr("expected a job id"));
}

// Records as printed by Slurm 22.05 (`scontrol show job ID -o`), trimmed of fields not used.
const char* kArrayRecords =
    "JobId=6 ArrayJobId=6 ArrayTaskId=4 JobName=wrap UserId=root(0) JobState=COMPLETED Reason=None "
    "Dependency=(null) ExitCode=0:0 RunTime=00:00:00 StdErr=/tmp/sl-t/6_4.out Power= \n"
    "JobId=9 ArrayJobId=6 ArrayTaskId=2 JobName=wrap UserId=root(0) JobState=FAILED Reason=NonZeroExitCode "
    "Dependency=(null) ExitCode=1:0 RunTime=00:00:01 Power= \n"
    "JobId=8 ArrayJobId=6 ArrayTaskId=1 JobName=wrap JobState=COMPLETED Reason=None ExitCode=0:0 Power= \n"
    "JobId=10 ArrayJobId=6 ArrayTaskId=3 JobName=wrap JobState=CANCELLED Reason=None ExitCode=0:15 Power= \n";
const char* kMergeNeverRecord =
    "JobId=7 JobName=wrap UserId=root(0) JobState=PENDING Reason=DependencyNeverSatisfied "
    "Dependency=afterok:6_*(failed) ExitCode=0:0 Power= \n";

TEST(SlurmCommands, ScontrolRecords) {
  const auto jobs = parse_scontrol_jobs(kArrayRecords);
  ASSERT_EQ(jobs.size(), 4u);
  EXPECT_EQ(jobs[1].job_id, "9");
  EXPECT_EQ(jobs[1].array_job_id, "6");
  EXPECT_EQ(jobs[1].array_task_id, "2");
  EXPECT_EQ(jobs[1].state, "FAILED");
  EXPECT_EQ(jobs[1].reason, "NonZeroExitCode");
  EXPECT_EQ(jobs[1].exit_code, 1);
  EXPECT_EQ(jobs[3].exit_signal, 15);
  EXPECT_TRUE(jobs[1].finished());
  const auto merge = parse_scontrol_jobs(kMergeNeverRecord);
  ASSERT_EQ(merge.size(), 1u);
  EXPECT_TRUE(merge[0].array_job_id.empty());
  EXPECT_FALSE(merge[0].finished());
  EXPECT_THAT(error_of([] { parse_scontrol_jobs("garbage line\n"); }), HasSubstr("line 1 has no JobId"));
}

// Stand-in sbatch and scontrol: sbatch records its arguments and prints ids 500, 501;
// scontrol prints canned records per job id.
struct FakeSlurm {
  TempDir dir;
  std::string sbatch, scontrol, sbatch_log;
  FakeSlurm(const std::string& array_records, const std::string& merge_records) {
    sbatch_log = (dir.path / "sbatch.log").string();
    const auto counter = (dir.path / "n").string();
    sbatch = dir.file("sbatch",
                      "#!/bin/bash\necho \"$*\" >> " + shell_quote(sbatch_log) + "\nn=$(cat " +
                          shell_quote(counter) + " 2>/dev/null || echo 500)\necho $((n + 1)) > " +
                          shell_quote(counter) + "\necho \"$n;cl\"\n",
                      true);
    dir.file("array.txt", array_records);
    dir.file("merge.txt", merge_records);
    scontrol =
        dir.file("scontrol",
                 "#!/bin/bash\ncase \"$3\" in 500) cat " + shell_quote((dir.path / "array.txt").string()) +
                     ";; 501) cat " + shell_quote((dir.path / "merge.txt").string()) +
                     ";; *) echo 'slurm_load_jobs error: Invalid job id specified' >&2; exit 1;; esac\n",
                 true);
  }
};

TEST(SlurmSubmit, MergeDependsOnTheArray) {
  FakeSlurm fake("", "");
  const auto layout = slurm_layout("/scratch/study");
  const auto jobs = submit_slurm(layout, fake.sbatch);
  EXPECT_EQ(jobs.array_job_id, "500");
  EXPECT_EQ(jobs.merge_job_id, "501");
  EXPECT_EQ(read_text(fake.sbatch_log),
            "--parsable /scratch/study/slurm/array.sbatch\n"
            "--parsable --dependency=afterok:500 /scratch/study/slurm/merge.sbatch\n");
}

TEST(SlurmSubmit, WaitNamesTheFailedShardsAndTheirLogs) {
  FakeSlurm fake(kArrayRecords, kMergeNeverRecord);
  const auto layout = slurm_layout("/scratch/study");
  const auto o = wait_slurm({"500", "501"}, layout, 10.0, 0.05, fake.scontrol);
  EXPECT_FALSE(o.merged);
  EXPECT_EQ(o.failed_shards, (std::vector<int>{2, 3}));
  EXPECT_THAT(o.message, HasSubstr("2 of 4 shards failed, so merge job 501 did not run"));
  EXPECT_THAT(o.message, HasSubstr("shard 2 (job 9): FAILED exit 1, log /scratch/study/logs/shard-2.err"));
  EXPECT_THAT(o.message, HasSubstr("shard 3 (job 10): CANCELLED exit 0 signal 15"));
}

TEST(SlurmSubmit, WaitReportsAMergedStudy) {
  const std::string done =
      "JobId=6 ArrayJobId=6 ArrayTaskId=1 JobState=COMPLETED Reason=None ExitCode=0:0\n"
      "JobId=8 ArrayJobId=6 ArrayTaskId=2 JobState=COMPLETED Reason=None ExitCode=0:0\n";
  FakeSlurm fake(done, "JobId=7 JobState=COMPLETED Reason=None ExitCode=0:0\n");
  const auto o = wait_slurm({"500", "501"}, slurm_layout("/s"), 10.0, 0.05, fake.scontrol);
  EXPECT_TRUE(o.merged);
  EXPECT_TRUE(o.failed_shards.empty());
  EXPECT_EQ(o.merge_state, "COMPLETED");
}

TEST(SlurmSubmit, WaitGivesUpAfterItsTimeout) {
  FakeSlurm fake("JobId=6 ArrayJobId=6 ArrayTaskId=1 JobState=RUNNING Reason=None ExitCode=0:0\n",
                 "JobId=7 JobState=PENDING Reason=Dependency ExitCode=0:0\n");
  const auto msg = error_of([&] {
    wait_slurm({"500", "501"}, slurm_layout("/s"), 0.3, 0.05, fake.scontrol);
  });
  EXPECT_THAT(msg, HasSubstr("is not done"));
  EXPECT_THAT(msg, HasSubstr("scancel 500 501"));
}

}  // namespace
}  // namespace accelbench::study
