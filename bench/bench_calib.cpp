// Timings of detection and every estimator on the paper's 20-position schedule (100 Hz, dwell
// 5 s, transitions 2 s, white noise 1 mg) and orientation_free + detection on 30 poses.
#include <benchmark/benchmark.h>

#include <cmath>

#include "../tests/calib/synth.hpp"
#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/noise_spectrum.hpp"
#include "accelbench/calib/noise_state_space.hpp"
#include "accelbench/model/rng.hpp"
#include "smoke.hpp"

namespace {

using namespace accelbench;
using namespace accelbench::calib;

const test::Synth& dataset(int poses) {
  static const test::Synth d20 = [] {
    test::SynthSpec s;
    s.up_B = test::dodecahedron();
    s.det = test::linear_sensor();
    s.sigma_mps2 = Vec3::Constant(1e-3 * test::kG);
    return test::synthesize(s);
  }();
  static const test::Synth d30 = [] {
    test::SynthSpec s;
    s.up_B = test::fibonacci(30);
    s.det = test::linear_sensor();
    s.sigma_mps2 = Vec3::Constant(1e-3 * test::kG);
    return test::synthesize(s);
  }();
  return poses == 30 ? d30 : d20;
}

CalibInput input_of(const test::Synth& s, bool known) {
  CalibInput in;
  in.intervals = detect_static(s.readings, DetectorConfig{});
  in.poses = known ? observations(in.intervals, associate(in.intervals, s.windows), s.windows)
                   : observations(in.intervals);
  in.pose_sd_rad = 1e-3;
  return in;
}

void BM_DetectStatic(benchmark::State& st) {
  const auto& s = dataset(static_cast<int>(st.range(0)));
  for (auto _ : st) benchmark::DoNotOptimize(detect_static(s.readings, DetectorConfig{}));
  st.counters["samples"] = static_cast<double>(s.readings.size());
}
BENCHMARK(BM_DetectStatic)->Arg(20)->Arg(30)->Unit(benchmark::kMicrosecond);

void BM_Estimator(benchmark::State& st, const std::string& method, bool known) {
  const CalibInput in = input_of(dataset(20), known);
  for (auto _ : st) benchmark::DoNotOptimize(estimate(method, in));
}
BENCHMARK_CAPTURE(BM_Estimator, known_pose, std::string("known_pose"), true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Estimator, orientation_free, std::string("orientation_free"), false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Estimator, pose_refine, std::string("pose_refine"), true)->Unit(benchmark::kMicrosecond);

void BM_SmallSchedules(benchmark::State& st) {
  // two_point, planar_four and ieee1293_tumble need their own schedules.
  const int which = static_cast<int>(st.range(0));
  static const auto flip = [] {
    test::SynthSpec s;
    s.up_B = {Vec3::UnitZ(), -Vec3::UnitZ()};
    s.sigma_mps2 = Vec3::Constant(1e-3 * test::kG);
    return test::synthesize(s);
  }();
  static const auto planar = [] {
    test::SynthSpec s;
    s.up_B = {Vec3::UnitZ(), -Vec3::UnitZ(), -Vec3::UnitX(), Vec3::UnitX()};
    s.sigma_mps2 = Vec3::Constant(1e-3 * test::kG);
    return test::synthesize(s);
  }();
  static const auto tumble = [] {
    test::SynthSpec s;
    s.up_B = test::tumble(12);
    s.sigma_mps2 = Vec3::Constant(1e-3 * test::kG);
    return test::synthesize(s);
  }();
  const test::Synth& s = which == 0 ? flip : which == 1 ? planar : tumble;
  const std::string method = which == 0 ? "two_point" : which == 1 ? "planar_four" : "ieee1293_tumble";
  const CalibInput in = input_of(s, true);
  for (auto _ : st) benchmark::DoNotOptimize(estimate(method, in));
  st.SetLabel(method);
}
BENCHMARK(BM_SmallSchedules)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

// The target figure: orientation_free including detection, 30 poses at 100 Hz.
void BM_OrientationFreeWithDetection30(benchmark::State& st) {
  const auto& s = dataset(30);
  for (auto _ : st) {
    CalibInput in;
    in.intervals = detect_static(s.readings, DetectorConfig{});
    in.poses = observations(in.intervals);
    benchmark::DoNotOptimize(orientation_free(in));
  }
}
BENCHMARK(BM_OrientationFreeWithDetection30)->Unit(benchmark::kMicrosecond);

// The rest's exact likelihood (noise_state_space.hpp): one axis of a 600 s rest at 100 Hz, white
// 50 µg/√Hz and a walk of 100 µg/s/√Hz (arg 0), or with B 200 µg at τ_c 5 s beside it (arg 1).
struct RestRecord {
  RestNoiseParams p;
  RestTerms t;
  std::vector<double> y;
};

RestRecord rest_record(bool gm) {
  RestRecord r;
  const double dt = 0.01;
  r.p.white_var_mps2sq = std::pow(50e-6 * test::kG, 2) / dt;
  r.p.rw_var_mps3sq_per_hz = std::pow(100e-6 * test::kG, 2);
  if (gm) r.p.gm_var_mps2sq = std::pow(200e-6 * test::kG, 2), r.p.gm_tau_s = 5.0;
  r.t = {gm, true};
  model::RandomStream rng(1, 0, "bench_rest");
  const std::size_t n = bench::size<std::size_t>(60001, 2001);
  const double phi = std::exp(-dt / r.p.gm_tau_s), B = std::sqrt(r.p.gm_var_mps2sq);
  double b = B * rng.normal(), walk = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) b = phi * b + B * std::sqrt(1 - phi * phi) * rng.normal();
    r.y.push_back(std::sqrt(r.p.white_var_mps2sq) * rng.normal() + b + walk);
    walk += std::sqrt(r.p.rw_var_mps3sq_per_hz * dt) * rng.normal();
  }
  return r;
}

void BM_RestExactLoglik(benchmark::State& st) {
  const RestRecord r = rest_record(st.range(0) == 1);
  for (auto _ : st) benchmark::DoNotOptimize(rest_exact_loglik(r.y.data(), r.y.size(), 0.01, r.p, r.t));
}
BENCHMARK(BM_RestExactLoglik)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);

// The whole axis: the Whittle fits and model choice, then the exact fit (arg 1) or the exact fit
// alone from the Whittle estimate (arg 0, the cost this fit adds).
void BM_RestNoiseEstimate(benchmark::State& st) {
  const RestRecord r = rest_record(false);
  const RestSpectrum s = rest_spectrum(r.y.data(), r.y.size(), 0.01);
  const RestNoiseParams start = whittle_start(s, nullptr, nullptr, nullptr);
  const WhittleFit w = whittle_fit(s, r.t, start);
  for (auto _ : st) {
    if (st.range(0) == 1)
      benchmark::DoNotOptimize(rest_noise_estimate(s, start));
    else
      benchmark::DoNotOptimize(rest_exact_fit(s.levels.data(), s.levels.size(), 0.01, r.t, w.params));
  }
}
BENCHMARK(BM_RestNoiseEstimate)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
