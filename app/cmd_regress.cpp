// accelbench regress: fixed-seed studies against a stored accuracy baseline.
#include <fmt/core.h>

#include <memory>

#include "accelbench/study/scale/regress.hpp"
#include "accelbench/study/sys/progress.hpp"
#include "commands.hpp"

namespace accelbench::app {

void register_regress(CLI::App& app, Runner& run) {
  auto* sub = app.add_subcommand("regress",
                                 "compare fixed-seed studies with an accuracy baseline (exit 1 when worse)");
  auto o = std::make_shared<study::RegressOptions>();
  sub->add_option("scenarios", o->scenarios, "scenario YAML files")->required();
  sub->add_option("--baseline", o->baseline_path, "baseline JSON file")->required();
  sub->add_flag("--update", o->update, "run the studies and write the baseline");
  sub->add_option("--sigma", o->sigma, "tolerance in Monte Carlo standard errors")->default_val(3.0);
  sub->add_option("--trials", o->trials,
                  "trials per scenario (default: the baseline's, else the scenario's)");
  sub->add_option("--threads", o->threads, "worker threads")->default_val(1);
  sub->add_option("--set", o->sets, "override a scenario key: key.path=value (repeatable)");
  sub->add_option("--out", o->out_dir, "where the studies write (default: a temporary directory)");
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
      return r.ok ? kExitOk : kExitFailure;
    };
  });
}

}  // namespace accelbench::app
