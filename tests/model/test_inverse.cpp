#include <gtest/gtest.h>

#include <cmath>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/inverse.hpp"
#include "accelbench/model/rng.hpp"

using namespace accelbench;
using namespace accelbench::model;

namespace {
Vec3 random_vec(RandomStream& r, double s) { return s * Vec3(r.normal(), r.normal(), r.normal()); }

Deterministic random_linear(RandomStream& r) {
  Deterministic d;
  d.K0_mps2 = random_vec(r, 0.2);
  for (int i = 0; i < 9; ++i) d.M_dev(i / 3, i % 3) = 0.02 * r.normal();
  d.C_SB_rotvec_rad = random_vec(r, 0.05);
  return d;
}
}  // namespace

TEST(Inverse, LinearInverseOfForwardIsIdentity) {
  RandomStream r(9, 0, "inverse-test");
  for (int trial = 0; trial < 50; ++trial) {
    const Deterministic d = random_linear(r);
    const Vec3 f = random_vec(r, 10.0);
    const Vec3 y = deterministic_output<double>(d, f, Vec3::Zero(), Vec3::Zero(), 25.0);
    EXPECT_LT((corrected_specific_force(linear_part(d), {y})[0] - f).norm(), 1e-12);
    EXPECT_LT((InverseModel(d).specific_force(y, 25.0) - f).norm(), 1e-12);
  }
}

TEST(Inverse, NonlinearInverseOfForwardIsIdentity) {
  // Nonlinear terms of realistic size (K2 ~ 1e-3/(m/s²) is 1 % at 10 m/s², large for a MEMS
  // part) and inputs inside a ±4 g range: the model is monotonic there, Newton converges.
  RandomStream r(9, 1, "inverse-test");
  for (int trial = 0; trial < 50; ++trial) {
    Deterministic d = random_linear(r);
    d.K2_per_mps2 = random_vec(r, 1e-3);
    d.K3_per_mps2sq = random_vec(r, 1e-5);
    d.Kip_per_mps2 = random_vec(r, 5e-4);
    d.Kio_per_mps2 = random_vec(r, 5e-4);
    d.dK1_asym = random_vec(r, 1e-3);
    d.TB_mps2_per_K = random_vec(r, 1e-3);
    d.TSF_per_K = random_vec(r, 1e-4);
    d.size_effect_r_B_m[1] = random_vec(r, 0.01);
    const Vec3 f = random_vec(r, 15.0).cwiseMax(-39.0).cwiseMin(39.0);
    const Vec3 w = random_vec(r, 1.0), a = random_vec(r, 2.0);
    const double theta = 25.0 + 10.0 * r.normal();
    const Vec3 y = deterministic_output<double>(d, f, w, a, theta);
    EXPECT_LT((InverseModel(d).specific_force(y, theta, w, a) - f).norm(), 1e-9) << "trial " << trial;
  }
}

TEST(Inverse, ReadingsLevelRoundTrip) {
  SensorParams p;
  RandomStream r(9, 2, "inverse-test");
  p.det = random_linear(r);
  p.det.K2_per_mps2 = Vec3(1e-3, -5e-4, 2e-4);
  p.det.K3_per_mps2sq = Vec3(1e-5, 0, -1e-5);
  p.det.TB_mps2_per_K = Vec3(1e-3, 0, 0);
  p.temperature.kind = TemperatureProfile::Kind::ramp;
  p.temperature.ramp_c_per_s = 1.0;
  MotionSeries m;
  for (int k = 0; k < 5000; ++k) m.f_B_mps2.push_back(random_vec(r, 9.0));
  const Readings y = simulate_readings(p, m, {});
  const auto f = InverseModel(p.det).specific_force(y);
  ASSERT_EQ(f.size(), 500u);
  for (std::size_t k = 0; k < f.size(); ++k) ASSERT_LT((f[k] - m.f_B_mps2[10 * k]).norm(), 1e-9);
}

TEST(Inverse, RollPitchConvention) {
  const double g = units::kStandardGravity_mps2;
  for (double roll : {-2.5, -0.7, 0.0, 0.3, 1.2, 3.0}) {
    for (double pitch : {-1.4, -0.2, 0.0, 0.5, 1.5}) {
      const Mat3 R_WB = (Eigen::AngleAxisd(0.8, Vec3::UnitZ()) * Eigen::AngleAxisd(pitch, Vec3::UnitY()) *
                         Eigen::AngleAxisd(roll, Vec3::UnitX()))
                            .toRotationMatrix();
      const Vec3 f_B = R_WB.transpose() * Vec3(0, 0, g);
      const Tilt t = tilt_of(f_B);
      EXPECT_NEAR(t.roll_rad, roll, 1e-12);
      EXPECT_NEAR(t.pitch_rad, pitch, 1e-12);
      EXPECT_LT((gravity_direction(f_B) - R_WB.row(2).transpose()).norm(), 1e-15);
    }
  }
  EXPECT_NEAR(tilt_error_rad(Vec3(0, 0, 1), Vec3(0, std::sin(0.01), std::cos(0.01))), 0.01, 1e-15);
}

TEST(Inverse, NewtonJacobianMatchesCentralDifferences) {
  // The Newton step's J = ∂g/∂f (inverse.hpp) against central differences of the forward model,
  // with every nonlinear, asymmetric, thermal and size-effect term on. Step h = 1e-4 m/s²: the
  // truncation error is h²/6 · ∂³g ≈ 1e-8 · 6K3 ≈ 1e-12 and the rounding ε|g|/h ≈ 1e-10, so
  // 1e-8 leaves room for both while a wrong entry of the size of one term (Kip_i u_i ≈ 5e-3 at
  // 10 m/s²) is far outside it. Caught when broken: ∂x_i/∂u_p set to 0 (the Kip cross term),
  // the sign of δK1 flipped, TSF's (θ−θ0) factor dropped.
  RandomStream r(9, 2, "inverse-test");
  for (int trial = 0; trial < 50; ++trial) {
    Deterministic d = random_linear(r);
    d.K2_per_mps2 = random_vec(r, 1e-3);
    d.K3_per_mps2sq = random_vec(r, 1e-5);
    d.Kip_per_mps2 = random_vec(r, 5e-4);
    d.Kio_per_mps2 = random_vec(r, 5e-4);
    d.dK1_asym = random_vec(r, 1e-2);
    d.TB_mps2_per_K = random_vec(r, 1e-3);
    d.TSF_per_K = random_vec(r, 1e-3);
    d.size_effect_r_B_m[0] = random_vec(r, 0.01);
    Vec3 f = random_vec(r, 15.0).cwiseMax(-39.0).cwiseMin(39.0);
    // Keep each axis's input away from u = 0, where δK1 sgn(u) makes g non-differentiable.
    for (int i = 0; i < 3; ++i)
      if (std::abs(f[i]) < 1.0) f[i] = f[i] < 0 ? -1.0 : 1.0;
    const Vec3 w = random_vec(r, 1.0), a = random_vec(r, 2.0);
    const double theta = 25.0 + 10.0 * r.normal();
    const InverseModel inv(d);
    const Mat3 J = inv.jacobian(f, theta, w, a);
    const double h = 1e-4;
    for (int j = 0; j < 3; ++j) {
      const Vec3 e = h * Vec3::Unit(j);
      const Vec3 col = (deterministic_output<double>(d, f + e, w, a, theta) -
                        deterministic_output<double>(d, f - e, w, a, theta)) /
                       (2 * h);
      for (int i = 0; i < 3; ++i)
        EXPECT_NEAR(J(i, j), col[i], 1e-8) << "trial " << trial << " J(" << i << "," << j << ")";
    }
  }
}
