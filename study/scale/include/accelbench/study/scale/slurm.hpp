#pragma once
// A sharded study as a Slurm job array: the array script, the dependent merge job, submission,
// waiting, and the shard a task runs, read from Slurm's array variables.
//
//   DIR/slurm/array.sbatch   #SBATCH --array=1-N; task i:  accelbench run SCENARIO --shard slurm --out
//   DIR/shards/i DIR/slurm/merge.sbatch   submitted with --dependency=afterok:<array job>:
//                                                      accelbench merge DIR/shards/1 … DIR/shards/N --out DIR
//   DIR/slurm/submit.sh      the two sbatch calls, for submitting by hand
//   DIR/logs/shard-<i>.out|err, DIR/logs/merge.out|err   (fixed in the scripts, never the submit directory)
//
// A task's shard (1-based) from the array variables, for any contiguous array (--array=1-N, 0-(N-1),
// 101-(100+N)):
//   index = SLURM_ARRAY_TASK_ID − SLURM_ARRAY_TASK_MIN + 1,   count = SLURM_ARRAY_TASK_COUNT,
//   valid only when MIN ≤ ID ≤ MIN + COUNT − 1 and (if set) SLURM_ARRAY_TASK_MAX = MIN + COUNT − 1.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/study/engine/shard.hpp"

namespace accelbench::study {

/// Looks up one environment variable; nullopt when unset.
using EnvLookup = std::function<std::optional<std::string>(const std::string& name)>;

/// The process environment (getenv).
EnvLookup process_env();

/// The shard of this Slurm array task ("--shard slurm"). Throws Error naming the variable and its
/// value when a variable is missing, not an integer, or inconsistent with the others (e.g. a
/// stepped or listed array, --array=1-9:2, where a task cannot know its shard).
ShardSpec shard_from_slurm_env(const EnvLookup& env);
ShardSpec shard_from_slurm_env();

/// What `accelbench slurm` turns into scripts. Paths are used as given: make them absolute.
struct SlurmStudy {
  std::string accelbench_exe;  ///< binary the tasks run (must be reachable from compute nodes)
  std::string scenario_path;
  std::string out_dir;
  int shards = 1;
  std::string partition;               ///< empty: the cluster's default partition
  std::string time_limit;              ///< per shard, Slurm syntax (e.g. 30, 1:00:00, 1-12); empty: default
  int cpus_per_task = 1;               ///< also the shard's --threads
  std::optional<std::int64_t> trials;  ///< total trials of the study (split over the shards)
  std::optional<std::uint64_t> seed;
  std::vector<std::string> set_overrides;  ///< --set key=value, passed to every shard
  std::string job_name = "accelbench";
  /// Pass --allow-external to every shard (the user allowed the scenario's external programs).
  bool allow_external = false;
};

/// Where the files of a study under out_dir go.
struct SlurmLayout {
  std::string slurm_dir, array_script, merge_script, submit_script, logs_dir, shards_dir;
  std::string shard_dir(int index) const;  ///< DIR/shards/<index>, index 1-based
  std::string shard_log(int index, bool err) const;
  std::string merge_log(bool err) const;
};
SlurmLayout slurm_layout(const std::string& out_dir);

/// Checks a study's fields; throws Error naming the field, its value and what was expected. No
/// value may hold a control character (a newline would end its script line); the values that go
/// into #SBATCH lines (--out, --partition, the job name) no blank, quote, backslash or '%'
/// either. Every value outside #SBATCH lines is written as one shell_quote'd word.
void validate(const SlurmStudy& study);

/// Script texts (pure; validate() first).
std::string slurm_array_script(const SlurmStudy& study);
std::string slurm_merge_script(const SlurmStudy& study);
std::string slurm_submit_script(const SlurmStudy& study);

/// Validates, creates DIR/slurm, DIR/logs, DIR/shards and writes the three scripts.
SlurmLayout write_slurm_scripts(const SlurmStudy& study);

/// A finished sbatch or scontrol, as the messages about it report it.
struct CommandResult {
  int exit_code = -1;      ///< exit status, or 128 + signal (as a shell reports it)
  bool timed_out = false;  ///< killed after timeout_s
  std::string out, err;
};
/// Runs argv (argv[0] looked up in PATH) without a shell through run_subprocess
/// (sys/subprocess.hpp: own process group, stdin /dev/null), capturing stdout and stderr; after
/// timeout_s the group gets SIGKILL. Throws Error "cannot run 'ARGV0': <reason>" when it cannot
/// be started.
CommandResult run_command(const std::vector<std::string>& argv, double timeout_s);

/// The job id in `sbatch --parsable` output ("123" or "123;cluster"). Throws Error otherwise.
std::string parse_sbatch_job_id(const std::string& parsable_output);

struct SlurmSubmission {
  std::string array_job_id, merge_job_id;
};
/// Submits the array, then the merge job with --dependency=afterok:<array job id>.
SlurmSubmission submit_slurm(const SlurmLayout& layout, const std::string& sbatch = "sbatch");

/// One record of `scontrol show job ID -o` (one line per array task, or per pending task range).
struct SlurmJobRecord {
  std::string job_id;
  std::string array_job_id;   ///< empty for a job that is not part of an array
  std::string array_task_id;  ///< "3", or a range "2-4" for tasks still pending together
  std::string state;          ///< JobState, e.g. PENDING, RUNNING, COMPLETED, FAILED, CANCELLED
  std::string reason;         ///< Reason, e.g. None, Dependency, DependencyNeverSatisfied
  int exit_code = 0;          ///< ExitCode=<code>:<signal>
  int exit_signal = 0;
  bool finished() const;  ///< in a terminal state (not pending/running/completing/suspended...)
};
/// Parses `scontrol show job -o` output (one job per line). Throws Error on a line without JobId.
std::vector<SlurmJobRecord> parse_scontrol_jobs(const std::string& text);

/// The outcome of a submitted study, once it has settled.
struct SlurmOutcome {
  bool merged = false;                 ///< the merge job completed with exit 0
  std::string merge_state;             ///< its final state (or PENDING + reason when it can never run)
  std::vector<SlurmJobRecord> shards;  ///< the array's task records
  std::vector<int> failed_shards;      ///< 1-based shard indices (array tasks) not COMPLETED
  std::string message;                 ///< one paragraph naming what failed and where the logs are
};
/// Polls scontrol every poll_s until the merge job has finished (or can never run because a
/// shard failed) and no array task is still pending or running; throws Error after timeout_s
/// naming the jobs still active (they keep running; scancel them).
SlurmOutcome wait_slurm(const SlurmSubmission& jobs, const SlurmLayout& layout, double timeout_s,
                        double poll_s = 1.0, const std::string& scontrol = "scontrol");

}  // namespace accelbench::study
