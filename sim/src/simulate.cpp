// The executor: steps a fresh Bullet rig through the plan and records the truth.
//
// Truth at sample k (state k, before step k), from Bullet's own states k and k+1:
//   ω_W,k            Bullet's angular velocity
//   α_W,k  = (ω_W,k+1 − ω_W,k) / dt         the angular acceleration Bullet applied in step k
//   a_S,k  = (v_S,k+1 − v_S,k) / dt         the same for the sensor point's velocity
//   f_B,k  = R_WB,kᵀ (−g_W) + R_WB,k+½ᵀ a_S,k,  α_B,k = R_WB,k+½ᵀ α_W,k,  ω_B,k = R_WB,kᵀ ω_W,k
// Semi-implicit Euler makes these differences the accelerations Bullet integrated, not estimates.
// They act over the step, so they go to body axes at its middle (R_WB,k+½ the half-way slerp):
// with R_WB,k instead, a steady spin's centripetal term lags by half a step's turn, a spurious
// tangential ω×(ω×r)·|ω|dt/2 (0.16 % at π rad/s and 1 kHz, a sensor-point shift of ~1e-4 m).
// Gravity is a field, not a step's change: it stays in the axes of the sample's attitude q_WB,k.
// While held (see SettleCriterion) Bullet is not stepped and the sample is the frozen pose:
// ω = α = 0, f_B = R_WBᵀ (0, 0, g) exactly.
#include <cmath>
#include <cstdint>

#if defined(__linux__)
#include <sys/mman.h>
#endif

#include "accelbench/sim/rig.hpp"
#include "plan.hpp"
#include "rigs.hpp"

namespace accelbench::sim {
namespace detail {
namespace {

// The truth arrays are written once, front to back, into fresh memory; with 4 KiB pages the
// page faults cost as much as the physics. Asking for transparent huge pages on the reserved
// buffers (a hint; ignored where unsupported) makes those faults ~500× rarer.
template <typename T>
void advise_huge_pages(std::vector<T>& v) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  const auto begin = reinterpret_cast<std::uintptr_t>(v.data());
  const std::uintptr_t end = begin + v.capacity() * sizeof(T);
  const std::uintptr_t a = (begin + kHuge - 1) & ~(kHuge - 1), b = end & ~(kHuge - 1);
  if (b > a) (void)madvise(reinterpret_cast<void*>(a), b - a, MADV_HUGEPAGE);
#else
  (void)v;
#endif
}

}  // namespace

SimulationResult simulate_with(const RigConfig& rig, const ScheduleSpec& schedule, std::uint64_t seed,
                               bool gimbal_use_world) {
  const Plan plan = make_plan(rig, schedule, seed);
  // A fresh world per run: Bullet is deterministic only from a freshly built world.
  std::unique_ptr<RigDriver> driver =
      plan.type == RigType::gimbal ? make_gimbal(rig, plan, gimbal_use_world) : make_free(rig, plan);

  SimulationResult result;
  result.nominal = plan.nominal;
  Trajectory& tr = result.truth;
  model::MotionSeries& m = tr.motion;
  m.t0_ns = 0;
  m.dt_ns = plan.dt_ns;
  const auto n = static_cast<std::size_t>(plan.steps);
  m.f_B_mps2.reserve(n);
  m.omega_B_radps.reserve(n);
  m.alpha_B_radps2.reserve(n);
  tr.q_WB.reserve(n);
  tr.pose.reserve(n);
  tr.is_static.reserve(n);
  advise_huge_pages(m.f_B_mps2);
  advise_huge_pages(m.omega_B_radps);
  advise_huge_pages(m.alpha_B_radps2);
  advise_huge_pages(tr.q_WB);

  const SettleCriterion& crit = rig.settle;
  const double dt = plan.dt_s;
  const Vec3 minus_g_W(0.0, 0.0, rig.gravity_mps2);
  auto emit = [&](const Quat& q, const Vec3& f_B, const Vec3& w_B, const Vec3& a_B, int pose, bool still) {
    tr.q_WB.push_back(q);
    m.f_B_mps2.push_back(f_B);
    m.omega_B_radps.push_back(w_B);
    m.alpha_B_radps2.push_back(a_B);
    tr.pose.push_back(pose);
    tr.is_static.push_back(still ? 1 : 0);
  };

  RigState cur = driver->state();
  bool held = false;
  Quat q_hold = Quat::Identity();
  Vec3 f_hold = Vec3::Zero();
  int static_run = 0;
  const Segment* prev = nullptr;
  for (const Segment& seg : plan.segments) {
    // A hold survives a boundary only into a stationary segment with the same reference.
    if (held && !(seg.stationary && prev && seg.j1 == prev->j1 && seg.q1.coeffs() == prev->q1.coeffs())) {
      held = false;
      static_run = 0;
    }
    prev = &seg;
    for (std::int64_t k = seg.begin; k < seg.end; ++k) {
      if (held) {  // the rest of the segment at once
        const auto rest = static_cast<std::size_t>(seg.end - k);
        tr.q_WB.insert(tr.q_WB.end(), rest, q_hold);
        m.f_B_mps2.insert(m.f_B_mps2.end(), rest, f_hold);
        m.omega_B_radps.insert(m.omega_B_radps.end(), rest, Vec3::Zero());
        m.alpha_B_radps2.insert(m.alpha_B_radps2.end(), rest, Vec3::Zero());
        tr.pose.insert(tr.pose.end(), rest, seg.pose);
        tr.is_static.insert(tr.is_static.end(), rest, std::uint8_t{1});
        break;
      }
      const Reference ref = plan.reference(seg, k);
      const double err = driver->control_and_step(ref);
      ++result.physics_steps;
      const RigState next = driver->state();
      const Mat3 RT = cur.R_WB.transpose();
      const Mat3 RT_mid = Quat(cur.R_WB).slerp(0.5, Quat(next.R_WB)).toRotationMatrix().transpose();
      const Vec3 alpha_W = (next.omega_W - cur.omega_W) / dt;
      const Vec3 a_S_W = (next.v_S_W - cur.v_S_W) / dt;
      const bool still = seg.stationary && cur.omega_W.norm() <= crit.omega_tol_radps &&
                         alpha_W.norm() <= crit.alpha_tol_radps2 && a_S_W.norm() <= crit.accel_tol_mps2;
      emit(Quat(cur.R_WB).normalized(), RT * minus_g_W + RT_mid * a_S_W, RT * cur.omega_W, RT_mid * alpha_W,
           seg.pose, still);
      static_run = still ? static_run + 1 : 0;
      cur = next;
      // Hold rule: still for confirm_steps, the controller at rest (no integrator drift), and
      // the reference stays put for the next step. Then Bullet need not be stepped.
      if (crit.skip_settled && seg.stationary && k + 1 < seg.end && static_run >= crit.confirm_steps &&
          (!rig.controller.integral || err <= crit.error_tol_rad) &&
          cur.omega_W.norm() <= crit.omega_tol_radps) {
        driver->hold();
        cur = driver->state();
        held = true;
        q_hold = Quat(cur.R_WB).normalized();
        f_hold = cur.R_WB.transpose() * minus_g_W;
      }
    }
  }

  result.reached_q_WB.reserve(plan.nominal.poses.size());
  for (const Segment& seg : plan.segments)
    if (seg.kind == SegmentKind::dwell)
      result.reached_q_WB.push_back(tr.q_WB[static_cast<std::size_t>((seg.begin + seg.end) / 2)]);
  return result;
}

}  // namespace detail

SimulationResult simulate(const RigConfig& rig, const ScheduleSpec& schedule, std::uint64_t seed) {
  return detail::simulate_with(rig, schedule, seed, false);
}

}  // namespace accelbench::sim
