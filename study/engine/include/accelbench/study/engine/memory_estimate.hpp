#pragma once
// The memory a simulation implies, estimated from the scenario before anything is allocated
// (sys/memory.hpp checks it against --max-memory). steps = schedule duration x rig.physics_rate_hz
// (from sim::plan, no physics), samples = duration x sensor.sample_rate_hz.
//
//   run       the truth once: steps x 133 B (f, omega, alpha, attitude, pose, static flag and
//             run's prefix sums of f); its motion at the sensor rate: samples x 80 B; per worker
//             thread a trial's readings and detector work: samples x 80 B
//   simulate  the truth: steps x 109 B, and its truth.csv text: steps x 200 B; the readings with
//             their rates, imu.csv and plot text: samples x 250 B
// Both add 64 MiB for the process itself. Measured (seed_3d_dodecahedron, physics 20-50 kHz):
// run 127 B per step and 70 B per sample and thread, simulate 298 B per step; the constants
// round up.
#include "accelbench/study/scenario/scenario.hpp"
#include "accelbench/study/sys/memory.hpp"

namespace accelbench::study {

MemoryEstimate study_memory_estimate(const Scenario& scenario, int threads);
MemoryEstimate simulate_memory_estimate(const Scenario& scenario);

}  // namespace accelbench::study
