#include "accelbench/study/engine/trial.hpp"

#include "accelbench/model/types.hpp"
#include "accelbench/study/scenario/draws.hpp"

namespace accelbench::study {

StudyTruth simulate_truth(const Scenario& scenario) {
  StudyTruth t;
  t.sim = sim::simulate(scenario.rig, scenario.schedule, scenario.seed);
  try {
    t.sensor_motion = model::decimate_for(scenario.sensor, t.sim.truth.motion);
  } catch (const Error&) {
    t.sensor_motion = {};  // each trial then reports why its readings cannot be made
  }
  return t;
}

TrialData draw_trial(const Scenario& scenario, std::uint64_t trial) {
  TrialData d;
  d.params = sensor_for_trial(scenario, trial);
  d.key = model::TrialKey{scenario.seed, trial};
  d.turn_on_bias_mps2 = model::turn_on_bias(d.params, d.key);
  return d;
}

TrialData simulate_trial(const Scenario& scenario, const StudyTruth& truth, std::uint64_t trial) {
  TrialData d = draw_trial(scenario, trial);
  const auto& base = scenario.sensor.acq;
  const bool same_sampling = !truth.sensor_motion.f_B_mps2.empty() &&
                             d.params.acq.sample_rate_hz == base.sample_rate_hz &&
                             d.params.acq.antialias_order == base.antialias_order;
  d.readings =
      model::simulate_readings(d.params, same_sampling ? truth.sensor_motion : truth.sim.truth.motion, d.key);
  return d;
}

}  // namespace accelbench::study
