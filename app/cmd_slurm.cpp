// accelbench slurm: a sharded study as a Slurm job array plus a dependent merge job.
#include <fmt/core.h>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/model/types.hpp"  // accelbench::Error, the one error type of every library
#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/scale/slurm.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "commands.hpp"

namespace accelbench::app {

namespace {

struct SlurmOptions {
  std::string scenario;
  std::string out;
  int shards = 0;
  std::string partition;
  std::string time_limit;
  int cpus_per_task = 1;
  std::optional<std::int64_t> trials;
  std::optional<std::uint64_t> seed;
  std::vector<std::string> sets;
  std::string exe;
  std::string job_name = "accelbench";
  bool submit = false;
  bool wait = false;
  double wait_timeout_s = 3600.0;
  bool allow_external = false;
};

std::string absolute(const std::string& path) {
  return std::filesystem::absolute(std::filesystem::path(path)).lexically_normal().string();
}

int run_slurm(const SlurmOptions& o) {
  namespace fs = std::filesystem;
  if (o.wait && !o.submit) throw Error("slurm: --wait needs --submit");
  if (!fs::is_regular_file(o.scenario))
    throw Error(fmt::format("slurm: scenario file '{}' not found", o.scenario));
  // The shards run the scenario's programs on the cluster: consent here, passed on to them.
  study::require_external_consent(study::load_scenario(o.scenario, o.sets).calibration, {}, o.allow_external,
                                  "slurm");
  study::SlurmStudy s;
  // The tasks run on compute nodes with their own working directory: every path is absolute.
  std::error_code ec;
  s.accelbench_exe = o.exe.empty() ? fs::read_symlink("/proc/self/exe", ec).string() : absolute(o.exe);
  if (s.accelbench_exe.empty()) throw Error("slurm: cannot tell this program's path; give --accelbench PATH");
  if (!o.exe.empty() && !fs::is_regular_file(s.accelbench_exe))
    throw Error(fmt::format("slurm: --accelbench '{}' is not a file", o.exe));
  s.scenario_path = absolute(o.scenario);
  s.out_dir = absolute(o.out);
  s.shards = o.shards;
  s.partition = o.partition;
  s.time_limit = o.time_limit;
  s.cpus_per_task = o.cpus_per_task;
  s.trials = o.trials;
  s.seed = o.seed;
  s.set_overrides = o.sets;
  s.job_name = o.job_name;
  s.allow_external = o.allow_external;
  const auto layout = study::write_slurm_scripts(s);
  fmt::print("wrote {} ({} shards), {} and {}\n", layout.array_script, s.shards, layout.merge_script,
             layout.submit_script);
  fmt::print("logs go to {}, shard results to {}/<i>, the merged study to {}\n", layout.logs_dir,
             layout.shards_dir, s.out_dir);
  if (!o.submit) {
    fmt::print("submit with: bash {}\n", layout.submit_script);
    return kExitOk;
  }
  const auto jobs = study::submit_slurm(layout);
  fmt::print("array job {}\nmerge job {}\n", jobs.array_job_id, jobs.merge_job_id);
  std::fflush(stdout);
  if (!o.wait) return kExitOk;
  const auto outcome = study::wait_slurm(jobs, layout, o.wait_timeout_s);
  if (outcome.merged) {
    fmt::print("{}\n", outcome.message);
    return kExitOk;
  }
  fmt::print(stderr, "accelbench slurm: {}\n", outcome.message);
  return kExitFailure;
}

}  // namespace

void register_slurm(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<SlurmOptions>();
  auto* sub = app.add_subcommand("slurm", "write (and submit) a Slurm job array for a sharded study");
  sub->add_option("scenario", opt->scenario, "scenario file")->required();
  sub->add_option("--shards", opt->shards, "number of shards (array tasks)")
      ->required()
      ->check(CLI::PositiveNumber);
  sub->add_option("--out", opt->out, "study directory: scripts, logs, shards and the merged result")
      ->required();
  sub->add_option("--partition", opt->partition, "Slurm partition (default: the cluster's default)");
  sub->add_option("--time", opt->time_limit,
                  "time limit per shard and for the merge (Slurm syntax, e.g. 1:00:00)");
  sub->add_option("--cpus-per-task", opt->cpus_per_task, "CPUs per shard, also its --threads")
      ->check(CLI::PositiveNumber);
  sub->add_option("--trials", opt->trials, "total trials, split over the shards (default: the scenario's)");
  sub->add_option("--seed", opt->seed, "study seed (default: the scenario's)");
  sub->add_option("--set", opt->sets, "scenario override key.path=value, passed to every shard (repeatable)");
  sub->add_option("--accelbench", opt->exe, "accelbench binary the tasks run (default: this one)");
  sub->add_option("--job-name", opt->job_name, "Slurm job name (the merge job gets a -merge suffix)");
  sub->add_flag("--allow-external", opt->allow_external,
                "let the scenario's external estimators (calibration.external) run their programs in every "
                "shard; without it a "
                "scenario that names one is refused");
  sub->add_flag("--submit", opt->submit, "submit the array and the dependent merge job; prints both job ids");
  sub->add_flag(
      "--wait", opt->wait,
      "with --submit: wait until the study settles; exit 0 when merged, 1 naming the failed shards");
  sub->add_option("--wait-timeout", opt->wait_timeout_s, "seconds --wait waits at most (default 3600)")
      ->check(CLI::PositiveNumber);
  sub->callback([&run, opt] { run = [opt] { return run_slurm(*opt); }; });
}

}  // namespace accelbench::app
