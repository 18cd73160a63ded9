#pragma once
// Pose schedules: what the table is asked to do (nominal), kept apart from what it did (truth).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/model/types.hpp"

namespace accelbench::sim {

/// One requested pose. up_B is the gravity-reaction direction in body axes (what a perfect
/// sensor reads divided by g: f_B = g up_B at rest), a unit vector.
///
/// Attitude convention (both rigs): a pose's attitude is R_WB = Rz(yaw) · Ry(pitch) · Rx(roll),
/// the intrinsic z-y'-x'' (yaw-pitch-roll) sequence, with (pitch, roll) the tilt that makes
/// R_WBᵀ e_z = up_B: pitch = atan2(−u_x, √(u_y² + u_z²)) ∈ [−90°, 90°], roll = atan2(u_y, u_z).
/// yaw_rad is that yaw; when absent the rig picks the heading (see docs/sim.md).
struct PoseSpec {
  Vec3 up_B = Vec3::UnitZ();
  std::optional<double> yaw_rad;  ///< extra rotation about world up (free rig only)
  std::optional<double> dwell_s;  ///< this pose's dwell; absent: ScheduleSpec::dwell_s
};

/// A constant-rate rotation segment inserted after a pose's dwell.
struct SpinSegment {
  std::size_t after_pose = 0;   ///< index of the pose it follows
  Vec3 axis_B = Vec3::UnitZ();  ///< rotation axis in body axes (unit)
  double rate_radps = 0.0;
  double duration_s = 0.0;  ///< time at the constant rate
  double ramp_s = 0.5;      ///< spin-up and spin-down time each (rate follows the profile)
};

struct ScheduleSpec {
  /// Preset name (flip_1d, planar_4, six_position, dodecahedron_20, icosahedron_12,
  /// tumble_N, fibonacci_N, random_N) or empty for the explicit list in poses.
  std::string preset;
  std::vector<PoseSpec> poses;
  double dwell_s = 5.0;
  double transition_s = 2.0;
  std::string profile = "minimum_jerk";  ///< or "linear"
  double initial_rest_s = 2.0;
  std::vector<SpinSegment> spins;
  double positioning_error_deg_rms = 0.0;  ///< per-pose table error, seeded
  Vec3 tumble_axis_B = Vec3::UnitY();      ///< tumble_N: rotation axis in the body
};

/// A pose of the executed plan, in the form known-pose calibrators consume.
struct NominalPose {
  Vec3 up_B = Vec3::UnitZ();        ///< intended gravity-reaction direction, body axes (unit)
  Quat q_WB = Quat::Identity();     ///< intended attitude
  std::int64_t dwell_start_ns = 0;  ///< the dwell window, trajectory time
  std::int64_t dwell_end_ns = 0;
};

/// dwell_start_ns / dwell_end_ns are the timestamps of the first and the last trajectory sample
/// of the dwell (both inclusive, like calib::StaticInterval).
struct NominalSchedule {
  std::vector<NominalPose> poses;
  std::int64_t duration_ns = 0;
  std::int64_t dt_ns = 1'000'000;  ///< physics step the windows are aligned to
};

/// Expands a preset or explicit list into unit directions (throws Error naming pose and field).
/// Explicit directions must be unit within kUnitTolerance; they are returned normalised.
std::vector<PoseSpec> expand_poses(const ScheduleSpec& spec, std::uint64_t seed);

/// |‖up_B‖ − 1| allowed for a given direction (rounded table values pass, typos do not).
inline constexpr double kUnitTolerance = 1e-6;

/// The preset names expand_poses accepts; "_N" presets take any N ≥ 2 (random_N: N ≥ 1).
std::vector<std::string> preset_names();

// Helpers for explicit lists (the scenario loader converts its units and calls these).
/// A pose given by its gravity-reaction direction in body axes (not validated here).
PoseSpec pose_from_up(const Vec3& up_B);
/// A pose given by intrinsic ZYX (yaw-pitch-roll) Euler angles of R_WB, degrees:
/// R_WB = Rz(yaw) · Ry(pitch) · Rx(roll). The yaw is kept (the gimbal accepts only 0 or 180°).
PoseSpec pose_from_euler_zyx_deg(double yaw_deg, double pitch_deg, double roll_deg);
/// A pose given by the attitude q_WB (any sign, normalised here).
PoseSpec pose_from_quaternion(const Quat& q_WB);

/// The tilt attitude Ry(pitch) · Rx(roll) with R_WBᵀ e_z = up_B (up_B unit).
Quat tilt_attitude(const Vec3& up_B);
/// The attitude of a pose: Rz(yaw) · tilt_attitude(up_B) (yaw 0 when absent).
Quat pose_attitude(const PoseSpec& pose);
/// Gravity-reaction direction in body axes of an attitude: R_WBᵀ e_z.
Vec3 up_of(const Quat& q_WB);

}  // namespace accelbench::sim
