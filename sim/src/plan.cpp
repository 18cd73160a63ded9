// From a ScheduleSpec to the executable plan: validation, headings, joint branches, positioning
// error, timeline. Everything here is done before any Bullet object exists.
#include "plan.hpp"

#include <cmath>
#include <string>

#include "accelbench/model/rng.hpp"
#include "text.hpp"

namespace accelbench::sim {
namespace detail {
namespace {

constexpr double kPi = units::kPi;
constexpr double kTwoPi = 2.0 * units::kPi;
// A requested yaw counts as 0 or 180° for the gimbal within this (rad).
constexpr double kYawTolerance = 1e-9;
// A spin axis counts as parallel to a gimbal axis when |cos| ≥ 1 − this.
constexpr double kAxisTolerance = 1e-9;

double wrap_pi(double a) { return a - kTwoPi * std::floor((a + kPi) / kTwoPi); }

bool positive_finite(double x) { return std::isfinite(x) && x > 0.0; }

void require_positive(double x, const std::string& field, const char* unit) {
  if (!positive_finite(x))
    throw Error(field + ": " + num(x) + " " + unit + ", expected a positive finite value");
}

std::int64_t duration_steps(double s, std::int64_t dt_ns, const std::string& field) {
  const double steps = s * 1e9 / static_cast<double>(dt_ns);
  const auto n = static_cast<std::int64_t>(std::llround(steps));
  if (n < 1)
    throw Error(field + ": " + num(s) + " s is shorter than one physics step (" + std::to_string(dt_ns) +
                " ns)");
  return n;
}

Quat joints_attitude(const Joints& j) {
  return Quat(Eigen::AngleAxisd(j[0], Vec3::UnitY()) * Eigen::AngleAxisd(j[1], Vec3::UnitX()));
}

// The two joint solutions for up_B: canonical (pitch, roll), pitch ∈ [−90°, 90°], and the
// flipped (180° − pitch, roll + 180°), which gives the same up_B with the heading turned by 180°.
std::array<Joints, 2> joint_solutions(const Vec3& u) {
  const double pitch = std::atan2(-u.x(), std::hypot(u.y(), u.z()));
  const double roll = std::atan2(u.y(), u.z());
  return {Joints{pitch, roll}, Joints{kPi - pitch, roll + kPi}};
}

// Each joint moved by a multiple of 2π to lie nearest the previous angle (joints are unbounded).
Joints unwrap_near(Joints j, const Joints& prev) {
  for (int i = 0; i < 2; ++i) j[i] += kTwoPi * std::round((prev[i] - j[i]) / kTwoPi);
  return j;
}

double travel(const Joints& a, const Joints& b) {
  return std::max(std::abs(a[0] - b[0]), std::abs(a[1] - b[1]));
}

// Gravity torque to hold the payload at attitude R (world), per gimbal joint and in total.
struct HoldTorque {
  double outer, inner, total;
};
HoldTorque hold_torque(const RigConfig& rig, const Mat3& R_WB) {
  const Vec3 c_W = R_WB * rig.payload.com_offset_B_m;
  const Vec3 tau_W = c_W.cross(Vec3(0, 0, rig.payload.mass_kg * rig.gravity_mps2));
  return {std::abs(tau_W.dot(Vec3::UnitY())), std::abs(tau_W.dot(R_WB * Vec3::UnitX())), tau_W.norm()};
}

void check_reachable(const RigConfig& rig, RigType type, const Mat3& R_WB, std::size_t pose) {
  const HoldTorque h = hold_torque(rig, R_WB);
  const double limit = rig.controller.torque_limit_Nm;
  const double friction = rig.controller.friction_Nm;
  auto fail = [&](const char* where, double need) {
    throw Error("schedule pose " + std::to_string(pose) + ": unreachable for the " + rig.type +
                " rig: holding it needs " + num(need) + " N·m" + where +
                " (payload gravity torque + joint friction), more than " +
                "rig.controller.torque_limit_Nm = " + num(limit));
  };
  if (type == RigType::gimbal) {
    if (h.outer + friction >= limit) fail(" at the outer joint", h.outer + friction);
    if (h.inner + friction >= limit) fail(" at the inner joint", h.inner + friction);
  } else if (h.total + friction >= limit) {
    fail("", h.total + friction);
  }
}

void validate_schedule(const ScheduleSpec& s) {
  require_positive(s.dwell_s, "schedule.dwell_s", "s");
  require_positive(s.transition_s, "schedule.transition_s", "s");
  if (!(std::isfinite(s.initial_rest_s) && s.initial_rest_s >= 0.0))
    throw Error("schedule.initial_rest_s: " + num(s.initial_rest_s) + " s, expected a finite value >= 0");
  if (s.profile != "minimum_jerk" && s.profile != "linear")
    throw Error("schedule.profile: '" + s.profile + "', expected minimum_jerk or linear");
  if (!(std::isfinite(s.positioning_error_deg_rms) && s.positioning_error_deg_rms >= 0.0 &&
        s.positioning_error_deg_rms <= 10.0))
    throw Error("schedule.positioning_error_deg_rms: " + num(s.positioning_error_deg_rms) +
                " deg, expected a value in [0, 10] (a small per-pose table error)");
}

void validate_spins(const ScheduleSpec& s, std::size_t n_poses) {
  for (std::size_t k = 0; k < s.spins.size(); ++k) {
    const SpinSegment& sp = s.spins[k];
    const std::string at = "schedule.spins[" + std::to_string(k) + "]";
    if (sp.after_pose >= n_poses)
      throw Error(at + ".after_pose: " + std::to_string(sp.after_pose) + ", expected a pose index below " +
                  std::to_string(n_poses));
    if (!sp.axis_B.allFinite() || std::abs(sp.axis_B.norm() - 1.0) > kUnitTolerance)
      throw Error(at + ".axis_B: " + str(sp.axis_B) + " has norm " + num(sp.axis_B.norm()) +
                  ", expected a unit vector (|norm - 1| <= 1e-6)");
    if (!std::isfinite(sp.rate_radps) || sp.rate_radps == 0.0)
      throw Error(at + ".rate_radps: " + num(sp.rate_radps) + ", expected a finite non-zero rate");
    require_positive(sp.duration_s, at + ".duration_s", "s");
    require_positive(sp.ramp_s, at + ".ramp_s", "s");
  }
}

}  // namespace

RigType rig_type(const RigConfig& rig) {
  if (rig.type == "gimbal") return RigType::gimbal;
  if (rig.type == "free") return RigType::free;
  throw Error("rig.type: '" + rig.type + "', expected gimbal or free");
}

std::int64_t step_ns(const RigConfig& rig) {
  require_positive(rig.physics_rate_hz, "rig.physics_rate_hz", "Hz");
  const double ns = 1e9 / rig.physics_rate_hz;
  const double rounded = std::round(ns);
  if (rounded < 1.0 || std::abs(ns - rounded) > 1e-6)
    throw Error("rig.physics_rate_hz: " + num(rig.physics_rate_hz) + " Hz gives a step of " + num(ns) +
                " ns, expected an integer number of nanoseconds per step (e.g. 1000, 500, 2000 Hz)");
  return static_cast<std::int64_t>(rounded);
}

ProfileValue profile_at(Profile p, double t) {
  if (p == Profile::linear) return {t, 1.0, 0.0};
  const double t2 = t * t, t3 = t2 * t;
  return {t3 * (10.0 - 15.0 * t + 6.0 * t2), 30.0 * t2 * (1.0 - 2.0 * t + t2),
          60.0 * t * (1.0 - 3.0 * t + 2.0 * t2)};
}

double profile_integral(Profile p, double t) {
  if (p == Profile::linear) return 0.5 * t * t;
  const double t4 = t * t * t * t;
  return t4 * (2.5 - 3.0 * t + t * t);
}

Reference Plan::reference(const Segment& s, std::int64_t step) const {
  Reference r;
  if (s.kind == SegmentKind::rest || s.kind == SegmentKind::dwell || s.stationary) {
    r.q = s.j1;
    r.q_WB = s.q1;
    return r;
  }
  if (s.kind == SegmentKind::move) {
    const double T = static_cast<double>(s.end - s.begin) * dt_s;
    const double tau = static_cast<double>(step - s.begin) / static_cast<double>(s.end - s.begin);
    const ProfileValue pv = profile_at(profile, tau);
    for (int i = 0; i < 2; ++i) {
      const double d = s.j1[i] - s.j0[i];
      r.q[i] = s.j0[i] + d * pv.s;
      r.qd[i] = d * pv.ds / T;
      r.qdd[i] = d * pv.dds / (T * T);
    }
    if (type == RigType::gimbal) return r;
    // Free rig: rotation q1 q0⁻¹ = exp(n θ) about a fixed world axis n, travelled as θ s(τ).
    const Eigen::AngleAxisd aa((s.q1 * s.q0.conjugate()).normalized());
    double theta = aa.angle();
    Vec3 n = aa.axis();
    if (theta > kPi) {  // shortest way
      theta = kTwoPi - theta;
      n = -n;
    }
    r.q_WB = (Quat(Eigen::AngleAxisd(theta * pv.s, n)) * s.q0).normalized();
    r.omega_W = n * (theta * pv.ds / T);
    r.alpha_W = n * (theta * pv.dds / (T * T));
    return r;
  }
  // Spin: rate ramps up over ramp_steps (profile), holds, ramps down.
  const double Tr = static_cast<double>(s.ramp_steps) * dt_s;
  const double Tc = static_cast<double>(s.end - s.begin - 2 * s.ramp_steps) * dt_s;
  const double t = static_cast<double>(step - s.begin) * dt_s;
  const double w = s.spin_rate_radps;
  double phi, dphi, ddphi;
  if (t < Tr) {
    const double tau = t / Tr;
    const ProfileValue pv = profile_at(profile, tau);
    phi = w * Tr * profile_integral(profile, tau);
    dphi = w * pv.s;
    ddphi = w * pv.ds / Tr;
  } else if (t < Tr + Tc) {
    phi = w * (0.5 * Tr + (t - Tr));
    dphi = w;
    ddphi = 0.0;
  } else {
    const double u = t - Tr - Tc;
    const double tau = u / Tr;
    const ProfileValue pv = profile_at(profile, tau);
    phi = w * (0.5 * Tr + Tc + u - Tr * profile_integral(profile, tau));
    dphi = w * (1.0 - pv.s);
    ddphi = -w * pv.ds / Tr;
  }
  r.q = s.j0;
  r.q[s.spin_joint] += s.spin_sign * phi;
  r.qd[s.spin_joint] = s.spin_sign * dphi;
  r.qdd[s.spin_joint] = s.spin_sign * ddphi;
  if (type == RigType::gimbal) return r;
  const Vec3 axis_W = s.q0 * s.spin_axis_B;
  r.q_WB = (s.q0 * Quat(Eigen::AngleAxisd(phi, s.spin_axis_B))).normalized();
  r.omega_W = axis_W * dphi;
  r.alpha_W = axis_W * ddphi;
  return r;
}

Plan make_plan(const RigConfig& rig, const ScheduleSpec& spec, std::uint64_t seed) {
  Plan plan;
  plan.type = rig_type(rig);
  validate(rig);
  plan.dt_ns = step_ns(rig);
  plan.dt_s = static_cast<double>(plan.dt_ns) * 1e-9;
  validate_schedule(spec);
  plan.profile = spec.profile == "linear" ? Profile::linear : Profile::minimum_jerk;
  const std::vector<PoseSpec> poses = expand_poses(spec, seed);
  validate_spins(spec, poses.size());

  const std::int64_t rest_steps =
      spec.initial_rest_s > 0.0 ? duration_steps(spec.initial_rest_s, plan.dt_ns, "schedule.initial_rest_s")
                                : 0;
  const std::int64_t move_steps = duration_steps(spec.transition_s, plan.dt_ns, "schedule.transition_s");

  // Per-pose table error: a small rotation with E|δ|² = rms². The gimbal errs in its two joint
  // angles (σ = rms/√2 each), the free rig about any axis (σ = rms/√3 per component).
  model::RandomStream err_rng(seed, 0, "sim.positioning_error");
  const double err_rms_rad = spec.positioning_error_deg_rms * units::kDegToRad;

  Joints nom_j{0.0, 0.0};  // nominal chain (headings, branches)
  Quat nom_q = Quat::Identity();
  Joints cur_j{0.0, 0.0};  // where the reference currently is
  Quat cur_q = Quat::Identity();
  std::int64_t t = 0;

  auto push = [&](Segment s) {
    plan.segments.push_back(s);
    t = s.end;
  };

  for (std::size_t i = 0; i < poses.size(); ++i) {
    const PoseSpec& p = poses[i];
    const std::string at = "schedule pose " + std::to_string(i);
    Joints tgt_j{};
    Quat tgt_q;
    if (plan.type == RigType::gimbal) {
      const std::array<Joints, 2> sol = joint_solutions(p.up_B);
      std::vector<Joints> cand;
      if (p.yaw_rad) {
        if (std::abs(wrap_pi(*p.yaw_rad)) <= kYawTolerance)
          cand.push_back(sol[0]);
        else if (std::abs(wrap_pi(*p.yaw_rad - kPi)) <= kYawTolerance)
          cand.push_back(sol[1]);
        else
          throw Error(
              "schedule.poses[" + std::to_string(i) + "].yaw_rad: " + num(*p.yaw_rad) +
              " rad is not reachable by the gimbal rig (outer axis world y, inner axis body x: yaw 0 or "
              "180 deg only); use rig type free");
      } else {
        cand = {sol[0], sol[1]};
      }
      Joints best = unwrap_near(cand[0], nom_j);
      for (std::size_t c = 1; c < cand.size(); ++c) {
        const Joints j = unwrap_near(cand[c], nom_j);
        if (travel(j, nom_j) < travel(best, nom_j)) best = j;
      }
      nom_j = best;
      nom_q = joints_attitude(nom_j);
      tgt_j = nom_j;
      if (err_rms_rad > 0.0) {
        const double sigma = err_rms_rad / std::sqrt(2.0);
        tgt_j[0] += sigma * err_rng.normal();
        tgt_j[1] += sigma * err_rng.normal();
      }
      tgt_q = joints_attitude(tgt_j);
    } else {
      if (p.yaw_rad) {
        nom_q = pose_attitude(p);
      } else {
        // Heading not given: the smallest rotation from the previous attitude that tilts to up_B.
        const Vec3 u_prev = up_of(nom_q);
        nom_q = (nom_q * Quat::FromTwoVectors(p.up_B, u_prev)).normalized();
      }
      tgt_q = nom_q;
      if (err_rms_rad > 0.0) {
        const double sigma = err_rms_rad / std::sqrt(3.0);
        Vec3 d;
        d.x() = sigma * err_rng.normal();
        d.y() = sigma * err_rng.normal();
        d.z() = sigma * err_rng.normal();
        tgt_q =
            (Quat(Eigen::AngleAxisd(d.norm(), d.norm() > 0 ? Vec3(d.normalized()) : Vec3::UnitZ())) * nom_q)
                .normalized();
      }
    }
    check_reachable(rig, plan.type, tgt_q.toRotationMatrix(), i);

    if (i == 0) {
      // The body starts at the first pose (as a sensor put down on the table), resting first.
      plan.home_joints = tgt_j;
      plan.home_q = tgt_q;
      cur_j = tgt_j;
      cur_q = tgt_q;
      if (rest_steps > 0) {
        Segment s;
        s.kind = SegmentKind::rest;
        s.begin = t;
        s.end = t + rest_steps;
        s.stationary = true;
        s.j0 = s.j1 = tgt_j;
        s.q0 = s.q1 = tgt_q;
        push(s);
      }
    } else {
      Segment s;
      s.kind = SegmentKind::move;
      s.begin = t;
      s.end = t + move_steps;
      s.j0 = cur_j;
      s.j1 = tgt_j;
      s.q0 = cur_q;
      s.q1 = tgt_q;
      s.stationary = plan.type == RigType::gimbal ? (cur_j == tgt_j) : (cur_q.coeffs() == tgt_q.coeffs());
      push(s);
      cur_j = tgt_j;
      cur_q = tgt_q;
    }

    const std::int64_t dwell_steps = duration_steps(
        p.dwell_s.value_or(spec.dwell_s), plan.dt_ns,
        p.dwell_s ? "schedule.poses[" + std::to_string(i) + "].dwell_s" : std::string("schedule.dwell_s"));
    Segment d;
    d.kind = SegmentKind::dwell;
    d.pose = static_cast<int>(i);
    d.begin = t;
    d.end = t + dwell_steps;
    d.stationary = true;
    d.j0 = d.j1 = cur_j;
    d.q0 = d.q1 = cur_q;
    NominalPose np;
    np.up_B = p.up_B;
    np.q_WB = nom_q;
    np.dwell_start_ns = d.begin * plan.dt_ns;
    np.dwell_end_ns = (d.end - 1) * plan.dt_ns;
    plan.nominal.poses.push_back(np);
    push(d);

    for (std::size_t k = 0; k < spec.spins.size(); ++k) {
      const SpinSegment& sp = spec.spins[k];
      if (sp.after_pose != i) continue;
      const std::string sat = "schedule.spins[" + std::to_string(k) + "]";
      Segment s;
      s.kind = SegmentKind::spin;
      s.ramp_steps = duration_steps(sp.ramp_s, plan.dt_ns, sat + ".ramp_s");
      const std::int64_t hold = duration_steps(sp.duration_s, plan.dt_ns, sat + ".duration_s");
      s.begin = t;
      s.end = t + 2 * s.ramp_steps + hold;
      s.spin_axis_B = sp.axis_B.normalized();
      s.spin_rate_radps = sp.rate_radps;
      const double total = sp.rate_radps * static_cast<double>(s.ramp_steps + hold) * plan.dt_s;
      s.j0 = cur_j;
      s.q0 = cur_q;
      if (plan.type == RigType::gimbal) {
        const Mat3 R = nom_q.toRotationMatrix();
        const Vec3 inner_B = Vec3::UnitX();
        const Vec3 outer_B = R.transpose() * Vec3::UnitY();
        const double ci = s.spin_axis_B.dot(inner_B), co = s.spin_axis_B.dot(outer_B);
        if (std::abs(ci) >= 1.0 - kAxisTolerance) {
          s.spin_joint = 1;
          s.spin_sign = ci > 0 ? 1.0 : -1.0;
        } else if (std::abs(co) >= 1.0 - kAxisTolerance) {
          s.spin_joint = 0;
          s.spin_sign = co > 0 ? 1.0 : -1.0;
        } else {
          throw Error(sat + ".axis_B: " + str(s.spin_axis_B) + " is not reachable by the gimbal at pose " +
                      std::to_string(i) + ": it spins about body x (inner axis) or " + str(outer_B) +
                      " (outer axis at that pose); use rig type free");
        }
        s.j1 = s.j0;
        s.j1[s.spin_joint] += s.spin_sign * total;
        nom_j[s.spin_joint] += s.spin_sign * total;
        nom_q = joints_attitude(nom_j);
        s.q1 = joints_attitude(s.j1);
      } else {
        const Quat turn(Eigen::AngleAxisd(total, s.spin_axis_B));
        s.q1 = (s.q0 * turn).normalized();
        nom_q = (nom_q * turn).normalized();
      }
      push(s);
      cur_j = s.j1;
      cur_q = s.q1;
    }
  }
  // The truth is ~110 bytes per sample: refuse what would not fit rather than die allocating.
  constexpr std::int64_t kMaxSamples = 100'000'000;
  if (t > kMaxSamples)
    throw Error("schedule: " + std::to_string(poses.size()) + " poses last " +
                num(static_cast<double>(t) * plan.dt_s) + " s, " + std::to_string(t) +
                " samples at rig.physics_rate_hz = " + num(rig.physics_rate_hz) + ", more than " +
                std::to_string(kMaxSamples) + "; shorten the dwells or transitions or use fewer poses");
  plan.steps = t;
  plan.nominal.duration_ns = t * plan.dt_ns;
  plan.nominal.dt_ns = plan.dt_ns;
  return plan;
}

}  // namespace detail

void validate(const RigConfig& rig) {
  using detail::num;
  detail::rig_type(rig);
  detail::step_ns(rig);
  auto positive = [](double x, const std::string& field, const char* unit) {
    if (!(std::isfinite(x) && x > 0.0))
      throw Error(field + ": " + num(x) + " " + unit + ", expected a positive finite value");
  };
  const ControllerConfig& c = rig.controller;
  positive(c.bandwidth_hz, "rig.controller.bandwidth_hz", "Hz");
  positive(c.damping_ratio, "rig.controller.damping_ratio", "");
  positive(c.torque_limit_Nm, "rig.controller.torque_limit_Nm", "N·m");
  if (!(std::isfinite(c.friction_Nm) && c.friction_Nm >= 0.0))
    throw Error("rig.controller.friction_Nm: " + num(c.friction_Nm) + " N·m, expected a finite value >= 0");
  // The discrete loop (explicit control, semi-implicit Euler) needs ω_n·dt well below 1.
  if (2.0 * units::kPi * c.bandwidth_hz * (2.0 * c.damping_ratio + 1.0) / rig.physics_rate_hz > 0.5)
    throw Error("rig.controller.bandwidth_hz: " + num(c.bandwidth_hz) +
                " Hz is too high for rig.physics_rate_hz = " + num(rig.physics_rate_hz) +
                " Hz (expected 2π·bandwidth·(2·damping + 1) <= 0.5·rate)");
  auto body = [&](const PayloadConfig& p, const std::string& at) {
    positive(p.mass_kg, at + ".mass_kg", "kg");
    const Vec3& I = p.inertia_kgm2;
    for (int i = 0; i < 3; ++i) positive(I[i], at + ".inertia_kgm2[" + std::to_string(i) + "]", "kg·m²");
    for (int i = 0; i < 3; ++i)
      if (I[i] > I[(i + 1) % 3] + I[(i + 2) % 3])
        throw Error(at + ".inertia_kgm2: " + detail::str(I) +
                    " violates the triangle inequality of principal moments (no rigid body has it)");
    if (!p.com_offset_B_m.allFinite()) throw Error(at + ".com_offset_B_m: not finite");
  };
  body(rig.payload, "rig.payload");
  body(rig.gimbal_frame, "rig.gimbal_frame");
  if (!rig.lever_arm_B_m.allFinite()) throw Error("rig.lever_arm_B_m: not finite");
  positive(rig.gravity_mps2, "rig.gravity_mps2", "m/s²");
  const SettleCriterion& s = rig.settle;
  positive(s.omega_tol_radps, "rig.settle.omega_tol_radps", "rad/s");
  positive(s.alpha_tol_radps2, "rig.settle.alpha_tol_radps2", "rad/s²");
  positive(s.accel_tol_mps2, "rig.settle.accel_tol_mps2", "m/s²");
  positive(s.error_tol_rad, "rig.settle.error_tol_rad", "rad");
  if (s.confirm_steps < 1)
    throw Error("rig.settle.confirm_steps: " + std::to_string(s.confirm_steps) + ", expected >= 1");
}

NominalSchedule plan(const RigConfig& rig, const ScheduleSpec& schedule, std::uint64_t seed) {
  return detail::make_plan(rig, schedule, seed).nominal;
}

}  // namespace accelbench::sim
