#pragma once
// The two Bullet rigs behind one small interface. Private: Bullet types stay in the .cpp files.
#include <memory>

#include "plan.hpp"

namespace accelbench::sim::detail {

/// What the truth needs from Bullet after a step.
struct RigState {
  Mat3 R_WB = Mat3::Identity();
  Vec3 omega_W = Vec3::Zero();  ///< body angular velocity, world axes
  Vec3 v_S_W = Vec3::Zero();    ///< velocity of the sensor point, world axes
};

class RigDriver {
 public:
  virtual ~RigDriver() = default;
  virtual RigState state() const = 0;
  /// Computes the controller torques for the current state and ref, applies them and steps
  /// Bullet once. Returns the tracking error before the step (rad; max over joints for the
  /// gimbal, rotation angle for the free rig).
  virtual double control_and_step(const Reference& ref) = 0;
  /// Freezes the body where it is: all velocities set to zero (the controller state is kept).
  virtual void hold() = 0;
};

/// use_world: always step through btMultiBodyDynamicsWorld::stepSimulation (for the test that
/// the direct multibody stepping is bit-identical to it).
std::unique_ptr<RigDriver> make_gimbal(const RigConfig& rig, const Plan& plan, bool use_world = false);
/// simulate() with the choice of gimbal stepping made explicit.
SimulationResult simulate_with(const RigConfig& rig, const ScheduleSpec& schedule, std::uint64_t seed,
                               bool gimbal_use_world);

std::unique_ptr<RigDriver> make_free(const RigConfig& rig, const Plan& plan);

/// Pool sizes for btDefaultCollisionConfiguration: a rig has at most two colliders and no
/// contacts; the default pools (4096 each) cost megabytes of zeroed memory per fresh world.
inline constexpr int kCollisionPoolSize = 4;

/// Inertia of the payload about the rotation point, body axes: I_c + m(|c|² I − c cᵀ).
inline Mat3 inertia_about_pivot_B(const PayloadConfig& p) {
  const Vec3& c = p.com_offset_B_m;
  return Mat3(p.inertia_kgm2.asDiagonal()) +
         p.mass_kg * (c.squaredNorm() * Mat3::Identity() - c * c.transpose());
}

/// Controller gains per unit inertia. With integral action the closed loop has the poles of
/// (s² + 2ζω s + ω²)(s + ω): kd = (2ζ+1)ω, kp = (2ζ+1)ω², ki = ω³; without, s² + 2ζω s + ω².
struct Gains {
  double kp, kd, ki;
};
inline Gains gains_of(const ControllerConfig& c) {
  const double w = 2.0 * units::kPi * c.bandwidth_hz, z = c.damping_ratio;
  if (c.integral) return {(2 * z + 1) * w * w, (2 * z + 1) * w, w * w * w};
  return {w * w, 2 * z * w, 0.0};
}

}  // namespace accelbench::sim::detail
