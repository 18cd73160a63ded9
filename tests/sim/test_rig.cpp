// The Bullet rigs and the truth they record.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <thread>

#include "../../sim/src/rigs.hpp"  // detail::simulate_with: world stepping vs direct multibody stepping
#include "accelbench/sim/rig.hpp"

namespace {

using namespace accelbench;
using namespace accelbench::sim;

constexpr double kDeg = units::kDegToRad;

ScheduleSpec short_schedule(const std::string& preset) {
  ScheduleSpec s;
  s.preset = preset;
  s.dwell_s = 1.5;  // settling takes ~0.6 s at the default 5 Hz bandwidth; mid-dwell is settled
  s.transition_s = 1.0;
  s.initial_rest_s = 0.5;
  return s;
}

RigConfig rig_of(const std::string& type) {
  RigConfig r;
  r.type = type;
  return r;
}

std::size_t index_of(const SimulationResult& r, std::int64_t t_ns) {
  return static_cast<std::size_t>(t_ns / r.truth.motion.dt_ns);
}

class BothRigs : public ::testing::TestWithParam<std::string> {};
INSTANTIATE_TEST_SUITE_P(Sim, BothRigs, ::testing::Values("gimbal", "free"));

// In every dwell, once settled, the truth reads the reached pose's gravity with |f| = g; the
// static flag agrees with its definition at every sample, and is never set while moving.
TEST_P(BothRigs, SettledDwellReadsGravityOfTheReachedPose) {
  const RigConfig rig = rig_of(GetParam());
  const SimulationResult r = simulate(rig, short_schedule("dodecahedron_20"), 1);
  const Trajectory& tr = r.truth;
  const double g = rig.gravity_mps2;
  ASSERT_EQ(tr.size(), r.truth.motion.size());
  ASSERT_EQ(r.reached_q_WB.size(), 20u);
  std::size_t static_total = 0, dwell_total = 0;
  for (std::size_t i = 0; i < r.nominal.poses.size(); ++i) {
    const NominalPose& p = r.nominal.poses[i];
    const Vec3 up_reached = up_of(r.reached_q_WB[i]);
    const std::size_t b = index_of(r, p.dwell_start_ns), e = index_of(r, p.dwell_end_ns);
    bool settled = false;
    dwell_total += e - b + 1;
    for (std::size_t k = b; k <= e; ++k) {
      EXPECT_EQ(tr.pose[k], static_cast<int>(i));
      if (!tr.is_static[k]) continue;
      settled = true;
      ++static_total;
      const Vec3& f = tr.motion.f_B_mps2[k];
      ASSERT_LE((f - g * up_reached).norm(), 1e-9) << "pose " << i << " sample " << k;
      ASSERT_LE(std::abs(f.norm() - g), 1e-9);
    }
    EXPECT_TRUE(settled) << "pose " << i << " never settled";
    // After a move the body arrives moving: the flag must not be set at the dwell's start.
    if (i > 0) {
      EXPECT_FALSE(tr.is_static[b]) << "pose " << i;
    }
  }
  EXPECT_GT(static_total, dwell_total / 2);  // settled within ~0.6 s of each 1.5 s dwell
  // The flag is the criterion, sample by sample (|a_S| = |f_B − R_WBᵀ (0,0,g)|).
  const SettleCriterion& c = rig.settle;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const Vec3 a_S = tr.motion.f_B_mps2[k] - tr.q_WB[k].conjugate() * Vec3(0, 0, g);
    const bool still = tr.motion.omega_B_radps[k].norm() <= c.omega_tol_radps &&
                       tr.motion.alpha_B_radps2[k].norm() <= c.alpha_tol_radps2 &&
                       a_S.norm() <= c.accel_tol_mps2;
    if (tr.is_static[k]) {
      ASSERT_TRUE(still) << k;
    }
    if (tr.pose[k] < 0 && k >= index_of(r, r.nominal.poses[0].dwell_start_ns)) {
      ASSERT_FALSE(tr.is_static[k]) << "static while moving at sample "
                                    << k;  // moves only after the first dwell
    }
  }
}

TEST_P(BothRigs, DefaultRigReachesTheNominalPoseWithinAMillidegree) {
  const SimulationResult r = simulate(rig_of(GetParam()), short_schedule("dodecahedron_20"), 1);
  for (std::size_t i = 0; i < r.nominal.poses.size(); ++i) {
    const double err_deg = r.reached_q_WB[i].angularDistance(r.nominal.poses[i].q_WB) / kDeg;
    EXPECT_LT(err_deg, 1e-3) << "pose " << i;
    const double up_err_deg =
        std::asin(std::min(1.0, up_of(r.reached_q_WB[i]).cross(r.nominal.poses[i].up_B).norm())) / kDeg;
    EXPECT_LT(up_err_deg, 1e-3) << "pose " << i;
  }
}

TEST_P(BothRigs, PositioningErrorHasTheRequestedRms) {
  RigConfig rig = rig_of(GetParam());
  ScheduleSpec s;
  s.preset = "fibonacci_200";
  s.dwell_s = 0.8;
  s.transition_s = 0.4;
  s.initial_rest_s = 0.0;
  s.positioning_error_deg_rms = 0.5;
  const SimulationResult r = simulate(rig, s, 11);
  const std::size_t n = r.nominal.poses.size();
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double a = r.reached_q_WB[i].angularDistance(r.nominal.poses[i].q_WB);
    sum_sq += a * a;
  }
  const double rms_deg = std::sqrt(sum_sq / n) / kDeg;
  // θ² is σ²χ²_d with dσ² = rms² (d = 2 joint errors for the gimbal, 3 axes for the free rig):
  // the estimate of rms² has relative sd √(2/d)/√n, so rms has relative sd √(2/d)/(2√n)
  // (3.5 % / 2.9 % for n = 200). 4 sd leaves a false alarm below 1e-4; the controller adds
  // < 1e-8 deg on top.
  const double d = GetParam() == "gimbal" ? 2.0 : 3.0;
  const double rel_sd = std::sqrt(2.0 / d) / (2.0 * std::sqrt(static_cast<double>(n)));
  EXPECT_NEAR(rms_deg, 0.5, 4.0 * rel_sd * 0.5);
  // The nominal is what was asked: unchanged by the table's error.
  ScheduleSpec clean = s;
  clean.positioning_error_deg_rms = 0.0;
  const NominalSchedule asked = plan(rig, clean, 11);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(r.nominal.poses[i].up_B, asked.poses[i].up_B);
    EXPECT_EQ(r.nominal.poses[i].q_WB.coeffs(), asked.poses[i].q_WB.coeffs());
  }
}

// During rotation about the rotation point the truth at a lever arm r is
//   f_B = R_WBᵀ(0,0,g) + α×r + ω×(ω×r)   (body axes, ω and α Bullet's own).
// The truth differences the sensor point's velocity over one step while the formula is
// instantaneous; with W = max(|ω_k|, |ω_k+1|), A = |α_k| and semi-implicit Euler
// (ρ_k+1 = exp(dt[ω_k+1]) ρ_k for the rigid body; q_k+1 = q_k + dt q̇_k+1 for the gimbal's
// joints, whose second-order and axis-motion terms are ≤ 1.5 dt W² |ρ|) the two differ by
//   |Δ| ≤ dt |r| (2 A W + 1.5 W³)  + O(dt²).
// The O(dt²) remainder is < 1e-4 of that here (W ≤ 3 rad/s), covered by a 10 % margin, plus
// 1e-11 m/s² for rounding in the differences.
TEST_P(BothRigs, LeverArmTruthIsRigidBodyKinematics) {
  RigConfig rig = rig_of(GetParam());
  rig.lever_arm_B_m = Vec3(0.05, -0.03, 0.08);
  ScheduleSpec s;
  s.poses = {pose_from_up(Vec3::UnitZ()), pose_from_up(Vec3(1, 1, 1).normalized()),
             pose_from_up(-Vec3::UnitY())};
  s.dwell_s = 1.0;
  s.transition_s = 1.0;
  s.initial_rest_s = 0.2;
  SpinSegment sp;
  sp.after_pose = 1;
  sp.axis_B = GetParam() == "gimbal" ? Vec3(Vec3::UnitX()) : Vec3(Vec3(1, -2, 2) / 3.0);
  sp.rate_radps = 3.0;
  sp.duration_s = 1.0;
  sp.ramp_s = 0.3;
  s.spins = {sp};
  const SimulationResult r = simulate(rig, s, 1);
  const Trajectory& tr = r.truth;
  const double dt = 1e-9 * static_cast<double>(tr.motion.dt_ns);
  const Vec3& rB = rig.lever_arm_B_m;
  double worst_ratio = 0.0, peak_w = 0.0;
  for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
    const Vec3& w = tr.motion.omega_B_radps[k];
    const Vec3& a = tr.motion.alpha_B_radps2[k];
    const Vec3 expect =
        tr.q_WB[k].conjugate() * Vec3(0, 0, rig.gravity_mps2) + a.cross(rB) + w.cross(w.cross(rB));
    const double W = std::max(w.norm(), tr.motion.omega_B_radps[k + 1].norm());
    const double bound = 1.1 * dt * rB.norm() * (2.0 * a.norm() * W + 1.5 * W * W * W) + 1e-11;
    const double diff = (tr.motion.f_B_mps2[k] - expect).norm();
    ASSERT_LE(diff, bound) << "sample " << k << " W " << W;
    worst_ratio = std::max(worst_ratio, diff / bound);
    peak_w = std::max(peak_w, w.norm());
  }
  EXPECT_GT(peak_w, 2.9);  // the spin really ran
  RecordProperty("worst_diff_over_bound", std::to_string(worst_ratio));
}

// Over a steady spin the per-sample O(dt) term above must average out: the step's acceleration
// belongs to the body axes of the middle of the step. Taken in those of its start, the
// centripetal term lags by half a step's turn, a mean tangential error of W³ |r⊥| dt / 2 that
// biased the spin estimators by ~1e-4 m (scenarios/spin_size_effect.yaml). What is left is
// O(dt²) and the controller's ripple, measured at 6e-5 of that lag (1.0 before); the limit 5 %.
TEST_P(BothRigs, SteadySpinTruthHasNoHalfStepLag) {
  RigConfig rig = rig_of(GetParam());
  rig.lever_arm_B_m = Vec3(0.05, -0.03, 0.08);
  ScheduleSpec s;
  s.poses = {pose_from_up(Vec3::UnitZ()), pose_from_up(Vec3(1, 1, 1).normalized()),
             pose_from_up(-Vec3::UnitY())};
  s.dwell_s = 1.0;
  s.transition_s = 1.0;
  s.initial_rest_s = 0.2;
  SpinSegment sp;
  sp.after_pose = 1;
  sp.axis_B = GetParam() == "gimbal" ? Vec3(Vec3::UnitX()) : Vec3(Vec3(1, -2, 2) / 3.0);
  sp.rate_radps = 3.0;
  sp.duration_s = 1.0;
  sp.ramp_s = 0.3;
  s.spins = {sp};
  const SimulationResult r = simulate(rig, s, 1);
  const Trajectory& tr = r.truth;
  const double dt = 1e-9 * static_cast<double>(tr.motion.dt_ns);
  const Vec3& rB = rig.lever_arm_B_m;
  Vec3 sum = Vec3::Zero();
  int n = 0;
  for (std::size_t k = 0; k < tr.size(); ++k) {
    const Vec3& w = tr.motion.omega_B_radps[k];
    const Vec3& a = tr.motion.alpha_B_radps2[k];
    if (std::abs(w.norm() - sp.rate_radps) > 1e-3 || a.norm() > 0.1) continue;
    sum += tr.motion.f_B_mps2[k] -
           (tr.q_WB[k].conjugate() * Vec3(0, 0, rig.gravity_mps2) + a.cross(rB) + w.cross(w.cross(rB)));
    ++n;
  }
  ASSERT_GT(n, 500);  // the steady part really ran (1 s at 1 kHz less the settling of the rate)
  const double W = sp.rate_radps, lag = W * W * W * rB.cross(sp.axis_B.normalized()).norm() * dt / 2;
  EXPECT_LT((sum / n).norm(), 0.05 * lag) << "lag term " << lag << " m/s^2 over " << n << " samples";
  RecordProperty("mean_error_over_lag", std::to_string((sum / n).norm() / lag));
}

TEST_P(BothRigs, SpinTurnsAboutTheRequestedBodyAxis) {
  RigConfig rig = rig_of(GetParam());
  ScheduleSpec s;
  s.poses = {pose_from_up(Vec3(0, 0.6, 0.8)), pose_from_up(Vec3::UnitZ())};
  s.dwell_s = 1.0;
  s.transition_s = 1.0;
  s.initial_rest_s = 0.0;
  SpinSegment sp;
  sp.after_pose = 0;
  sp.axis_B = GetParam() == "gimbal" ? Vec3(-Vec3::UnitX()) : Vec3(Vec3(2, 1, -2) / 3.0);
  sp.rate_radps = 1.5;
  sp.duration_s = 1.0;
  sp.ramp_s = 0.5;
  s.spins = {sp};
  const SimulationResult r = simulate(rig, s, 1);
  // Constant-rate part of the spin: [1.5 s, 2.5 s). Tracking error of the PID at constant rate
  // is small; 1 % of the rate separates a right from a wrong axis or sign by far.
  for (std::size_t k = 1700; k < 2400; ++k)
    ASSERT_LT((r.truth.motion.omega_B_radps[k] - sp.rate_radps * sp.axis_B).norm(), 0.01 * sp.rate_radps)
        << k;
}

TEST(Sim, FreeRigExecutesYawedPoses) {
  RigConfig rig = rig_of("free");
  ScheduleSpec s;
  s.poses = {pose_from_euler_zyx_deg(0, 0, 0), pose_from_euler_zyx_deg(90, 20, -30),
             pose_from_euler_zyx_deg(-150, -45, 10)};
  s.dwell_s = 1.5;
  s.transition_s = 1.0;
  s.initial_rest_s = 0.0;
  const SimulationResult r = simulate(rig, s, 1);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_LT(r.nominal.poses[i].q_WB.angularDistance(pose_attitude(s.poses[i])), 1e-12);
    EXPECT_LT(r.reached_q_WB[i].angularDistance(pose_attitude(s.poses[i])) / kDeg, 1e-3) << i;
  }
}

template <typename T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

bool identical(const SimulationResult& a, const SimulationResult& b) {
  const Trajectory &x = a.truth, &y = b.truth;
  return x.motion.t0_ns == y.motion.t0_ns && x.motion.dt_ns == y.motion.dt_ns &&
         same_bits(x.motion.f_B_mps2, y.motion.f_B_mps2) &&
         same_bits(x.motion.omega_B_radps, y.motion.omega_B_radps) &&
         same_bits(x.motion.alpha_B_radps2, y.motion.alpha_B_radps2) && same_bits(x.q_WB, y.q_WB) &&
         same_bits(x.pose, y.pose) && same_bits(x.is_static, y.is_static) &&
         same_bits(a.reached_q_WB, b.reached_q_WB) && a.physics_steps == b.physics_steps;
}

TEST_P(BothRigs, SimulatingTwiceIsBitIdentical) {
  RigConfig rig = rig_of(GetParam());
  rig.lever_arm_B_m = Vec3(0.02, 0.01, -0.03);
  rig.payload.com_offset_B_m = Vec3(0.0, 0.004, 0.01);
  ScheduleSpec s = short_schedule("random_8");
  s.positioning_error_deg_rms = 0.2;
  const SimulationResult a = simulate(rig, s, 5);
  const SimulationResult b = simulate(rig, s, 5);
  EXPECT_TRUE(identical(a, b));
  const SimulationResult c = simulate(rig, s, 6);  // another seed: other poses and errors
  EXPECT_FALSE(identical(a, c));
}

// Holding a settled body instead of stepping it changes the truth by no more than the hold
// criterion allows: the controller's remaining error (≤ error_tol_rad) is the most the body
// could still have moved, so attitudes agree to that and f_B to g times it.
TEST_P(BothRigs, HoldingMatchesSteppingThrough) {
  RigConfig rig = rig_of(GetParam());
  const ScheduleSpec s = short_schedule("six_position");
  const SimulationResult held = simulate(rig, s, 1);
  rig.settle.skip_settled = false;
  const SimulationResult full = simulate(rig, s, 1);
  // Six 1.5 s dwells, five 1 s moves: about 0.6 s of each dwell is stepped while settling.
  EXPECT_LT(held.physics_steps, full.physics_steps * 7 / 10);
  EXPECT_EQ(full.physics_steps, static_cast<std::int64_t>(full.truth.size()));
  const double tol_rad = 2.0 * rig.settle.error_tol_rad;  // the hold's error + the stepped body's own
  std::size_t compared = 0;
  for (std::size_t k = 0; k < held.truth.size(); ++k) {
    if (!held.truth.is_static[k]) continue;
    ASSERT_LT(held.truth.q_WB[k].angularDistance(full.truth.q_WB[k]), tol_rad) << k;
    ASSERT_LT((held.truth.motion.f_B_mps2[k] - full.truth.motion.f_B_mps2[k]).norm(),
              rig.gravity_mps2 * tol_rad + 1e-9)
        << k;
    ++compared;
  }
  EXPECT_GT(compared, held.truth.size() * 4 / 10);
  for (std::size_t i = 0; i < held.reached_q_WB.size(); ++i)
    EXPECT_LT(held.reached_q_WB[i].angularDistance(full.reached_q_WB[i]), tol_rad);
}

TEST(Sim, GimbalDirectSteppingIsBitIdenticalToTheWorldStep) {
  RigConfig rig;
  rig.lever_arm_B_m = Vec3(0.03, 0.0, 0.02);
  rig.payload.com_offset_B_m = Vec3(0.002, -0.001, 0.01);
  const ScheduleSpec s = short_schedule("six_position");
  EXPECT_TRUE(identical(detail::simulate_with(rig, s, 1, false), detail::simulate_with(rig, s, 1, true)));
}

TEST(Sim, PlanEqualsSimulatedNominal) {
  for (const char* type : {"gimbal", "free"}) {
    const RigConfig rig = rig_of(type);
    ScheduleSpec s = short_schedule("icosahedron_12");
    s.positioning_error_deg_rms = 0.1;
    const NominalSchedule p = plan(rig, s, 3);
    const SimulationResult r = simulate(rig, s, 3);
    ASSERT_EQ(p.poses.size(), r.nominal.poses.size());
    EXPECT_EQ(p.duration_ns, r.nominal.duration_ns);
    EXPECT_EQ(static_cast<std::int64_t>(r.truth.size()) * r.truth.motion.dt_ns, p.duration_ns);
    for (std::size_t i = 0; i < p.poses.size(); ++i) {
      EXPECT_EQ(p.poses[i].dwell_start_ns, r.nominal.poses[i].dwell_start_ns);
      EXPECT_EQ(p.poses[i].dwell_end_ns, r.nominal.poses[i].dwell_end_ns);
      EXPECT_EQ(p.poses[i].q_WB.coeffs(), r.nominal.poses[i].q_WB.coeffs());
    }
  }
}

// Without integral action or gravity feed-forward an off-centre payload sags: the table's
// steady-state error is physical (m g |c| / (J ω²) for the PD loop), not scripted.
TEST(Sim, PayloadImbalanceSagsWithoutIntegralAction) {
  RigConfig rig;
  rig.payload.com_offset_B_m = Vec3(0, 0, 0.02);
  rig.controller.integral = false;
  rig.controller.gravity_feedforward = false;
  ScheduleSpec s;
  s.poses = {pose_from_up(Vec3::UnitZ()), pose_from_up(Vec3::UnitX())};
  s.dwell_s = 2.0;
  s.transition_s = 1.0;
  s.initial_rest_s = 0.0;
  const SimulationResult r = simulate(rig, s, 1);
  // Pose 1 (up_B = +x, pitch −90°): the COM offset lies horizontal, gravity torque m g c about
  // the outer joint; the PD stiffness is J ω² with J = I_yy + m c² + frame I_yy.
  const double w = 2 * units::kPi * rig.controller.bandwidth_hz;
  const double J =
      rig.payload.inertia_kgm2.y() + rig.payload.mass_kg * 0.02 * 0.02 + rig.gimbal_frame.inertia_kgm2.y();
  const double sag = rig.payload.mass_kg * rig.gravity_mps2 * 0.02 / (J * w * w);
  const double err = r.reached_q_WB[1].angularDistance(r.nominal.poses[1].q_WB);
  EXPECT_NEAR(err, sag, 0.02 * sag);  // small-angle: sin(sag) vs sag, 1e-4 relative at 0.4°
  EXPECT_GT(err / kDeg, 0.1);
  // With the default controller the same payload is held within a millidegree.
  rig.controller = ControllerConfig{};
  const SimulationResult ok = simulate(rig, s, 1);
  EXPECT_LT(ok.reached_q_WB[1].angularDistance(ok.nominal.poses[1].q_WB) / kDeg, 1e-3);
}

// Coulomb joint friction (a Bullet joint motor holding zero velocity up to friction·dt): the
// table sticks short of the pose. Sticking holds while the controller torque, about
// J (kp e + ki ∫e), stays below the friction, so the error lies in the proportional stick band
// friction / (J kp) (J the smaller joint inertia) up to the integrator's share at the moment it
// stuck, bounded here by a factor 2. Without friction the same schedule reaches ~1e-9 deg.
TEST(Sim, JointFrictionLeavesAStickBand) {
  RigConfig rig;
  rig.controller.friction_Nm = 0.01;
  const SimulationResult r = simulate(rig, short_schedule("six_position"), 1);
  const double w = 2 * units::kPi * rig.controller.bandwidth_hz;
  const double kp = (2 * rig.controller.damping_ratio + 1) * w * w;
  const double band = rig.controller.friction_Nm / (rig.payload.inertia_kgm2.x() * kp);
  double worst = 0.0;
  for (std::size_t i = 0; i < r.nominal.poses.size(); ++i) {
    const double err = r.reached_q_WB[i].angularDistance(r.nominal.poses[i].q_WB);
    EXPECT_LT(err, 2.0 * band) << i;
    worst = std::max(worst, err);
  }
  EXPECT_GT(worst / kDeg, 1e-4);  // friction is really there
}

}  // namespace

namespace {

// Monte Carlo trials run simulate() on several threads at once: each run owns its world, so
// concurrent runs must give the serial result bit for bit (also run under ThreadSanitizer).
TEST(ParallelSim, ConcurrentRunsMatchSerial) {
  std::vector<std::pair<RigConfig, std::uint64_t>> jobs;
  for (const char* type : {"gimbal", "free"})
    for (std::uint64_t seed : {1u, 2u}) jobs.emplace_back(rig_of(type), seed);
  ScheduleSpec s = short_schedule("random_4");
  s.positioning_error_deg_rms = 0.1;
  std::vector<SimulationResult> serial, parallel(jobs.size());
  for (const auto& [rig, seed] : jobs) serial.push_back(simulate(rig, s, seed));
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < jobs.size(); ++i)
    threads.emplace_back([&, i] { parallel[i] = simulate(jobs[i].first, s, jobs[i].second); });
  for (std::thread& t : threads) t.join();
  for (std::size_t i = 0; i < jobs.size(); ++i) EXPECT_TRUE(identical(serial[i], parallel[i])) << i;
}

}  // namespace

namespace {

// The transition profile shapes the motion: between +x and −x the gimbal turns its outer joint
// by π in T = 1 s. Mid-move |ω| is π/T for the linear profile and (15/8)·π/T for minimum jerk
// (ṡ(½) = 30·(¼)(1 − 1 + ¼) = 15/8). 1 % covers the PID's tracking lag half a second in.
TEST(Sim, TransitionProfiles) {
  for (const char* profile : {"linear", "minimum_jerk"}) {
    RigConfig rig;
    ScheduleSpec s = short_schedule("six_position");
    s.profile = profile;
    const SimulationResult r = simulate(rig, s, 1);
    const std::size_t mid = index_of(r, r.nominal.poses[0].dwell_end_ns) + 1 + 500;
    ASSERT_EQ(r.truth.pose[mid], -1);
    const double expect = std::string(profile) == "linear" ? units::kPi : 15.0 / 8.0 * units::kPi;
    EXPECT_NEAR(r.truth.motion.omega_B_radps[mid].norm(), expect, 0.01 * expect) << profile;
    for (std::size_t i = 0; i < r.nominal.poses.size(); ++i)
      EXPECT_LT(r.reached_q_WB[i].angularDistance(r.nominal.poses[i].q_WB) / kDeg, 1e-3)
          << profile << " " << i;
  }
}

}  // namespace
