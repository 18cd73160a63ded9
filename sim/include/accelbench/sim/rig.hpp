#pragma once
// Rigs that carry the sensor, and the truth they record. No Bullet type leaks from here.
#include <cstdint>
#include <string>
#include <vector>

#include "accelbench/model/readings.hpp"
#include "accelbench/sim/schedule.hpp"

namespace accelbench::sim {

struct ControllerConfig {
  double bandwidth_hz = 5.0;  ///< closed-loop natural frequency of each joint
  double damping_ratio = 1.0;
  double torque_limit_Nm = 50.0;
  double friction_Nm = 0.0;  ///< Coulomb joint friction
  bool integral = true;      ///< integral action (removes steady-state pose error)
  bool gravity_feedforward = true;
};

struct PayloadConfig {
  double mass_kg = 1.0;
  Vec3 inertia_kgm2 = Vec3(0.01, 0.01, 0.01);  ///< principal moments, body axes
  Vec3 com_offset_B_m = Vec3::Zero();          ///< centre of mass from the rotation point
};

/// When the truth calls the body static, and when the simulator may stop stepping Bullet.
///
///   static  ⇔ the reference is stationary (initial rest, dwell, or a zero-length move)
///             ∧ |ω| ≤ omega_tol ∧ |α| ≤ alpha_tol ∧ |a_S| ≤ accel_tol
///   (a_S: acceleration of the sensor point, so a static sensor reads gravity to accel_tol)
///   hold    ⇔ static for confirm_steps consecutive steps ∧ (no integral action or the
///             tracking error ≤ error_tol_rad, i.e. the controller state has stopped changing)
/// While held, Bullet is not stepped: the state is frozen (velocities zeroed) and the exact
/// static truth sample is emitted until the reference moves again.
struct SettleCriterion {
  double omega_tol_radps = 1e-9;
  double alpha_tol_radps2 = 1e-7;
  double accel_tol_mps2 = 1e-9;
  double error_tol_rad = 1e-8;
  int confirm_steps = 10;
  bool skip_settled = true;  ///< false: step Bullet through every dwell (for verification)
};

struct RigConfig {
  std::string type = "gimbal";  ///< "gimbal" (two-axis table, btMultiBody) or "free" (ball joint)
  double physics_rate_hz = 1000.0;
  ControllerConfig controller;
  PayloadConfig payload;
  Vec3 lever_arm_B_m = Vec3::Zero();  ///< sensor point from the rotation point, body axes
  double gravity_mps2 = units::kStandardGravity_mps2;
  /// gimbal: the outer ring (turns about world y, centre of mass on the axes; offset ignored).
  PayloadConfig gimbal_frame{0.5, Vec3(0.005, 0.005, 0.005), Vec3::Zero()};
  SettleCriterion settle;
};

/// Truth at the physics rate. motion.f_B_mps2 is the specific force at the sensor point.
struct Trajectory {
  model::MotionSeries motion;
  std::vector<Quat> q_WB;
  std::vector<int> pose;                ///< schedule index in dwell, -1 while moving
  std::vector<std::uint8_t> is_static;  ///< from the truth: settled and still
  std::size_t size() const { return q_WB.size(); }
};

struct SimulationResult {
  Trajectory truth;
  NominalSchedule nominal;         ///< what was asked for (nominal poses, dwell windows)
  std::vector<Quat> reached_q_WB;  ///< attitude actually reached per pose (mid-dwell)
  std::int64_t physics_steps = 0;  ///< Bullet steps actually taken (the rest were held)
};

/// Builds a fresh Bullet world and runs the schedule. Throws Error for an unexecutable schedule.
/// Pure: the same (rig, schedule, seed) gives a bit-identical result, on any thread.
SimulationResult simulate(const RigConfig& rig, const ScheduleSpec& schedule, std::uint64_t seed);

/// The nominal schedule alone (no Bullet): pose directions, intended attitudes and dwell windows
/// exactly as simulate() would return them. Validates like simulate().
NominalSchedule plan(const RigConfig& rig, const ScheduleSpec& schedule, std::uint64_t seed);

/// Checks a rig configuration (throws Error naming the field).
void validate(const RigConfig& rig);

}  // namespace accelbench::sim
