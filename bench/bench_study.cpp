// Study throughput: Monte Carlo trials per second of seed_3d_dodecahedron (known_pose and
// orientation_free) at 1 and 2 threads, and the cost of the bounds. Figures go to docs/studies.md.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "accelbench/model/linear.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/pipeline.hpp"
#include "accelbench/study/engine/trial.hpp"
#include "accelbench/study/scale/design.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/memory.hpp"
#include "smoke.hpp"

using namespace accelbench;

// Arg 0: threads; arg 1: 0 sample level (the default study: known_pose, orientation_free and the
// noise method every study adds), 1 means level (--fidelity means: known_pose, orientation_free).
static void BM_MonteCarloDodecahedron(benchmark::State& state) {
  const auto sc =
      study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml");
  const auto out = std::filesystem::temp_directory_path() / "accelbench-bench-study";
  study::keep_freed_memory();  // as accelbench does at start
  const bool means = state.range(1) == 1;
  const int trials = bench::size(means ? 20000 : 2000, 10);
  double loop_s = 0, n = 0, cpu_us = 0;
  for (auto _ : state) {
    study::RunOptions o;
    o.trials = trials;
    o.threads = static_cast<int>(state.range(0));
    o.out_dir = out.string();
    o.plots = false;
    o.force = true;
    o.fidelity = means ? "means" : "sample";
    const auto r = study::run_study(sc, o);
    loop_s += r.summary["timing"]["trial_loop_s"].get<double>();
    cpu_us +=
        r.summary["timing"]["trial_loop_cpu_us_per_trial"].get<double>() * static_cast<double>(r.trials_done);
    n += static_cast<double>(r.trials_done);
  }
  state.SetLabel(means ? "means level" : "sample level");
  state.counters["trials_per_s"] = n / loop_s;  // the trial loop, without the one-off truth simulation
  state.counters["cpu_us_per_trial"] = cpu_us / n;
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_MonteCarloDodecahedron)
    ->Args({1, 0})
    ->Args({2, 0})
    ->Args({1, 1})
    ->Args({2, 1})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(bench::size(2, 1))
    ->UseRealTime();

// What `accelbench run scenarios/seed_3d_dodecahedron.yaml --no-plots` does (the default scenario,
// its 200 trials, one thread): the truth simulation, the trials, trials.csv and summary.json.
// trials_per_s is over the whole run's wall time, the figure a user waits for.
static void BM_RunDefaultScenario(benchmark::State& state) {
  const auto sc =
      study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml");
  const auto out = std::filesystem::temp_directory_path() / "accelbench-bench-run";
  double n = 0;
  for (auto _ : state) {
    study::RunOptions o;
    o.trials = bench::size(sc.montecarlo.trials, 10);
    o.threads = static_cast<int>(state.range(0));
    o.out_dir = out.string();
    o.plots = false;
    o.force = true;
    const auto r = study::run_study(sc, o);
    n += static_cast<double>(r.trials_done);
  }
  state.counters["trials_per_s"] = benchmark::Counter(n, benchmark::Counter::kIsRate);
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_RunDefaultScenario)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(bench::size(3, 1))
    ->UseRealTime();

static void BM_CrlbOrientationFree20(benchmark::State& state) {
  model::LinearCalibration c;
  c.M << 1.006, 0.044, -0.07, 0.12, 0.988, 0.026, -0.056, 0.087, 1.021;
  std::vector<study::CrlbInterval> ivs;
  for (int k = 0; k < 20; ++k) {
    const double a = 0.7 * k, b = 0.3 * k * k;
    ivs.push_back({9.8 * Vec3(std::sin(a) * std::cos(b), std::sin(a) * std::sin(b), std::cos(a)), 460,
                   Vec3::Constant(0.098)});
  }
  for (auto _ : state) benchmark::DoNotOptimize(study::crlb_orientation_free(c, ivs));
}
BENCHMARK(BM_CrlbOrientationFree20);

// One trial of the default study, stage by stage (docs/studies.md's step table): 0 the trial's
// readings (simulate_trial), 1 static detection, 2 the pipeline after detection (the methods and
// not the noise method, which reads samples: run_pipeline_intervals), 3 the whole pipeline,
// 4 and 5 the methods on intervals with known_pose or orientation_free alone. The trial's truth and
// bounds (compare) and its CSV rows are the rest of BM_MonteCarloDodecahedron's CPU per trial.
static void BM_TrialStage(benchmark::State& state) {
  study::keep_freed_memory();  // as accelbench does (without it up to 230 µs of simulate_trial were page
                               // faults)
  static const auto sc =
      study::load_scenario(std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml");
  static const study::StudyTruth truth = study::simulate_truth(sc);
  static const study::TrialData data = study::simulate_trial(sc, truth, 1);
  study::PipelineConfig c = study::pipeline_config(sc);
  c.methods = study::study_methods(sc, sc.calibration.methods, "sample");
  c.diagnostics = false;  // as a study's trials run them
  std::vector<calib::NominalWindow> windows;
  for (const auto& p : truth.sim.nominal.poses) windows.push_back({p.up_B, p.dwell_start_ns, p.dwell_end_ns});
  if (state.range(0) == 4) c.methods = {"known_pose"};
  if (state.range(0) == 5) c.methods = {"orientation_free"};
  const auto intervals = calib::detect_static(data.readings, c.detector);
  std::uint64_t t = 1;
  for (auto _ : state) {
    switch (state.range(0)) {
      case 0:
        benchmark::DoNotOptimize(study::simulate_trial(sc, truth, ++t));
        break;
      case 1:
        benchmark::DoNotOptimize(calib::detect_static(data.readings, c.detector));
        break;
      case 2:
      case 4:
      case 5:
        benchmark::DoNotOptimize(study::run_pipeline_intervals(intervals, &windows, c));
        break;
      case 3:
        benchmark::DoNotOptimize(study::run_pipeline(data.readings, &windows, c));
    }
  }
  const char* labels[] = {"simulate_trial", "detect_static",           "methods on intervals",
                          "run_pipeline",   "known_pose on intervals", "orientation_free on intervals"};
  state.SetLabel(labels[state.range(0)]);
}
BENCHMARK(BM_TrialStage)->DenseRange(0, 5)->Unit(benchmark::kMicrosecond);

// `accelbench design` of the slow rig: 4 s moves, 140 s, known poses, up to 20 poses
// (the search of every count, the loss probe and the sample-level predictions of the design and
// the presets), on the threads given.
static void BM_Design20Poses(benchmark::State& state) {
  const auto out = std::filesystem::temp_directory_path() / "accelbench-bench-design";
  for (auto _ : state) {
    study::DesignRequest rq;
    rq.scenario_path = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";
    rq.sets = {"schedule.transition_s=4"};
    rq.budget_s = 140.0;
    rq.max_poses = bench::size(20, 6);
    rq.predict_trials = bench::size(8, 1);
    rq.threads = static_cast<int>(state.range(0));
    rq.out_dir = out.string();
    rq.force = true;
    benchmark::DoNotOptimize(study::run_design(rq));
  }
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_Design20Poses)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(bench::size(3, 1))
    ->UseRealTime();

BENCHMARK_MAIN();
