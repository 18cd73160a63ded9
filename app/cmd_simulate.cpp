// accelbench simulate SCENARIO --out DIR [--trial K] [--set key=value ...]
// One trial of a scenario: truth.csv, imu.csv (EuRoC), injected.yaml, schedule.csv,
// scenario.json (the scenario as resolved) and readings.png/svg with the dwell windows shaded.
#include <fmt/core.h>

#include <filesystem>
#include <memory>

#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "commands.hpp"

namespace accelbench::app {
namespace {

struct SimulateOptions {
  std::string scenario;
  std::string out;
  std::uint64_t trial = 0;
  std::vector<std::string> sets;
};

int run_simulate(const SimulateOptions& o) {
  namespace fs = std::filesystem;
  const study::Scenario sc = study::load_scenario(o.scenario, o.sets);
  study::ensure_directory(o.out);
  // The same function makes trial o.trial of `accelbench run`.
  const study::StudyTruth truth = study::simulate_truth(sc);
  const study::TrialData trial = study::simulate_trial(sc, truth, o.trial);
  const sim::SimulationResult& simr = truth.sim;
  const model::SensorParams& params = trial.params;
  const model::Readings& readings = trial.readings;
  const Vec3& turn_on = trial.turn_on_bias_mps2;

  const auto path = [&](const char* name) { return (fs::path(o.out) / name).string(); };
  const std::vector<Vec3> omega = study::ideal_rate_at_samples(readings, simr.truth);
  study::write_file_atomic(path("imu.csv"), study::euroc_csv(readings, &omega));
  study::write_file_atomic(path("truth.csv"), study::truth_csv(simr.truth, params.temperature));
  study::write_file_atomic(path("injected.yaml"), study::injected_yaml(sc, params, turn_on, o.trial));
  study::write_file_atomic(path("schedule.csv"), study::schedule_csv(simr.nominal));
  study::write_file_atomic(path("scenario.json"), sc.resolved.dump(2) + "\n");

  // Readings over time, one panel per axis, the nominal dwell windows shaded.
  std::vector<std::pair<std::int64_t, std::int64_t>> dwells;
  for (const auto& w : simr.nominal.poses) dwells.emplace_back(w.dwell_start_ns, w.dwell_end_ns);
  const auto fig =
      study::plot::readings_figure(readings,
                                   study::gnuplot_enhanced_escape(sc.name) + ": readings, trial " +
                                       std::to_string(o.trial) + " (shaded: nominal dwell windows)",
                                   dwells);
  const study::plot::Result pr = study::plot::render(fig, path("readings"));

  fmt::print("simulated {} (trial {}, seed {}): {} poses, {} samples at {} Hz over {:.1f} s\n", sc.name,
             o.trial, sc.seed, simr.nominal.poses.size(), readings.size(), readings.sample_rate_hz,
             readings.size() ? units::ns_to_s(readings.t_ns.back() - readings.t_ns.front()) : 0.0);
  fmt::print("wrote {}/: imu.csv truth.csv injected.yaml schedule.csv scenario.json{}\n", o.out,
             pr.rendered ? " readings.png readings.svg" : "");
  if (!pr.rendered) fmt::print(stderr, "accelbench simulate: no plot: {}\n", pr.message);
  return kExitOk;
}

}  // namespace

void register_simulate(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<SimulateOptions>();
  auto* sub =
      app.add_subcommand("simulate", "simulate a scenario once: truth, readings, injected parameters, plot");
  sub->add_option("scenario", opt->scenario, "scenario file (YAML)")->required();
  sub->add_option("--out,-o", opt->out, "output directory")->required();
  sub->add_option("--trial", opt->trial, "trial index (the Monte Carlo draws and noise of that trial)");
  sub->add_option("--set", opt->sets, "override a scenario key: key.path=value (repeatable)")
      ->expected(1)
      ->take_all();
  sub->callback([&run, opt] { run = [opt] { return run_simulate(*opt); }; });
}

}  // namespace accelbench::app
