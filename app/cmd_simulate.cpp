// accelbench simulate SCENARIO --out DIR [--trial K] [--set key=value ...] [--force] [--max-memory SIZE]
// One trial of a scenario: truth.csv, imu.csv (EuRoC), injected.yaml, schedule.csv,
// scenario.json (the scenario as resolved) and readings.png/svg with the dwell windows shaded,
// written as one transaction (engine/simulate_output.hpp).
#include <fmt/core.h>

#include <memory>

#include "accelbench/study/engine/simulate_output.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "commands.hpp"
#include "output_flags.hpp"

namespace accelbench::app {
namespace {

struct SimulateOptions {
  study::SimulateRequest req;
  OutputFlags flags;
};

int run_simulate(SimulateOptions o) {
  o.req.force = o.flags.force;
  o.req.max_memory = o.flags.max_memory;
  const study::SimulateSummary s = study::write_simulation(o.req);
  fmt::print("simulated {} (trial {}, seed {}): {} poses, {} samples at {} Hz over {:.1f} s\n",
             study::printable(s.name), s.trial, s.seed, s.poses, s.samples, s.sample_rate_hz, s.duration_s);
  fmt::print("wrote {}/: imu.csv truth.csv injected.yaml schedule.csv scenario.json{}\n", s.out_dir,
             s.plotted ? " readings.png readings.svg" : "");
  if (!s.plotted) fmt::print(stderr, "accelbench simulate: no plot: {}\n", s.plot_message);
  return kExitOk;
}

}  // namespace

void register_simulate(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<SimulateOptions>();
  auto* sub =
      app.add_subcommand("simulate", "simulate a scenario once: truth, readings, injected parameters, plot");
  sub->add_option("scenario", opt->req.scenario_path, "scenario file (YAML)")->required();
  sub->add_option("--out,-o", opt->req.out_dir,
                  "output directory (made complete beside it, then renamed into place)")
      ->required();
  sub->add_option("--trial", opt->req.trial, "trial index (the Monte Carlo draws and noise of that trial)");
  sub->add_option("--set", opt->req.sets, "override a scenario key: key.path=value (repeatable)")
      ->expected(1)
      ->take_all();
  add_output_flags(sub, opt->flags,
                   "replace an earlier simulate output in --out (only once the new one is complete)");
  sub->callback([&run, opt] { run = [opt] { return run_simulate(*opt); }; });
}

}  // namespace accelbench::app
