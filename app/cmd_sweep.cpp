// accelbench sweep: Monte Carlo at every point of a grid of scenario values.
#include <fmt/core.h>

#include <memory>

#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/scale/slurm.hpp"
#include "accelbench/study/scale/sweep.hpp"
#include "accelbench/study/sys/progress.hpp"
#include "commands.hpp"
#include "output_flags.hpp"

namespace accelbench::app {

namespace {
struct SweepArgs {
  std::string scenario, out;
  std::vector<std::string> vary, sets, methods;
  std::optional<int> trials;
  int threads = 1;
  std::optional<std::uint64_t> seed;
  bool no_plots = false, quiet = false, allow_external = false;
  std::string shard = "1/1";
  std::string fidelity = "sample";
  OutputFlags flags;
};
}  // namespace

void register_sweep(CLI::App& app, Runner& run) {
  auto* sub = app.add_subcommand(
      "sweep", "Monte Carlo over a grid of scenario values (RMSE and CRLB vs the swept key)");
  auto a = std::make_shared<SweepArgs>();
  sub->add_option("scenario", a->scenario, "scenario YAML file")->required();
  sub->add_option("--vary", a->vary, "key=START:STOP:STEPS[:log|:lin] (repeatable: a Cartesian grid)")
      ->required();
  sub->add_option("--trials", a->trials, "trials per grid point (default: the scenario's)");
  sub->add_option("--threads", a->threads, "worker threads")->default_val(1);
  sub->add_option("--seed", a->seed, "seed (default: the scenario's)");
  sub->add_option("--set", a->sets, "override a scenario key at every point: key.path=value (repeatable)");
  sub->add_option("--method", a->methods, "estimators (repeatable; default: the scenario's)");
  sub->add_option("--out", a->out, "output directory (sweep.csv, figures, points/<k>/)")->required();
  sub->add_option("--shard", a->shard,
                  "run grid-point block I/N (1-based, contiguous), or 'slurm' for the job array's task; "
                  "the same sweep without --shard then collects the points");
  sub->add_option("--fidelity", a->fidelity,
                  "sample or means, as run's (every point's summary.json says which)")
      ->default_val("sample");
  sub->add_flag("--no-plots", a->no_plots, "skip the figures");
  sub->add_flag("--quiet", a->quiet, "no progress");
  add_output_flags(sub, a->flags,
                   "replace another sweep in --out (sweep.csv, figures and points of another study removed "
                   "first); not with --shard");
  sub->add_flag(
      "--allow-external", a->allow_external,
      "let the scenario's external estimators (calibration.external) run their programs; without it a "
      "scenario that names one is refused");
  sub->callback([&run, a] {
    run = [a]() -> int {
      study::SweepOptions o;
      o.scenario_path = a->scenario;
      o.sets = a->sets;
      for (const auto& v : a->vary) o.axes.push_back(study::parse_vary(v));
      o.trials = a->trials;
      o.threads = a->threads;
      o.seed = a->seed;
      o.methods = a->methods;
      o.out_dir = a->out;
      o.plots = !a->no_plots;
      o.allow_external = a->allow_external;
      o.shard = a->shard == "slurm" ? study::shard_from_slurm_env() : study::parse_shard(a->shard);
      o.progress = !a->quiet && study::ProgressBar::stderr_is_terminal();
      study::InterruptGuard guard;
      o.stop = guard.flag();
      o.force = a->flags.force;
      o.max_memory = a->flags.max_memory;
      o.fidelity = a->fidelity;
      const study::SweepResult r = study::run_sweep(o);
      fmt::print("sweep: {} of {} points{}\nwrote {}\n", r.points_done, r.points,
                 o.fidelity == "means" ? " (means level)" : "", r.csv_path);
      for (const auto& p : r.plots) fmt::print("      {}\n", p);
      if (r.interrupted) {
        fmt::print(stderr, "accelbench sweep: interrupted after {} of {} points\n", r.points_done, r.points);
        return kExitInterrupted;
      }
      if (!r.complete)
        fmt::print(
            "sweep shard {}: {} of the grid's {} points are on disk; run the same sweep without --shard "
            "once every shard is done to collect them\n",
            o.shard.str(), r.points_done, r.points);
      return kExitOk;
    };
  });
}

}  // namespace accelbench::app
