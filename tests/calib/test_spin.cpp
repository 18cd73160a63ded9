// spin_lever_arm / spin_size_effect on readings of the forward model (model::simulate_readings)
// for a hand-made motion: six static poses, then steady spins about the vertical.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/spin.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "synth.hpp"

namespace accelbench::calib::test {
namespace {

using ::testing::HasSubstr;

struct SpinCase {
  std::vector<Vec3> poses = six_position();
  /// Spins: (up direction = axis, rate).
  std::vector<std::pair<Vec3, double>> spins;
  Vec3 lever_B_m{0.10, -0.03, 0.02};
  std::array<Vec3, 3> size_B_m = {Vec3::Zero(), Vec3(0.004, 0.010, -0.003), Vec3(-0.006, 0.002, 0.008)};
  bool with_gyro = false;
};

struct SpinRecording {
  model::Readings readings;
  std::vector<PoseObservation> poses;
  std::vector<SpinWindow> windows;
  model::SensorParams params;
};

// 1 kHz motion, 100 Hz readings, no noise: each pose 2 s, each spin 3 s at constant rate (the
// sensor point's specific force includes the lever arm's centripetal term, as the simulator's).
SpinRecording record(const SpinCase& c) {
  SpinRecording out;
  model::SensorParams& p = out.params;
  p.det.K0_mps2 = Vec3(0.08, -0.11, 0.05);
  p.det.M_dev << 0.002, 0.004, -0.003, -0.001, -0.0015, 0.002, 0.003, -0.002, 0.0025;
  p.det.C_SB_rotvec_rad = Vec3(0.002, -0.001, 0.003);
  p.det.size_effect_r_B_m = c.size_B_m;
  p.acq.sample_rate_hz = 100.0;
  model::MotionSeries m;
  m.dt_ns = 1'000'000;
  const auto add = [&](const Vec3& f, const Vec3& w, int steps) {
    for (int k = 0; k < steps; ++k) {
      m.f_B_mps2.push_back(f);
      m.omega_B_radps.push_back(w);
      m.alpha_B_radps2.push_back(Vec3::Zero());
    }
  };
  const auto now_ns = [&] { return static_cast<std::int64_t>(m.f_B_mps2.size()) * m.dt_ns; };
  for (const Vec3& u : c.poses) add(kG * u, Vec3::Zero(), 2000);
  for (std::size_t s = 0; s < c.spins.size(); ++s) {
    const Vec3 n = c.spins[s].first.normalized();
    const Vec3 w = c.spins[s].second * n;
    SpinWindow sw;
    sw.axis_B = n;
    sw.rate_radps = c.spins[s].second;
    sw.start_ns = sw.steady_start_ns = now_ns();
    sw.up_B = n;
    sw.label = "spin " + std::to_string(s);
    add(kG * n + w.cross(w.cross(c.lever_B_m)), w, 3000);
    sw.end_ns = sw.steady_end_ns = now_ns() - m.dt_ns;
    out.windows.push_back(sw);
  }
  out.readings = model::simulate_readings(p, m, {1, 0});
  if (c.with_gyro) {
    for (std::size_t k = 0; k < out.readings.size(); ++k)
      out.readings.gyro_radps.push_back(
          m.omega_B_radps[static_cast<std::size_t>(out.readings.t_ns[k] / m.dt_ns)]);
  }
  for (std::size_t k = 0; k < c.poses.size(); ++k) {
    PoseObservation o;
    Vec3 s = Vec3::Zero();
    int n = 0;
    for (std::size_t j = 0; j < out.readings.size(); ++j) {
      const std::int64_t t = out.readings.t_ns[j];
      if (t >= static_cast<std::int64_t>(k) * 2'000'000'000 + 200'000'000 &&
          t < static_cast<std::int64_t>(k + 1) * 2'000'000'000 - 200'000'000) {
        s += out.readings.y_mps2[j];
        ++n;
      }
    }
    o.mean_mps2 = s / n;
    o.samples = n;
    o.up_B = c.poses[k];
    out.poses.push_back(o);
  }
  return out;
}

CalibInput input_of(const SpinRecording& r) {
  CalibInput in;
  in.poses = r.poses;
  in.spins = spin_observations(r.readings, r.windows, 0.2);
  in.noise_from_residuals = true;  // noise-free: no sd to weight by
  return in;
}

// Three spins about the face diagonals see every component of the three points.
std::vector<std::pair<Vec3, double>> diagonal_spins() {
  const double w = 90.0 * units::kDegToRad;
  return {{Vec3(1, 1, 0), w}, {Vec3(0, 1, 1), -w}, {Vec3(1, 0, 1), 1.5 * w}};
}

TEST(SpinSizeEffect, NoiseFreeRecoversLeverArmAndOffsets) {
  for (bool gyro : {false, true}) {
    SpinCase c;
    c.spins = diagonal_spins();
    c.with_gyro = gyro;
    const SpinRecording r = record(c);
    const CalibInput in = input_of(r);
    for (const auto& s : in.spins) EXPECT_EQ(s.rate_source, gyro ? "gyro" : "schedule");
    const Estimate e = estimate("spin_size_effect", in);
    ASSERT_EQ(e.names, spin_parameter_names(true));
    EXPECT_TRUE(e.observability.ok);
    const Eigen::VectorXd truth = spin_parameters_of(c.lever_B_m, c.size_B_m, true);
    for (Eigen::Index j = 0; j < truth.size(); ++j)
      EXPECT_NEAR(e.values(j), truth(j), 1e-9 * truth.norm()) << e.names[static_cast<std::size_t>(j)];
    // The linear part of the joint fit is the model's linear truth.
    const model::LinearCalibration lt = model::linear_truth(r.params, {1, 0});
    EXPECT_LT((e.linear->M - lt.M).norm(), 1e-9);
    EXPECT_LT((e.linear->b_mps2 - lt.b_mps2).norm(), 1e-9);
    EXPECT_THAT(e.notes, ::testing::Contains(HasSubstr(gyro ? "rate from gyro" : "rate from schedule")));
  }
}

TEST(SpinSizeEffect, LeverArmModelRecoversOnePoint) {
  SpinCase c;
  c.spins = diagonal_spins();
  c.size_B_m = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  const Estimate e = estimate("spin_lever_arm", input_of(record(c)));
  ASSERT_EQ(e.names.size(), 3u);
  for (int j = 0; j < 3; ++j) EXPECT_NEAR(e.values(j), c.lever_B_m(j), 1e-9 * c.lever_B_m.norm());
}

TEST(SpinSizeEffect, SpinAboutZSeesNothingOfRz) {
  SpinCase c;
  c.poses = six_position();
  c.spins = {{Vec3::UnitZ(), 2.0}, {-Vec3::UnitZ(), 2.0}};
  c.size_B_m = {Vec3::Zero(), Vec3::Zero(), Vec3::Zero()};
  const Estimate e = estimate("spin_lever_arm", input_of(record(c)));
  // r_z: no value, named as undetermined; r_x, r_y recovered.
  EXPECT_EQ(e.names, (std::vector<std::string>{"lever_x", "lever_y"}));
  EXPECT_EQ(e.observability.undetermined, std::vector<std::string>{"lever_z"});
  EXPECT_FALSE(e.observability.ok);
  EXPECT_THAT(e.observability.reason, HasSubstr("lever_z"));
  EXPECT_NEAR(e.values(0), c.lever_B_m(0), 1e-9);
  EXPECT_NEAR(e.values(1), c.lever_B_m(1), 1e-9);
  // The size-effect model with z spins: the x axis sees its own p_0x = lever_x, the y axis only
  // p_1y = lever_y + size_y_y (a sum: neither part is determined), the z axis nothing.
  const Estimate s = estimate("spin_size_effect", input_of(record(c)));
  EXPECT_EQ(s.names, std::vector<std::string>{"lever_x"});
  // The unseen lever_y, lever_z still reach the x axis through its misalignment (M01, M02): held
  // at zero, they bias lever_x by about (M01 lever_y + M02 lever_z)/M00 (docs/calibration.md).
  const Mat3 M = model::linear_truth(record(c).params, {1, 0}).M;
  const double leak = std::abs(M(0, 1) * c.lever_B_m(1) + M(0, 2) * c.lever_B_m(2)) / M(0, 0);
  EXPECT_NEAR(s.values(0), c.lever_B_m(0), 1.5 * leak + 1e-9);
  for (const char* n : {"lever_y", "lever_z", "size_y_y", "size_z_z"})
    EXPECT_THAT(s.observability.undetermined, ::testing::Contains(n));
}

TEST(SpinSizeEffect, RefusesWhatItCannotUse) {
  SpinCase c;
  c.spins = diagonal_spins();
  SpinRecording r = record(c);
  // No spins at all.
  CalibInput none;
  none.poses = r.poses;
  none.noise_from_residuals = true;
  EXPECT_FALSE(supports("spin_size_effect", none));
  EXPECT_THROW(
      {
        try {
          estimate("spin_size_effect", none);
        } catch (const Error& e) {
          EXPECT_THAT(e.what(), HasSubstr("no spin segments"));
          throw;
        }
      },
      Error);
  // A spin axis off the vertical: gravity would turn in the body.
  r.windows[0].up_B = Vec3::UnitZ();
  try {
    spin_observations(r.readings, r.windows, 0.2);
    FAIL() << "accepted a spin axis off the vertical";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("spin 0"));
    EXPECT_THAT(e.what(), HasSubstr("not along the gravity direction"));
  }
  // A window with no samples left after the trim.
  r = record(c);
  r.windows[1].steady_end_ns = r.windows[1].steady_start_ns + 100'000'000;
  EXPECT_THROW(spin_observations(r.readings, r.windows, 0.2), Error);
}

TEST(SpinSizeEffect, GyroFindsTheSteadyPartInsideTheSegment) {
  // With a gyro, the steady part comes from the rate: a window whose commanded steady part is
  // too wide (includes rest samples) still yields only constant-rate samples.
  SpinCase c;
  c.spins = diagonal_spins();
  c.with_gyro = true;
  SpinRecording r = record(c);
  const std::int64_t steady_start = r.windows[0].steady_start_ns;
  r.windows[0].start_ns -= 1'000'000'000;  // one second of the last pose's rest
  const auto obs = spin_observations(r.readings, r.windows, 0.2);
  EXPECT_GE(obs[0].start_ns, steady_start + 200'000'000 - 10'000'000);
  EXPECT_EQ(obs[0].rate_source, "gyro");
  EXPECT_NEAR(obs[0].omega_B_radps.norm(), c.spins[0].second, 1e-12);
}

}  // namespace
}  // namespace accelbench::calib::test
