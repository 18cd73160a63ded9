#pragma once
// The executable plan: a timeline of segments with the reference each rig's controller tracks.
// Private to sim/ (no Bullet here either: the plan is what plan() returns without simulating).
#include <array>
#include <cstdint>
#include <vector>

#include "accelbench/sim/rig.hpp"
#include "accelbench/sim/schedule.hpp"

namespace accelbench::sim::detail {

enum class RigType { gimbal, free };
enum class SegmentKind { rest, dwell, move, spin };
enum class Profile { minimum_jerk, linear };

using Joints = std::array<double, 2>;  // gimbal: outer (pitch, about world y), inner (roll, body x)

/// What the controller tracks at one step. Gimbal: joint angles; free: attitude (world frame).
struct Reference {
  Joints q{}, qd{}, qdd{};
  Quat q_WB = Quat::Identity();
  Vec3 omega_W = Vec3::Zero();
  Vec3 alpha_W = Vec3::Zero();
};

struct Segment {
  SegmentKind kind = SegmentKind::rest;
  int pose = -1;            ///< dwell: its pose; others -1
  std::int64_t begin = 0;   ///< first step
  std::int64_t end = 0;     ///< one past the last step
  bool stationary = false;  ///< the reference is constant over the segment
  // Endpoints. gimbal: joints j0 -> j1; free: q0 -> q1 (move: shortest rotation).
  Joints j0{}, j1{};
  Quat q0 = Quat::Identity(), q1 = Quat::Identity();
  // Spin: angle φ(t) with profile ramps; gimbal turns joint spin_joint by spin_sign·φ,
  // free turns about spin_axis_B (body axes): q(t) = q0 · exp(axis φ).
  int spin_joint = 0;
  double spin_sign = 1.0;
  Vec3 spin_axis_B = Vec3::UnitZ();
  double spin_rate_radps = 0.0;
  std::int64_t ramp_steps = 0;
};

struct Plan {
  RigType type = RigType::gimbal;
  Profile profile = Profile::minimum_jerk;
  std::int64_t dt_ns = 1'000'000;
  double dt_s = 1e-3;
  std::int64_t steps = 0;  ///< trajectory samples
  NominalSchedule nominal;
  std::vector<Segment> segments;
  Joints home_joints{};            ///< gimbal: joints at step 0
  Quat home_q = Quat::Identity();  ///< free: attitude at step 0

  Reference reference(const Segment& s, std::int64_t step) const;
};

RigType rig_type(const RigConfig& rig);
std::int64_t step_ns(const RigConfig& rig);
Plan make_plan(const RigConfig& rig, const ScheduleSpec& spec, std::uint64_t seed);

/// Profile s(τ) on [0, 1] and its first two derivatives in τ.
struct ProfileValue {
  double s, ds, dds;
};
ProfileValue profile_at(Profile p, double tau);
/// ∫₀^τ s(u) du (the spin-up angle in units of rate × ramp time).
double profile_integral(Profile p, double tau);

}  // namespace accelbench::sim::detail
