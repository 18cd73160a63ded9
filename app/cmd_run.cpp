// accelbench run: Monte Carlo study of a scenario against the Cramér–Rao bound.
#include <fmt/core.h>

#include <memory>
#include <string>
#include <vector>

#include "accelbench/study/engine/external_estimator.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/scale/resume.hpp"
#include "accelbench/study/scale/slurm.hpp"
#include "accelbench/study/sys/progress.hpp"
#include "commands.hpp"
#include "output_flags.hpp"

namespace accelbench::app {

namespace {
struct RunArgs {
  std::string scenario;
  std::optional<int> trials;
  int threads = 1;
  std::optional<std::uint64_t> seed;
  std::string shard = "1/1";
  std::vector<std::string> sets;
  std::vector<std::string> methods;
  std::string out;
  bool no_plots = false;
  bool quiet = false;
  bool allow_external = false;
  std::string resume;
  std::string fidelity = "sample";
  OutputFlags flags;
};
}  // namespace

void register_run(CLI::App& app, Runner& run) {
  auto* sub = app.add_subcommand("run", "Monte Carlo study of a scenario against the Cramér–Rao bound");
  auto a = std::make_shared<RunArgs>();
  sub->add_option("scenario", a->scenario, "scenario YAML file (not with --resume)");
  sub->add_option("--trials", a->trials,
                  "total trials of the study (default: the scenario's montecarlo.trials)");
  sub->add_option("--threads", a->threads, "worker threads (results do not depend on it)")->default_val(1);
  sub->add_option("--seed", a->seed, "seed (default: the scenario's)");
  sub->add_option(
      "--shard", a->shard,
      "run shard I/N of the trials (1-based, contiguous blocks), or 'slurm' for the job array's task");
  sub->add_option("--set", a->sets, "override a scenario key: key.path=value (repeatable)");
  sub->add_option(
      "--method", a->methods,
      "estimators to run (repeatable; default: the scenario's calibration.methods; external:NAME too; "
      "all: every method the scenario's poses support)");
  sub->add_option("--out", a->out, "output directory (trials.csv, summary.json, figures)");
  sub->add_option("--fidelity", a->fidelity,
                  "sample (readings and detection every trial) or means (the interval means drawn from "
                  "their joint distribution, the intervals of one detection; the methods that read samples "
                  "are left out; docs/studies.md)")
      ->default_val("sample");
  sub->add_flag("--no-plots", a->no_plots, "skip the figures");
  sub->add_flag("--quiet", a->quiet, "no progress bar and no table");
  sub->add_flag(
      "--allow-external", a->allow_external,
      "let the scenario's external estimators (calibration.external) run their programs; without it a "
      "scenario that names one is refused (give it again with --resume)");
  sub->add_option("--resume", a->resume,
                  "continue the interrupted study in DIR (scenario, seed, trials, shard and methods from "
                  "DIR/summary.json; the finished trials of DIR/trials.csv are kept)");
  add_output_flags(
      sub, a->flags,
      "replace the study in --out if it is another one (its trials.csv, summary.json, figures and "
      ".work are removed first; other files are left alone)");
  sub->callback([&run, a] {
    run = [a]() -> int {
      study::RunRequest req;
      study::RunOptions& opt = req.options;
      if (!a->resume.empty()) {
        if (!a->scenario.empty() || a->trials || a->seed || a->shard != "1/1" || !a->sets.empty() ||
            !a->methods.empty() || !a->out.empty() || a->flags.force || a->fidelity != "sample")
          throw Error(
              "run --resume DIR takes the scenario, --trials, --seed, --shard, --set, --method, --fidelity "
              "and --out "
              "from DIR/summary.json; give only --threads, --no-plots, --quiet, --max-memory, "
              "--allow-external "
              "with it");
        req.resume_dir = a->resume;
      } else {
        if (a->scenario.empty()) throw Error("run: a SCENARIO file is required (or --resume DIR)");
        if (a->out.empty()) throw Error("run: --out DIR is required");
        req.scenario_path = a->scenario;
        req.sets = a->sets;
        opt.trials = a->trials;
        opt.seed = a->seed;
        opt.shard = a->shard == "slurm" ? study::shard_from_slurm_env() : study::parse_shard(a->shard);
        opt.out_dir = a->out;
        opt.methods = a->methods;
        opt.fidelity = a->fidelity;
      }
      opt.threads = a->threads;
      opt.plots = !a->no_plots;
      opt.allow_external = a->allow_external;
      opt.progress = !a->quiet && study::ProgressBar::stderr_is_terminal();
      opt.force = a->flags.force;
      opt.max_memory = a->flags.max_memory;
      study::InterruptGuard guard;
      opt.stop = guard.flag();
      const study::RunOutcome oc = study::start_run(req);
      if (oc.nothing_to_do) {
        fmt::print("run --resume {}: the study there is complete; nothing to do\n", oc.out_dir);
        return kExitOk;
      }
      const study::RunResult& r = oc.result;
      if (!r.note.empty()) fmt::print("run: {}\n", r.note);
      if (!req.resume_dir.empty())
        fmt::print("resumed {}: {} finished trials kept, {} run now\n", oc.out_dir, r.trials_resumed,
                   r.trials_done - r.trials_resumed);
      if (!a->quiet) fmt::print("{}", study::format_summary_table(r.summary));
      fmt::print(
          "{} trials in {:.2f} s ({:.0f} trials/s, {} thread{}, {:.0f} µs of CPU per trial{})\nwrote {}\n    "
          "  "
          "{}\n",
          r.trials_done, r.wall_s, r.wall_s > 0 ? static_cast<double>(r.trials_done) / r.wall_s : 0.0,
          a->threads, a->threads == 1 ? "" : "s",
          r.summary["timing"].value("trial_loop_cpu_us_per_trial", 0.0),
          study::summary_fidelity(r.summary) == "means" ? ", means level" : "", r.summary_path,
          r.trials_path);
      for (const auto& p : r.plots) fmt::print("      {}\n", p);
      if (r.kept_trial_dirs > 0)
        fmt::print(
            "kept the scratch directories of {} failed external trial{} in {}/<method>/<trial>/ (log.txt)\n",
            r.kept_trial_dirs, r.kept_trial_dirs == 1 ? "" : "s", r.work_dir);
      if (!r.complete) {
        fmt::print(
            stderr,
            "accelbench run: interrupted after {} trials; partial summary (\"complete\": false) written\n",
            r.trials_done);
        return kExitInterrupted;
      }
      return kExitOk;
    };
  });
}

}  // namespace accelbench::app
