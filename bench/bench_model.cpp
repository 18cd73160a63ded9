// Speed of the sensor model: RNG draws and the whole forward model on a 20-pose, 140 s,
// 1 kHz trajectory decimated to 100 Hz (the Monte Carlo scenario's shape).
#include <benchmark/benchmark.h>

#include <vector>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/allan.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"

using namespace accelbench;

namespace {

// 20 poses of 7 s: 5 s still, then a 2 s smooth (cosine) rotation to the next pose.
model::MotionSeries twenty_pose_motion() {
  model::MotionSeries m;
  m.dt_ns = 1'000'000;
  const int poses = 20, per_pose = 7000, still = 5000;
  std::vector<Quat> q;
  for (int k = 0; k <= poses; ++k)
    q.emplace_back(Eigen::AngleAxisd(0.9 * k, Vec3(1, 0.3 * k, 0.5).normalized()) *
                   Eigen::AngleAxisd(0.4 * k * k, Vec3::UnitY()));
  const Vec3 up_W(0, 0, units::kStandardGravity_mps2);
  for (int k = 0; k < poses; ++k) {
    for (int s = 0; s < per_pose; ++s) {
      const double a = s < still ? 0.0 : 0.5 - 0.5 * std::cos(units::kPi * (s - still) / (per_pose - still));
      const Quat R_WB = q[static_cast<std::size_t>(k)].slerp(a, q[static_cast<std::size_t>(k + 1)]);
      m.f_B_mps2.push_back(R_WB.conjugate() * up_W);
    }
  }
  m.omega_B_radps.assign(m.f_B_mps2.size(), Vec3::Zero());
  m.alpha_B_radps2.assign(m.f_B_mps2.size(), Vec3::Zero());
  return m;
}

model::SensorParams typical_params() {
  model::SensorParams p;
  p.det.K0_mps2 = Vec3(0.05, -0.03, 0.08);
  p.det.M_dev << 0.01, 0.002, -0.001, 0.0015, -0.008, 0.003, -0.002, 0.001, 0.005;
  p.det.C_SB_rotvec_rad = Vec3(0.01, -0.02, 0.015);
  p.noise.noise_density_mps2_rthz.setConstant(100 * units::kMicroG_mps2);
  p.noise.bias_instability_mps2.setConstant(20 * units::kMicroG_mps2);
  p.noise.bias_instability_tau_s.setConstant(50.0);
  p.noise.random_walk_mps3_rthz.setConstant(5 * units::kMicroG_mps2);
  p.noise.turn_on_bias_sd_mps2.setConstant(1 * units::kMilliG_mps2);
  p.acq.sample_rate_hz = 100;
  p.acq.range_mps2 = 8 * units::kStandardGravity_mps2;
  p.acq.resolution_mps2 = 0.000244 * units::kStandardGravity_mps2;
  return p;
}

void BM_NormalSingle(benchmark::State& st) {
  model::RandomStream r(1, 0, "bench");
  for (auto _ : st) benchmark::DoNotOptimize(r.normal());
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_NormalSingle);

void BM_FillNormal(benchmark::State& st) {
  model::RandomStream r(1, 0, "bench");
  std::vector<double> buf(static_cast<std::size_t>(st.range(0)));
  for (auto _ : st) {
    r.fill_normal(buf.data(), buf.size());
    benchmark::DoNotOptimize(buf.data());
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_FillNormal)->Arg(14000);

void BM_Uniform(benchmark::State& st) {
  model::RandomStream r(1, 0, "bench");
  for (auto _ : st) benchmark::DoNotOptimize(r.uniform());
  st.SetItemsProcessed(st.iterations());
}
BENCHMARK(BM_Uniform);

void BM_StreamConstruct(benchmark::State& st) {
  std::uint64_t trial = 0;
  for (auto _ : st) benchmark::DoNotOptimize(model::RandomStream(1, trial++, "white", 2).next_u64());
}
BENCHMARK(BM_StreamConstruct);

// Items = output samples (each 3 axes). decimated: the motion reduced once to the output
// instants (decimate_for), as a Monte Carlo that reuses one trajectory can do.
void forward(benchmark::State& st, const model::SensorParams& p, bool decimated = false) {
  const model::MotionSeries m =
      decimated ? model::decimate_for(p, twenty_pose_motion()) : twenty_pose_motion();
  std::uint64_t trial = 0;
  std::size_t n = 0;
  for (auto _ : st) {
    const model::Readings r = model::simulate_readings(p, m, {1, trial++});
    n = r.size();
    benchmark::DoNotOptimize(r.y_mps2.data());
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(n));
  st.counters["samples"] = static_cast<double>(n);
}

// The Monte Carlo scenario's sensor (scenarios/seed_3d_dodecahedron.yaml): linear defects and
// white noise only, no range or quantization.
void BM_ForwardScenarioWhite(benchmark::State& st) {
  model::SensorParams p;
  p.det.K0_mps2 = Vec3(-75.4, 41.2, 80.0) * units::kMilliG_mps2;
  p.det.M_dev << 0.006, 0.04, -0.07, 0.12, -0.012, 0.026, -0.056, 0.087, 0.021;
  p.noise.noise_density_mps2_rthz.setConstant(1000 * units::kMicroG_mps2);
  p.acq.sample_rate_hz = 100;
  forward(st, p);
}
BENCHMARK(BM_ForwardScenarioWhite)->Unit(benchmark::kMicrosecond);

void BM_ForwardScenarioWhiteDecimated(benchmark::State& st) {
  model::SensorParams p;
  p.det.K0_mps2 = Vec3(-75.4, 41.2, 80.0) * units::kMilliG_mps2;
  p.det.M_dev << 0.006, 0.04, -0.07, 0.12, -0.012, 0.026, -0.056, 0.087, 0.021;
  p.noise.noise_density_mps2_rthz.setConstant(1000 * units::kMicroG_mps2);
  p.acq.sample_rate_hz = 100;
  forward(st, p, true);
}
BENCHMARK(BM_ForwardScenarioWhiteDecimated)->Unit(benchmark::kMicrosecond);

// White noise, Gauss–Markov instability and random walk on every axis, plus turn-on bias,
// range and 16-bit quantization: 9 normal streams of 14k draws.
void BM_ForwardLinearNoise(benchmark::State& st) { forward(st, typical_params()); }
BENCHMARK(BM_ForwardLinearNoise)->Unit(benchmark::kMicrosecond);

void BM_ForwardNonlinear(benchmark::State& st) {
  model::SensorParams p = typical_params();
  p.det.K2_per_mps2.setConstant(1e-4);
  p.det.K3_per_mps2sq.setConstant(1e-6);
  p.det.Kip_per_mps2.setConstant(2e-5);
  p.det.dK1_asym.setConstant(1e-4);
  p.det.TB_mps2_per_K.setConstant(1e-4);
  p.temperature.kind = model::TemperatureProfile::Kind::ramp;
  p.temperature.ramp_c_per_s = 0.01;
  forward(st, p);
}
BENCHMARK(BM_ForwardNonlinear)->Unit(benchmark::kMicrosecond);

void BM_ForwardAntiAlias(benchmark::State& st) {
  model::SensorParams p = typical_params();
  p.acq.antialias_order = 2;
  p.acq.antialias_bandwidth_hz = 40;
  forward(st, p);
}
BENCHMARK(BM_ForwardAntiAlias)->Unit(benchmark::kMicrosecond);

void BM_ForwardIdeal(benchmark::State& st) { forward(st, model::SensorParams{}); }
BENCHMARK(BM_ForwardIdeal)->Unit(benchmark::kMicrosecond);

// Overlapping Allan deviation, octave τ grid, of n white-noise samples. Items = samples.
void BM_AllanDeviation(benchmark::State& st) {
  const std::size_t n = static_cast<std::size_t>(st.range(0));
  std::vector<double> y(n);
  model::RandomStream(1, 0, "bench").fill_normal(y.data(), n);
  for (auto _ : st) {
    const model::AllanCurve c = model::allan_deviation(y, 100.0);
    benchmark::DoNotOptimize(c.adev.data());
  }
  st.SetItemsProcessed(st.iterations() * st.range(0));
}
BENCHMARK(BM_AllanDeviation)->Arg(1 << 20)->Arg(1 << 23)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
