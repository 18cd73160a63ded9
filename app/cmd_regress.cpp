// accelbench regress: fixed-seed studies against a stored accuracy baseline.
#include <fmt/core.h>

#include <memory>

#include "accelbench/study/scale/regress.hpp"
#include "accelbench/study/sys/progress.hpp"
#include "commands.hpp"

namespace accelbench::app {

namespace {
// Exit codes of regress (docs/studies.md): 0 nothing worse; 1 bad input or a study that could not
// run (as every command); 3 worse; 4 pairing broken (no verdict); 130 interrupted. Worse is not 1
// so that a script tells a regression from a broken invocation.
constexpr int kExitRegressWorse = 3;
constexpr int kExitPairingBroken = 4;
}  // namespace

void register_regress(CLI::App& app, Runner& run) {
  auto* sub = app.add_subcommand(
      "regress",
      "compare fixed-seed studies with an accuracy baseline (exit 3 when worse, 4 when pairing broke)");
  auto o = std::make_shared<study::RegressOptions>();
  sub->add_option("scenarios", o->scenarios, "scenario YAML files")->required();
  sub->add_option("--baseline", o->baseline_path, "baseline JSON file")->required();
  sub->add_flag("--update", o->update, "run the studies and write the baseline (atomically)");
  sub->add_flag("--overwrite", o->overwrite, "let --update replace the scenarios of an existing baseline");
  sub->add_option("--alpha", o->gate.alpha, "family-wise false-alarm rate of the paired gate per run")
      ->default_val(1e-3);
  sub->add_option("--min-change", o->gate.min_change,
                  "relative RMSE change below which the paired gate flags nothing")
      ->default_val(0.005);
  sub->add_option("--min-correlation", o->gate.min_correlation,
                  "median per-trial error correlation below which pairing is broken")
      ->default_val(0.7);
  sub->add_option("--sigma", o->sigma, "tolerance in Monte Carlo standard errors (format-1 baselines)")
      ->default_val(3.0);
  sub->add_option("--trials", o->trials,
                  "trials per scenario (default: the baseline's, else the scenario's)");
  sub->add_option("--threads", o->threads, "worker threads")->default_val(1);
  sub->add_option("--set", o->sets, "override a scenario key: key.path=value (repeatable)");
  sub->add_option("--out", o->out_dir,
                  "where the studies write (default: a new temporary directory, removed after)");
  sub->add_flag("--force", o->force, "replace other studies in --out (as run --force)");
  sub->add_option("--max-memory", o->max_memory,
                  "refuse a study whose estimated memory exceeds SIZE (e.g. 2G; "
                  "default: half of this machine's memory)");
  sub->add_flag(
      "--allow-external", o->allow_external,
      "let the scenario's external estimators (calibration.external) run their programs; without it a "
      "scenario that names one is refused");
  sub->callback([&run, o] {
    run = [o]() -> int {
      study::InterruptGuard guard;
      o->stop = guard.flag();
      const study::RegressResult r = study::run_regress(*o);
      fmt::print("{}", r.table);
      if (r.interrupted) return kExitInterrupted;
      // A method whose pairing holds and got worse is worse, whatever another method's pairing.
      if (!r.worse.empty()) return kExitRegressWorse;
      return r.pairing_broken ? kExitPairingBroken : kExitOk;
    };
  });
}

}  // namespace accelbench::app
