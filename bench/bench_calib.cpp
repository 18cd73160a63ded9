// Timings of detection and every estimator on the paper's 20-position schedule (100 Hz, dwell
// 5 s, transitions 2 s, white noise 1 mg) and orientation_free + detection on 30 poses.
#include <benchmark/benchmark.h>

#include <cmath>

#include "../tests/calib/synth.hpp"
#include "accelbench/calib/calibrate.hpp"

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

}  // namespace

BENCHMARK_MAIN();
