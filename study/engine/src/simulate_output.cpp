#include "accelbench/study/engine/simulate_output.hpp"

#include <filesystem>

#include "accelbench/study/engine/memory_estimate.hpp"
#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/io/result.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/plot/plot.hpp"
#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/output_dir.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

SimulateSummary write_simulation(const SimulateRequest& o) {
  const Scenario sc = load_scenario(o.scenario_path, o.sets);
  check_memory("simulate", simulate_memory_estimate(sc), memory_limit(o.max_memory));
  StagedOutputDir out(o.out_dir, simulate_outputs(), o.force, {o.scenario_path});

  // The same function makes trial o.trial of `accelbench run`.
  const StudyTruth truth = simulate_truth(sc);
  const TrialData trial = simulate_trial(sc, truth, o.trial);
  const sim::SimulationResult& simr = truth.sim;
  const model::Readings& readings = trial.readings;

  const auto path = [&](const char* name) { return (fs::path(out.path()) / name).string(); };
  {
    const std::vector<Vec3> omega = ideal_rate_at_samples(readings, simr.truth);
    write_file_atomic(path("imu.csv"), euroc_csv(readings, &omega));
  }
  write_file_atomic(path("truth.csv"), truth_csv(simr.truth, trial.params.temperature));
  write_file_atomic(path("injected.yaml"), injected_yaml(sc, trial.params, trial.turn_on_bias_mps2, o.trial));
  write_file_atomic(path("schedule.csv"), schedule_csv(simr.nominal));
  write_file_atomic(path("scenario.json"), sc.resolved.dump(2) + "\n");

  // Readings over time, one panel per axis, the nominal dwell windows shaded.
  std::vector<std::pair<std::int64_t, std::int64_t>> dwells;
  for (const auto& w : simr.nominal.poses) dwells.emplace_back(w.dwell_start_ns, w.dwell_end_ns);
  const auto fig = plot::readings_figure(readings,
                                         gnuplot_enhanced_escape(sc.name) + ": readings, trial " +
                                             std::to_string(o.trial) + " (shaded: nominal dwell windows)",
                                         dwells);
  const plot::Result pr = plot::render(fig, path("readings"));
  out.commit();

  SimulateSummary r;
  r.name = sc.name;
  r.out_dir = o.out_dir;
  r.trial = o.trial;
  r.seed = sc.seed;
  r.poses = simr.nominal.poses.size();
  r.samples = readings.size();
  r.sample_rate_hz = readings.sample_rate_hz;
  r.duration_s = readings.size() ? units::ns_to_s(readings.t_ns.back() - readings.t_ns.front()) : 0.0;
  r.plotted = pr.rendered;
  r.plot_message = pr.message;
  // the message names the staging directory, which is now --out
  for (auto p = r.plot_message.find(out.path()); p != std::string::npos;
       p = r.plot_message.find(out.path(), p + out.target().size()))
    r.plot_message.replace(p, out.path().size(), out.target());
  return r;
}

}  // namespace accelbench::study
