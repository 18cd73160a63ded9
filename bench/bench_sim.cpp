// Simulator speed. The target: a 20-pose, 140 s schedule at 1 kHz in under 0.14 s
// (≥ 1,000× real time) on one core. Counters: realtime_x = simulated seconds per wall second,
// steps = Bullet steps actually taken (the settled rest of each dwell is held, not stepped).
#include <benchmark/benchmark.h>

#include "accelbench/sim/rig.hpp"

namespace {

using accelbench::sim::RigConfig;
using accelbench::sim::ScheduleSpec;

ScheduleSpec dodecahedron() {
  ScheduleSpec s;
  s.preset = "dodecahedron_20";
  s.dwell_s = 5.0;
  s.transition_s = 2.0;
  return s;  // initial rest 2 s: 2 + 20·5 + 19·2 = 140 s
}

void run(benchmark::State& state, const RigConfig& rig, const ScheduleSpec& spec) {
  std::int64_t steps = 0;
  double sim_s = 0.0;
  for (auto _ : state) {
    auto r = accelbench::sim::simulate(rig, spec, 1);
    benchmark::DoNotOptimize(r.truth.motion.f_B_mps2.data());
    steps = r.physics_steps;
    sim_s = static_cast<double>(r.nominal.duration_ns) * 1e-9;
  }
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["realtime_x"] =
      benchmark::Counter(sim_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

void BM_Dodecahedron20_Gimbal(benchmark::State& state) { run(state, RigConfig{}, dodecahedron()); }
BENCHMARK(BM_Dodecahedron20_Gimbal)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Dodecahedron20_Free(benchmark::State& state) {
  RigConfig rig;
  rig.type = "free";
  run(state, rig, dodecahedron());
}
BENCHMARK(BM_Dodecahedron20_Free)->Unit(benchmark::kMillisecond)->UseRealTime();

// Every step through Bullet (no holding): the per-step cost of each rig.
void BM_Dodecahedron20_Gimbal_NoHold(benchmark::State& state) {
  RigConfig rig;
  rig.settle.skip_settled = false;
  run(state, rig, dodecahedron());
}
BENCHMARK(BM_Dodecahedron20_Gimbal_NoHold)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Dodecahedron20_Free_NoHold(benchmark::State& state) {
  RigConfig rig;
  rig.type = "free";
  rig.settle.skip_settled = false;
  run(state, rig, dodecahedron());
}
BENCHMARK(BM_Dodecahedron20_Free_NoHold)->Unit(benchmark::kMillisecond)->UseRealTime();

// The nominal plan alone (no Bullet).
void BM_Plan_Dodecahedron20(benchmark::State& state) {
  const RigConfig rig;
  const ScheduleSpec spec = dodecahedron();
  for (auto _ : state) benchmark::DoNotOptimize(accelbench::sim::plan(rig, spec, 1));
}
BENCHMARK(BM_Plan_Dodecahedron20)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
