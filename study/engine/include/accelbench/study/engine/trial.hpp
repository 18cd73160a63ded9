#pragma once
// One trial of a scenario: the data every command that simulates makes, from one function.
//
//   truth    = sim::simulate(rig, schedule, seed)                 once per study, shared read-only
//   params_t = scenario.sensor with trial t's Monte Carlo draws   (scenario/draws.hpp)
//   key_t    = TrialKey{seed, t}
//   readings = model::simulate_readings(params_t, motion, key_t)  motion: the truth decimated to
//              the sensor's output instants when params_t samples like the scenario's sensor
//              (model::decimate_for: the same bits, fewer reads), the full truth otherwise
//   b_on     = model::turn_on_bias(params_t, key_t)               the run-to-run bias it drew
//
// `accelbench simulate --trial t` writes simulate_trial(…, t); trial t of `accelbench run`
// calibrates simulate_trial(…, t). A pure function of (scenario, seed, t): any thread, any shard.
#include <cstdint>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/sim/rig.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

/// What a study simulates once: the rig's truth, and its motion at the scenario sensor's output
/// instants (empty when the scenario's sensor cannot be sampled; each trial then says why).
struct StudyTruth {
  sim::SimulationResult sim;
  model::MotionSeries sensor_motion;
};

/// The truth of scenario.rig through scenario.schedule with scenario.seed. Throws Error for an
/// unexecutable schedule.
StudyTruth simulate_truth(const Scenario& scenario);

struct TrialData {
  model::SensorParams params;  ///< the trial's sensor (draws applied)
  model::TrialKey key;
  Vec3 turn_on_bias_mps2 = Vec3::Zero();
  model::Readings readings;
};

/// Trial `trial`'s sensor, key and turn-on bias, without readings (what the means level needs of
/// a trial). Throws Error when the trial's sensor cannot be drawn.
TrialData draw_trial(const Scenario& scenario, std::uint64_t trial);

/// Trial `trial` of the scenario (seed: scenario.seed): draw_trial and its readings. Throws Error
/// when the trial's sensor cannot be drawn or sampled.
TrialData simulate_trial(const Scenario& scenario, const StudyTruth& truth, std::uint64_t trial);

}  // namespace accelbench::study
