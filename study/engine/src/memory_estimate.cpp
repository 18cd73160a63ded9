#include "accelbench/study/engine/memory_estimate.hpp"

#include <fmt/format.h>

#include "accelbench/sim/rig.hpp"

namespace accelbench::study {

namespace {

struct Sizes {
  double steps = 0, samples = 0, duration_s = 0;
  std::size_t poses = 0;
};

Sizes sizes(const Scenario& s) {
  const sim::NominalSchedule n = sim::plan(s.rig, s.schedule, s.seed);  // validates; no physics
  Sizes z;
  z.duration_s = units::ns_to_s(n.duration_ns);
  z.steps = static_cast<double>(n.duration_ns / std::max<std::int64_t>(n.dt_ns, 1) + 1);
  z.samples = z.duration_s * s.sensor.acq.sample_rate_hz + 1;
  z.poses = n.poses.size();
  return z;
}

std::string knobs(const Scenario& s, const Sizes& z) {
  return fmt::format(
      "lower rig.physics_rate_hz ({:g} Hz) or sensor.sample_rate_hz ({:g} Hz), shorten the schedule "
      "({:.0f} s over {} poses: dwell_s, transition_s, initial_rest_s, spins)",
      s.rig.physics_rate_hz, s.sensor.acq.sample_rate_hz, z.duration_s, z.poses);
}

constexpr double kProcess = 64.0 * 1024 * 1024;

}  // namespace

MemoryEstimate study_memory_estimate(const Scenario& s, int threads) {
  const Sizes z = sizes(s);
  MemoryEstimate e;
  e.parts.push_back({"the process itself", kProcess});
  e.parts.push_back({fmt::format("truth: {:.0f} physics steps x 133 B", z.steps), z.steps * 133});
  e.parts.push_back(
      {fmt::format("motion at the sensor rate: {:.0f} samples x 80 B", z.samples), z.samples * 80});
  e.parts.push_back(
      {fmt::format("trials in flight: {} thread(s) x {:.0f} samples x 80 B", threads, z.samples),
       threads * z.samples * 80});
  e.knobs = knobs(s, z) + ", use fewer --threads";
  return e;
}

MemoryEstimate simulate_memory_estimate(const Scenario& s) {
  const Sizes z = sizes(s);
  MemoryEstimate e;
  e.parts.push_back({"the process itself", kProcess});
  e.parts.push_back(
      {fmt::format("truth and truth.csv: {:.0f} physics steps x 309 B", z.steps), z.steps * 309});
  e.parts.push_back(
      {fmt::format("readings, imu.csv and plot: {:.0f} samples x 250 B", z.samples), z.samples * 250});
  e.knobs = knobs(s, z);
  return e;
}

}  // namespace accelbench::study
