#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <thread>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"

using namespace accelbench;
using model::SensorParams;

namespace {

// A smooth tumbling motion at 1 kHz with non-trivial ω, α, so every term is exercised.
model::MotionSeries test_motion(std::size_t n, std::int64_t dt_ns = 1'000'000) {
  model::MotionSeries m;
  m.dt_ns = dt_ns;
  m.t0_ns = 5'000'000'000;
  for (std::size_t k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * static_cast<double>(dt_ns) * 1e-9;
    m.f_B_mps2.emplace_back(3.0 * std::sin(0.7 * t), 9.0 * std::cos(0.3 * t), -4.0 + 2.0 * std::sin(1.1 * t));
    m.omega_B_radps.emplace_back(0.5 * std::cos(t), -0.2, 0.3 * std::sin(2 * t));
    m.alpha_B_radps2.emplace_back(-0.5 * std::sin(t), 0.0, 0.6 * std::cos(2 * t));
  }
  return m;
}

Vec3 eval(const model::Deterministic& d, const Vec3& f, double theta = 25.0,
          const Vec3& w = Vec3(0.1, -0.2, 0.3), const Vec3& a = Vec3(0.4, 0.5, -0.6)) {
  return model::deterministic_output<double>(d, f, w, a, theta);
}

const Vec3 kF(2.0, -7.0, 5.5);

}  // namespace

// ---- deterministic terms, each alone, against hand-computed values ----------------------

TEST(Deterministic, AllOffIsIdentity) {
  const model::Deterministic d;
  EXPECT_EQ(eval(d, kF, 60.0), kF);
}

TEST(Deterministic, BiasAlone) {
  model::Deterministic d;
  d.K0_mps2 = Vec3(0.1, -0.2, 0.3);
  EXPECT_EQ(eval(d, kF), kF + d.K0_mps2);
}

TEST(Deterministic, ScaleAndMisalignmentAlone) {
  model::Deterministic d;
  d.M_dev << 0.01, 0.002, -0.003, 0.004, -0.02, 0.005, -0.006, 0.007, 0.03;
  const Vec3 expect = (Mat3::Identity() + d.M_dev) * kF;
  EXPECT_LT((eval(d, kF) - expect).norm(), 1e-14);
  // Row 0 by hand: 1.01·2 + 0.002·(−7) − 0.003·5.5
  EXPECT_NEAR(eval(d, kF)(0), 2.02 - 0.014 - 0.0165, 1e-14);
}

TEST(Deterministic, MountingRotationAlone) {
  model::Deterministic d;
  d.C_SB_rotvec_rad = Vec3(0, 0, units::kPi / 2);  // C_SB = exp([90° ẑ]×) maps body axes to sensor axes
  // exp([θ ẑ]×) v = (cos θ vx − sin θ vy, sin θ vx + cos θ vy, vz) = (7, 2, 5.5) for θ = 90°.
  EXPECT_LT((eval(d, kF) - Vec3(7.0, 2.0, 5.5)).norm(), 1e-14);
}

TEST(Deterministic, ScaleAsymmetryAlone) {
  model::Deterministic d;
  d.dK1_asym = Vec3(0.01, 0.02, 0.03);
  EXPECT_LT((eval(d, kF) - Vec3(2.0 * 1.01, -7.0 * 0.98, 5.5 * 1.03)).norm(), 1e-14);
  EXPECT_EQ(eval(d, Vec3::Zero()), Vec3::Zero());  // sgn 0 = 0
}

TEST(Deterministic, SecondOrderAlone) {
  model::Deterministic d;
  d.K2_per_mps2 = Vec3(1e-3, 2e-3, -1e-3);
  EXPECT_LT((eval(d, kF) - Vec3(2 + 1e-3 * 4, -7 + 2e-3 * 49, 5.5 - 1e-3 * 30.25)).norm(), 1e-14);
}

TEST(Deterministic, ThirdOrderAlone) {
  model::Deterministic d;
  d.K3_per_mps2sq = Vec3(1e-4, -1e-4, 2e-4);
  EXPECT_LT((eval(d, kF) - Vec3(2 + 1e-4 * 8, -7 - 1e-4 * -343, 5.5 + 2e-4 * 166.375)).norm(), 1e-13);
}

TEST(Deterministic, CrossCouplingAlone) {
  model::Deterministic d;
  d.Kip_per_mps2 = Vec3(1e-3, 0, 0);  // axis x with its pendulous axis y
  d.Kio_per_mps2 = Vec3(0, 0, 2e-3);  // axis z with its output axis y (o = (2+2) mod 3 = 1)
  EXPECT_LT((eval(d, kF) - Vec3(2 + 1e-3 * 2 * -7, -7, 5.5 + 2e-3 * 5.5 * -7)).norm(), 1e-14);
}

TEST(Deterministic, TemperatureTermsAlone) {
  model::Deterministic d;
  d.TB_mps2_per_K = Vec3(1e-3, 0, 0);
  d.TSF_per_K = Vec3(0, 1e-4, 0);
  d.theta0_c = 20.0;
  // θ − θ0 = 15 K: x gets +0.015, y gets −7·1.5e-3.
  EXPECT_LT((eval(d, kF, 35.0) - Vec3(2.015, -7 * (1 + 1.5e-3), 5.5)).norm(), 1e-14);
  EXPECT_EQ(eval(d, kF, 20.0), kF);
}

TEST(Deterministic, SizeEffectAlone) {
  model::Deterministic d;
  d.size_effect_r_B_m[1] = Vec3(0.01, 0.0, 0.02);
  const Vec3 w(0.1, -0.2, 0.3), a(0.4, 0.5, -0.6);
  // y axis only: f + α×r + ω×(ω×r), second component.
  // α×r = (0.5·0.02 − (−0.6)·0, −0.6·0.01 − 0.4·0.02, 0.4·0 − 0.5·0.01) = (0.01, −0.014, −0.005)
  // ω×r = (−0.2·0.02 − 0.3·0, 0.3·0.01 − 0.1·0.02, 0.1·0 − (−0.2)·0.01) = (−0.004, 0.001, 0.002)
  // ω×(ω×r) = (−0.2·0.002 − 0.3·0.001, 0.3·(−0.004) − 0.1·0.002, 0.1·0.001 − (−0.2)(−0.004))
  //         = (−0.0007, −0.0014, −0.0007)
  EXPECT_LT((eval(d, kF, 25.0, w, a) - Vec3(2, -7 - 0.014 - 0.0014, 5.5)).norm(), 1e-15);
}

TEST(Deterministic, LinearPartMatchesLinearCalibration) {
  model::Deterministic d;
  d.K0_mps2 = Vec3(0.1, -0.2, 0.3);
  d.M_dev << 0.01, 0.002, -0.003, 0.004, -0.02, 0.005, -0.006, 0.007, 0.03;
  d.C_SB_rotvec_rad = Vec3(0.1, -0.2, 0.05);
  EXPECT_LT((eval(d, kF) - model::linear_part(d).forward(kF)).norm(), 1e-14);
  EXPECT_TRUE(model::DeterministicModel(d).is_linear());
}

// ---- the whole forward model ---------------------------------------------------------------

TEST(Forward, AllOffIsIdentityAtDecimatedInstants) {
  SensorParams p;
  const auto m = test_motion(1000);
  const auto r = model::simulate_readings(p, m, {});
  ASSERT_EQ(r.size(), 100u);
  EXPECT_EQ(r.sample_rate_hz, 100.0);
  for (std::size_t k = 0; k < r.size(); ++k) {
    EXPECT_EQ(r.y_mps2[k], m.f_B_mps2[10 * k]);
    EXPECT_EQ(r.t_ns[k], m.t0_ns + static_cast<std::int64_t>(k) * 10'000'000);
    EXPECT_EQ(r.temperature_c[k], 25.0);
    EXPECT_EQ(r.saturated[k], 0);
  }
}

TEST(Forward, AntiAliasFilterOnRunsAtPhysicsRateWithUnitDcGain) {
  SensorParams p;
  p.acq.antialias_order = 2;
  p.acq.antialias_bandwidth_hz = 30;
  model::MotionSeries m;
  m.f_B_mps2.assign(2000, Vec3(1.0, -2.0, 9.8));
  const auto r = model::simulate_readings(p, m, {});
  ASSERT_EQ(r.size(), 200u);
  for (const auto& y : r.y_mps2) EXPECT_LT((y - Vec3(1.0, -2.0, 9.8)).norm(), 1e-12);  // steady start
}

TEST(Forward, AntiAliasAttenuationAtCutoffIsMinus3dB) {
  // A sine at the -3 dB frequency: after the transient, amplitude 1/√2 (both orders: the
  // bilinear transform is prewarped at the cutoff). Amplitude from the last 1000 physics
  // samples via sample rate = physics rate.
  for (int order : {1, 2}) {
    SensorParams p;
    p.acq.sample_rate_hz = 1000;
    p.acq.antialias_order = order;
    p.acq.antialias_bandwidth_hz = 50;
    model::MotionSeries m;
    for (int k = 0; k < 4000; ++k) m.f_B_mps2.emplace_back(std::sin(2 * units::kPi * 50 * k / 1000.0), 0, 0);
    const auto r = model::simulate_readings(p, m, {});
    double s2 = 0;
    for (std::size_t k = 3000; k < 4000; ++k) s2 += r.y_mps2[k](0) * r.y_mps2[k](0);
    EXPECT_NEAR(std::sqrt(2 * s2 / 1000), 1 / std::sqrt(2.0), 1e-3) << "order " << order;
  }
}

TEST(Forward, ClippingAndQuantizationExactWithFlags) {
  SensorParams p;
  p.acq.sample_rate_hz = 1000;
  p.acq.range_mps2 = 4.0;
  p.acq.resolution_mps2 = 0.01;
  model::MotionSeries m;
  m.f_B_mps2 = {Vec3(1.234, -5.0, 3.999), Vec3(4.5, 0.004, -0.006), Vec3(-4.0, 3.995, 0.0)};
  const auto r = model::simulate_readings(p, m, {});
  ASSERT_EQ(r.size(), 3u);
  const auto q = [](double v) { return 0.01 * std::round(v / 0.01); };
  EXPECT_EQ(r.y_mps2[0], Vec3(q(1.234), q(-4.0), q(3.999)));
  EXPECT_EQ(r.saturated[0], 0b010);
  EXPECT_EQ(r.y_mps2[1], Vec3(q(4.0), q(0.004), q(-0.006)));
  EXPECT_EQ(r.saturated[1], 0b001);
  EXPECT_EQ(r.y_mps2[2], Vec3(q(-4.0), q(3.995), 0.0));
  EXPECT_EQ(r.saturated[2], 0);  // exactly at the range is not clipped
  EXPECT_DOUBLE_EQ(r.y_mps2[0](0), 1.23);
}

TEST(Forward, TurnOnBiasIsOneDrawPerTrial) {
  SensorParams p;
  p.noise.turn_on_bias_sd_mps2 = Vec3(0.01, 0.0, 0.02);
  const auto m = test_motion(500);
  const Vec3 b = model::turn_on_bias(p, {3, 7});
  EXPECT_EQ(b(1), 0.0);
  EXPECT_NE(b(0), 0.0);
  EXPECT_NE(b, model::turn_on_bias(p, {3, 8}));
  const auto r = model::simulate_readings(p, m, {3, 7});
  for (std::size_t k = 0; k < r.size(); ++k) EXPECT_EQ(r.y_mps2[k], m.f_B_mps2[10 * k] + b);
}

TEST(Forward, WhiteNoiseVarianceIsDensitySquaredTimesRate) {
  // Sample variance of n draws has relative sd √(2/n); n = 20000 → 1 %; 5 sd bound.
  SensorParams p;
  p.noise.noise_density_mps2_rthz = Vec3(1e-3, 2e-3, 0.0);
  model::MotionSeries m;
  m.f_B_mps2.assign(200000, Vec3::Zero());
  const auto r = model::simulate_readings(p, m, {1, 0});
  const double n = static_cast<double>(r.size());
  for (int i = 0; i < 2; ++i) {
    double s2 = 0;
    for (const auto& y : r.y_mps2) s2 += y(i) * y(i);
    const double expect = std::pow(p.noise.noise_density_mps2_rthz(i), 2) * 100.0;
    EXPECT_NEAR(s2 / n / expect, 1.0, 5 * std::sqrt(2 / n)) << "axis " << i;
  }
  for (const auto& y : r.y_mps2) ASSERT_EQ(y(2), 0.0);  // axis 2 off: exactly zero
}

TEST(Forward, NoiseScalesWithOrientation) {
  // σ(u) = N √fs (1 + c |u|/g): with |u| = g on axis 0, the sd doubles for c = 1.
  SensorParams p;
  p.noise.noise_density_mps2_rthz = Vec3(1e-3, 1e-3, 1e-3);
  p.noise.noise_orientation_coeff = Vec3(1.0, 1.0, 1.0);
  model::MotionSeries m;
  m.f_B_mps2.assign(200000, Vec3(units::kStandardGravity_mps2, 0, 0));
  const auto r = model::simulate_readings(p, m, {1, 0});
  const double n = static_cast<double>(r.size());
  double s0 = 0, s1 = 0;
  for (const auto& y : r.y_mps2) {
    s0 += std::pow(y(0) - units::kStandardGravity_mps2, 2);
    s1 += y(1) * y(1);
  }
  EXPECT_NEAR(s0 / s1, 4.0, 4.0 * 5 * std::sqrt(4 / n));  // ratio of two variances: rel sd √(4/n)
}

TEST(Forward, JitterKeepsStampsIncreasingAndHasItsSd) {
  SensorParams p;
  p.acq.timestamp_jitter_s = 5e-4;  // 0.05 period
  model::MotionSeries m;
  m.f_B_mps2.assign(200000, Vec3::Zero());
  const auto r = model::simulate_readings(p, m, {1, 0});
  double s2 = 0;
  for (std::size_t k = 0; k < r.size(); ++k) {
    if (k > 0) {
      ASSERT_GT(r.t_ns[k], r.t_ns[k - 1]);
    }
    const double j = static_cast<double>(r.t_ns[k] - static_cast<std::int64_t>(k) * 10'000'000) * 1e-9;
    s2 += j * j;
  }
  const double n = static_cast<double>(r.size());
  EXPECT_NEAR(std::sqrt(s2 / n) / 5e-4, 1.0, 5 * std::sqrt(0.5 / n));  // sd of a sd: σ/√(2n)
}

TEST(Forward, DropsRemoveSamplesAtTheirRate) {
  SensorParams p;
  p.acq.drop_probability = 0.1;
  const auto m = test_motion(200000);
  const auto r = model::simulate_readings(p, m, {1, 0});
  const double n = 20000;
  // Binomial(n, 0.1): sd √(n·0.09) = 42; 5 sd bound.
  EXPECT_NEAR(static_cast<double>(r.size()), 0.9 * n, 5 * std::sqrt(n * 0.09));
  for (std::size_t k = 0; k < r.size(); ++k) {
    const std::int64_t idx = (r.t_ns[k] - m.t0_ns) / 1'000'000;
    EXPECT_EQ(r.y_mps2[k], m.f_B_mps2[static_cast<std::size_t>(idx)]);
  }
}

TEST(Forward, SpikesArriveAtTheirRate) {
  SensorParams p;
  p.noise.spike_rate_hz = 0.5;
  p.noise.spike_size_mps2 = 100.0;
  model::MotionSeries m;
  m.f_B_mps2.assign(2'000'000, Vec3::Zero());  // 2000 s → Poisson mean 1000 per axis, sd 32
  const auto r = model::simulate_readings(p, m, {1, 0});
  for (int i = 0; i < 3; ++i) {
    int count = 0;
    for (const auto& y : r.y_mps2)
      if (y(i) != 0.0) {
        ++count;
        EXPECT_EQ(std::fmod(std::abs(y(i)), 100.0), 0.0);
      }
    EXPECT_NEAR(count, 1000, 5 * std::sqrt(1000.0)) << "axis " << i;
  }
}

TEST(Forward, TemperatureFromProfileOrMotion) {
  SensorParams p;
  p.temperature.kind = model::TemperatureProfile::Kind::ramp;
  p.temperature.start_c = 20.0;
  p.temperature.ramp_c_per_s = 0.5;
  p.det.TB_mps2_per_K = Vec3(0.01, 0, 0);
  p.det.theta0_c = 20.0;
  model::MotionSeries m;
  m.f_B_mps2.assign(3000, Vec3::Zero());
  auto r = model::simulate_readings(p, m, {});
  EXPECT_NEAR(r.temperature_c[100], 20.5, 1e-12);
  EXPECT_NEAR(r.y_mps2[100](0), 0.005, 1e-14);
  m.temperature_c.assign(3000, 30.0);
  r = model::simulate_readings(p, m, {});
  EXPECT_EQ(r.temperature_c[5], 30.0);
  EXPECT_NEAR(r.y_mps2[5](0), 0.1, 1e-14);
  p.temperature.kind = model::TemperatureProfile::Kind::table;
  p.temperature.table_t_s = {0.0, 10.0};
  p.temperature.table_c = {10.0, 30.0};
  EXPECT_DOUBLE_EQ(model::temperature_at(p.temperature, 2.5), 15.0);
  EXPECT_DOUBLE_EQ(model::temperature_at(p.temperature, 20.0), 30.0);
}

TEST(Forward, LinearTruthIsWhatANoiseFreeLinearSensorReads) {
  SensorParams p;
  p.det.K0_mps2 = Vec3(0.1, -0.1, 0.05);
  p.det.M_dev << 0.01, 0.002, 0, 0, -0.01, 0.003, 0.001, 0, 0.02;
  p.det.C_SB_rotvec_rad = Vec3(0.01, 0.02, -0.01);
  p.det.TB_mps2_per_K = Vec3(1e-3, 0, 0);
  p.det.TSF_per_K = Vec3(0, 1e-4, 0);
  p.noise.turn_on_bias_sd_mps2 = Vec3(0.01, 0.01, 0.01);
  p.temperature.start_c = 35.0;
  const auto m = test_motion(1000);
  const auto r = model::simulate_readings(p, m, {4, 2});
  const model::LinearCalibration c = model::linear_truth(p, {4, 2}, 35.0);
  for (std::size_t k = 0; k < r.size(); ++k)
    EXPECT_LT((r.y_mps2[k] - c.forward(m.f_B_mps2[10 * k])).norm(), 1e-13);
  EXPECT_LT((c.b_mps2 - p.det.K0_mps2 - model::turn_on_bias(p, {4, 2}) - Vec3(0.01, 0, 0)).norm(), 1e-15);
}

TEST(Forward, DecimatedMotionGivesBitIdenticalReadings) {
  SensorParams p = [] {
    SensorParams q;
    q.det.K0_mps2 = Vec3(0.01, 0.02, -0.03);
    q.det.K2_per_mps2 = Vec3(1e-4, 0, 0);
    q.det.size_effect_r_B_m[2] = Vec3(0.01, 0, 0);
    q.noise.noise_density_mps2_rthz.setConstant(1e-3);
    q.noise.bias_instability_mps2.setConstant(1e-4);
    q.noise.bias_instability_tau_s.setConstant(10.0);
    q.noise.random_walk_mps3_rthz.setConstant(1e-5);
    q.noise.spike_rate_hz = 0.5;
    q.noise.spike_size_mps2 = 1.0;
    q.acq.timestamp_jitter_s = 1e-5;
    q.acq.drop_probability = 0.01;
    q.acq.resolution_mps2 = 1e-4;
    q.temperature.kind = model::TemperatureProfile::Kind::ramp;
    q.temperature.ramp_c_per_s = 0.1;
    return q;
  }();
  const auto m = test_motion(20000);
  const auto d = model::decimate_for(p, m);
  EXPECT_EQ(d.size(), 2000u);
  const auto a = model::simulate_readings(p, m, {3, 9}), b = model::simulate_readings(p, d, {3, 9});
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a.t_ns, b.t_ns);
  EXPECT_EQ(a.y_mps2, b.y_mps2);
  EXPECT_EQ(a.temperature_c, b.temperature_c);
  EXPECT_EQ(a.saturated, b.saturated);
  p.acq.antialias_order = 1;
  p.acq.antialias_bandwidth_hz = 20;
  EXPECT_EQ(model::decimate_for(p, m).size(), m.size());
}

TEST(Forward, TurnOnBiasSpreadOverTrialsIsTheConfiguredSd) {
  // One draw per trial, key (seed, trial): over N = 4000 trials the sample variance of each
  // axis against the configured sd². (N−1)s²/σ² is χ²(N−1), so s²/σ² has sd √(2/(N−1)) =
  // 0.0224; allowance 4 sd. The mean has sd σ/√N; allowance 4 sd. The axes are independent
  // streams: correlation sd 1/√N, allowance 4/√N. Caught when broken: the sd applied as a
  // variance (σ² instead of σ: 100× too small here), one stream shared by the three axes
  // (correlation 1), the trial left out of the key (every trial the same bias: s² = 0).
  SensorParams p;
  p.noise.turn_on_bias_sd_mps2 = Vec3(0.01, 0.05, 0.002);
  const int N = 4000;
  std::vector<Vec3> b(N);
  for (int t = 0; t < N; ++t)
    b[static_cast<std::size_t>(t)] = model::turn_on_bias(p, {20240611, static_cast<std::uint64_t>(t)});
  Vec3 mean = Vec3::Zero();
  for (const auto& v : b) mean += v / N;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& v : b) cov += (v - mean) * (v - mean).transpose() / (N - 1);
  for (int i = 0; i < 3; ++i) {
    const double sd = p.noise.turn_on_bias_sd_mps2(i);
    EXPECT_NEAR(cov(i, i) / (sd * sd), 1.0, 4 * std::sqrt(2.0 / (N - 1))) << "axis " << i;
    EXPECT_NEAR(mean(i), 0.0, 4 * sd / std::sqrt(static_cast<double>(N))) << "axis " << i;
    for (int j = i + 1; j < 3; ++j)
      EXPECT_NEAR(cov(i, j) / std::sqrt(cov(i, i) * cov(j, j)), 0.0, 4 / std::sqrt(static_cast<double>(N)))
          << "axes " << i << ", " << j;
  }
}

TEST(Forward, AntiAliasFilterRunsAtThePhysicsRateBeforeDecimation) {
  // Physics 1000 Hz, output 100 Hz, first-order Butterworth at 20 Hz, a unit step at physics
  // sample 5 (the filter starts in steady state on the first sample, 0). By hand: the bilinear
  // first-order section y_n = b0 (x_n + x_{n−1}) + p y_{n−1}, K = tan(π f_c/f_phys),
  // b0 = K/(1+K), p = (1−K)/(1+K), has step response y_n = 1 − (1 − b0) p^(n−5) for n ≥ 5,
  // and output sample k is physics sample 10k. Caught when broken: the filter designed at the
  // output rate (K = tan(π·20/100)), output k taken from physics sample 10k + 9, the filter
  // applied after decimation.
  SensorParams p;
  p.acq.sample_rate_hz = 100;
  p.acq.antialias_order = 1;
  p.acq.antialias_bandwidth_hz = 20;
  model::MotionSeries m;
  m.dt_ns = 1'000'000;
  for (int n = 0; n < 400; ++n) m.f_B_mps2.emplace_back(n >= 5 ? 1.0 : 0.0, 0.0, n >= 5 ? -2.0 : 0.0);
  const auto r = model::simulate_readings(p, m, {});
  ASSERT_EQ(r.size(), 40u);
  const double K = std::tan(units::kPi * 20.0 / 1000.0), b0 = K / (1 + K), pole = (1 - K) / (1 + K);
  EXPECT_EQ(r.y_mps2[0], Vec3::Zero());
  for (std::size_t k = 1; k < r.size(); ++k) {
    const double step = 1 - (1 - b0) * std::pow(pole, static_cast<double>(10 * k - 5));
    EXPECT_NEAR(r.y_mps2[k](0), step, 1e-12) << "output sample " << k;
    EXPECT_NEAR(r.y_mps2[k](2), -2 * step, 1e-12) << "output sample " << k;
    EXPECT_EQ(r.y_mps2[k](1), 0.0);
  }
  // The response is not yet settled at output 1 (physics 5 samples after the step): the
  // figure above is the filter's, not the step's.
  EXPECT_LT(r.y_mps2[1](0), 0.8);
}

// ---- bad input -----------------------------------------------------------------------------

namespace {
void expect_refused(const std::function<void(SensorParams&)>& edit, const std::string& name,
                    const std::string& value, double physics_hz = 1000.0) {
  SensorParams p;
  edit(p);
  try {
    p.validate(physics_hz);
    ADD_FAILURE() << "accepted " << name << " = " << value;
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr(name));
    EXPECT_THAT(e.what(), ::testing::HasSubstr(value));
  }
}
}  // namespace

TEST(Validate, RefusesBadParametersByNameAndValue) {
  expect_refused([](SensorParams& p) { p.noise.noise_density_mps2_rthz(1) = -0.5; },
                 "noise.noise_density_mps2_rthz[1]", "-0.5");
  expect_refused([](SensorParams& p) { p.acq.range_mps2 = 0.0; }, "acq.range_mps2", "0");
  expect_refused([](SensorParams& p) { p.acq.range_mps2 = -3.0; }, "acq.range_mps2", "-3");
  expect_refused([](SensorParams& p) { p.acq.resolution_mps2 = -0.25; }, "acq.resolution_mps2", "-0.25");
  expect_refused(
      [](SensorParams& p) {
        p.noise.bias_instability_mps2(2) = 1e-4;
        p.noise.bias_instability_tau_s(2) = 0.0;
      },
      "noise.bias_instability_tau_s[2]", "0");
  expect_refused(
      [](SensorParams& p) {
        p.noise.bias_instability_mps2(0) = 1e-4;
        p.noise.bias_instability_tau_s(0) = -2.0;
      },
      "noise.bias_instability_tau_s[0]", "-2");
  expect_refused([](SensorParams& p) { p.det.M_dev(0, 0) = -1.0; }, "det.M_dev", "det 0");
  expect_refused(
      [](SensorParams& p) {
        p.det.M_dev.row(2) = Vec3(1.0, 1.0, -1.0);  // row 2 of I + M_dev = row 0 + row 1
      },
      "det.M_dev", "det 0");
  expect_refused([](SensorParams& p) { p.det.M_dev(1, 2) = std::nan(""); }, "det.M_dev(1,2)", "nan");
  expect_refused([](SensorParams& p) { p.det.K0_mps2(0) = INFINITY; }, "det.K0_mps2[0]", "inf");
  expect_refused([](SensorParams& p) { p.acq.sample_rate_hz = 2000; }, "acq.sample_rate_hz", "2000");
  expect_refused([](SensorParams& p) { p.acq.sample_rate_hz = 300; }, "acq.sample_rate_hz", "300");
  expect_refused([](SensorParams& p) { p.acq.sample_rate_hz = 0; }, "acq.sample_rate_hz", "0");
  expect_refused([](SensorParams& p) { p.acq.antialias_order = 3; }, "acq.antialias_order", "3");
  expect_refused(
      [](SensorParams& p) {
        p.acq.antialias_order = 1;
        p.acq.antialias_bandwidth_hz = 0;
      },
      "acq.antialias_bandwidth_hz", "0");
  expect_refused([](SensorParams& p) { p.acq.drop_probability = 1.0; }, "acq.drop_probability", "1");
  expect_refused([](SensorParams& p) { p.acq.timestamp_jitter_s = 0.01; }, "acq.timestamp_jitter_s", "0.01");
  expect_refused([](SensorParams& p) { p.noise.spike_rate_hz = -1; }, "noise.spike_rate_hz", "-1");
  expect_refused(
      [](SensorParams& p) {
        p.temperature.kind = model::TemperatureProfile::Kind::table;
        p.temperature.table_t_s = {0.0, 0.0};
        p.temperature.table_c = {1.0, 2.0};
      },
      "temperature.table_t_s[1]", "0");
  SensorParams ok;
  EXPECT_NO_THROW(ok.validate(1000.0));
  ok.acq.sample_rate_hz = 1000;
  EXPECT_NO_THROW(ok.validate(1000.0));
}

TEST(Validate, ForwardModelRefusesRateNotDividingPhysicsRate) {
  SensorParams p;
  p.acq.sample_rate_hz = 300;
  EXPECT_THROW(model::simulate_readings(p, test_motion(100), {}), Error);
  p.acq.sample_rate_hz = 100;
  p.det.size_effect_r_B_m[0] = Vec3(0.01, 0, 0);
  auto m = test_motion(100);
  m.omega_B_radps.clear();
  EXPECT_THROW(model::simulate_readings(p, m, {}), Error);
}

// ---- determinism across threads and processes -----------------------------------------

namespace {
SensorParams noisy_params() {
  SensorParams p;
  p.det.K0_mps2 = Vec3(0.01, 0.02, -0.03);
  p.det.K2_per_mps2 = Vec3(1e-4, 0, 0);
  p.noise.noise_density_mps2_rthz.setConstant(1e-3);
  p.noise.bias_instability_mps2.setConstant(1e-4);
  p.noise.bias_instability_tau_s.setConstant(10.0);
  p.noise.random_walk_mps3_rthz.setConstant(1e-5);
  p.noise.turn_on_bias_sd_mps2.setConstant(1e-3);
  p.noise.spike_rate_hz = 0.1;
  p.noise.spike_size_mps2 = 1.0;
  p.acq.timestamp_jitter_s = 1e-5;
  p.acq.drop_probability = 0.01;
  p.acq.resolution_mps2 = 1e-4;
  return p;
}

std::uint64_t readings_hash(const model::Readings& r) {
  // FNV-1a over the exact bytes of every field.
  std::uint64_t h = 0xcbf29ce484222325ULL;
  const auto mix = [&](const void* data, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 0x100000001b3ULL;
  };
  for (std::size_t k = 0; k < r.size(); ++k) {
    mix(&r.t_ns[k], sizeof(std::int64_t));
    mix(r.y_mps2[k].data(), 3 * sizeof(double));
    mix(&r.temperature_c[k], sizeof(double));
    mix(&r.saturated[k], 1);
  }
  return h;
}

std::uint64_t trial_hash(std::uint64_t seed, std::uint64_t trial) {
  return readings_hash(model::simulate_readings(noisy_params(), test_motion(20000), {seed, trial}));
}
}  // namespace

TEST(ParallelDeterminism, SameTrialBitIdenticalAcrossThreads) {
  std::uint64_t h_main = trial_hash(11, 5), h_a = 0, h_b = 0;
  std::thread a([&] { h_a = trial_hash(11, 5); });
  std::thread b([&] {
    trial_hash(11, 4);  // other work on the thread first must not matter
    h_b = trial_hash(11, 5);
  });
  a.join();
  b.join();
  EXPECT_EQ(h_a, h_main);
  EXPECT_EQ(h_b, h_main);
  EXPECT_NE(trial_hash(11, 6), h_main);
  EXPECT_NE(trial_hash(12, 5), h_main);
}

// Run by the test below in a child process of this same executable.
TEST(Determinism, DISABLED_ChildPrintsTrialHash) {
  if (!std::getenv("ACCELBENCH_DETERMINISM_CHILD"))
    GTEST_SKIP() << "only runs as the child of AcrossProcesses";
  std::printf("HASH %llu\n", static_cast<unsigned long long>(trial_hash(11, 5)));
}

TEST(Determinism, SameTrialBitIdenticalAcrossProcesses) {
  const std::string cmd =
      "ACCELBENCH_DETERMINISM_CHILD=1 /proc/" + std::to_string(::getpid()) +
      "/exe --gtest_also_run_disabled_tests --gtest_filter=Determinism.DISABLED_ChildPrintsTrialHash 2>&1";
  FILE* pipe = ::popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char line[512];
  unsigned long long child = 0;
  bool found = false;
  while (std::fgets(line, sizeof line, pipe))
    if (std::sscanf(line, "HASH %llu", &child) == 1) found = true;
  ASSERT_EQ(::pclose(pipe), 0);
  ASSERT_TRUE(found);
  EXPECT_EQ(child, trial_hash(11, 5));
}

// The deterministic part is a template so estimators can run it on other scalar types
// (ceres::Jet); long double stands in for one here and must agree with double.
TEST(Deterministic, TemplatedOnTheScalar) {
  model::Deterministic d;
  d.K0_mps2 = Vec3(0.1, -0.2, 0.3);
  d.M_dev << 0.01, 0.002, -0.003, 0.004, -0.02, 0.005, -0.006, 0.007, 0.03;
  d.K2_per_mps2 = Vec3(1e-3, 0, -1e-3);
  d.dK1_asym = Vec3(0, 0.01, 0);
  d.TSF_per_K = Vec3(1e-4, 0, 0);
  using V = Eigen::Matrix<long double, 3, 1>;
  const V yl =
      model::deterministic_output<long double>(d, kF.cast<long double>(), V::Zero(), V::Zero(), 30.0L);
  const Vec3 y = eval(d, kF, 30.0, Vec3::Zero(), Vec3::Zero());
  EXPECT_LT((yl.cast<double>() - y).norm(), 1e-14);
}

TEST(Temperature, StepsProfileSettlesToFirstOrderAndFeedsTheReadings) {
  model::SensorParams p;
  p.temperature.kind = model::TemperatureProfile::Kind::steps;
  p.temperature.start_c = 20.0;
  p.temperature.table_t_s = {1.0};
  p.temperature.table_c = {40.0};
  p.temperature.settle_tau_s = 2.0;
  EXPECT_DOUBLE_EQ(model::temperature_at(p.temperature, 0.5), 20.0);
  EXPECT_NEAR(model::temperature_at(p.temperature, 3.0), 40.0 - 20.0 * std::exp(-1.0), 1e-12);
  p.temperature.settle_tau_s = -1.0;
  EXPECT_THROW(p.validate(), Error);
  p.temperature.settle_tau_s = 2.0;
  p.temperature.table_c.clear();
  EXPECT_THROW(p.validate(), Error);
}
