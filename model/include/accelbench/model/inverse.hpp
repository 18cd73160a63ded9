#pragma once
// The inverse: corrected specific force from readings and a calibration, and the tilt it implies.
//
//   linear      f̂ = M⁻¹ (y − b)
//   full model  f̂ solves deterministic_output(d, f̂, ω, α, θ) = y (accelerometer.hpp), by Newton
//               steps f ← f − J⁻¹ (g(f) − y) from the linear solution, J = ∂g/∂f analytic:
//               J = diag(∂y_i/∂x_i) · (∂x/∂u) · T C_SB,
//               ∂y_i/∂x_i = K1_i (1 + δK1_i sgn u_i + TSF_i (θ−θ0)),
//               ∂x_i/∂u_i = 1 + 2 K2_i u_i + 3 K3_i u_i² + Kip_i u_p + Kio_i u_o,
//               ∂x_i/∂u_p = Kip_i u_i,  ∂x_i/∂u_o = Kio_i u_i.
//
// Tilt convention. Body axes, world z up; R_WB = Rz(yaw) Ry(pitch) Rx(roll) (aerospace
// Z-Y-X Euler angles). A sensor at rest measures f_B = R_WBᵀ (0, 0, +g) =
// g (−sin pitch, sin roll cos pitch, cos roll cos pitch), so with the "up" direction
// ĝ_B = f̂ / ‖f̂‖:
//   roll  = atan2(ĝ_y, ĝ_z)                  (−π, π]
//   pitch = atan2(−ĝ_x, √(ĝ_y² + ĝ_z²))      [−π/2, π/2]
// Tilt error between two estimates of "up": the angle between them, atan2(‖a×b‖, a·b).
#include <vector>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/model/readings.hpp"

namespace accelbench::model {

/// f̂ = M⁻¹ (y − b) for each reading.
std::vector<Vec3> corrected_specific_force(const LinearCalibration& c, const std::vector<Vec3>& y_mps2);

/// Inverse of the full deterministic part (stage 1 of the forward model).
class InverseModel {
 public:
  explicit InverseModel(const Deterministic& d, int max_newton_steps = 20);

  /// f̂ with g(f̂) = y at temperature θ (and ω, α for the size effect). Throws Error if Newton
  /// does not converge (a reading outside the range where the nonlinear model is invertible).
  Vec3 specific_force(const Vec3& y_mps2, double temperature_c, const Vec3& omega_B = Vec3::Zero(),
                      const Vec3& alpha_B = Vec3::Zero()) const;
  /// J = ∂g/∂f at f_B (the formula above): the Newton step's matrix.
  Mat3 jacobian(const Vec3& f_B, double temperature_c, const Vec3& omega_B = Vec3::Zero(),
                const Vec3& alpha_B = Vec3::Zero()) const;
  /// For a whole record; uses its temperature column when there is one, else θ0.
  std::vector<Vec3> specific_force(const Readings& r) const;

 private:
  DeterministicModel model_;
  Deterministic d_;
  Mat3 M_inv_;
  int max_steps_;
};

/// ĝ_B = f / ‖f‖: the "up" direction in body axes for a sensor at rest.
Vec3 gravity_direction(const Vec3& f_B);

/// The tilt a specific force at rest implies: roll and pitch of the convention above, and the
/// "up" direction ĝ_B they come from (kept for tilt errors against another estimate).
struct Tilt {
  double roll_rad = 0;
  double pitch_rad = 0;
  Vec3 up_B = Vec3::UnitZ();
};

/// Roll, pitch and ĝ_B of f_B; throws Error for f_B of zero or non-finite magnitude (no direction).
Tilt tilt_of(const Vec3& f_B);

/// Angle between the up directions of two specific forces (rad).
double tilt_error_rad(const Vec3& f_a, const Vec3& f_b);

}  // namespace accelbench::model
