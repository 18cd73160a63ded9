#pragma once
// Rotations in the two parameterisations the inputs use, and back.
//
//   rotation vector  R = exp([v]×) = I + sin θ [n]× + (1 − cos θ) [n]×²,  θ = ‖v‖, n = v / θ
//                    (C_SB_rotvec_rad, mounting.rotvec_deg)
//   Z-Y-X Euler      R = Rz(yaw) · Ry(pitch) · Rx(roll)   (aerospace yaw-pitch-roll: about z,
//                    then the new y, then the new x; mounting.rpy_deg, poses' euler_zyx_deg)
//   Rx(a) = [1 0 0; 0 cos a −sin a; 0 sin a cos a], Ry, Rz alike (right-handed, active).
#include "accelbench/model/types.hpp"

namespace accelbench::model {

/// R = exp([v]×) for a rotation vector v (rad); the identity for v = 0.
Mat3 rotation_from_rotvec(const Vec3& v_rad);

/// The rotation vector v with exp([v]×) = R, ‖v‖ ≤ π (inverse of rotation_from_rotvec).
Vec3 rotvec_from_rotation(const Mat3& R);

/// R = Rz(yaw) · Ry(pitch) · Rx(roll), angles in rad.
Mat3 rotation_from_euler_zyx(double yaw_rad, double pitch_rad, double roll_rad);

}  // namespace accelbench::model
