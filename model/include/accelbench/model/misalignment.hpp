#pragma once
// Scale/misalignment conventions users bring, mapped to and from Deterministic's
// M_dev and C_SB. Everywhere the triad's linear part is
//
//   y = M f_B + b,    M = (I + M_dev) C_SB    (rows of M: the axes' sensitive directions
//                                               in body axes times their gains)
//
// and the bias b (K0) is the same in every convention below (the raw-reading offset).
//
// Full matrix        M itself: M_dev = M − I, C_SB = 0.
// MATLAB accelparams AxesMisalignment P in percent: y = (P/100) f (diagonal 100 = unit
//                    scale, off-diagonal = cross-axis coupling in %): M = P/100.
// Axis angles        row_i(M) = k_i t_i,  t_i = (e_i + tan θ_ij e_j + tan θ_ik e_k) / ‖·‖:
//                    θ_ij is the angle by which axis i's sensitive direction is tilted toward
//                    body axis j, measured in the (e_i, e_j) plane (its projection on that
//                    plane makes θ_ij with e_i); k_i = ‖row_i(M)‖ the axis gain. For small
//                    angles M ≈ diag(k) (I + Θ), Θ_ij = θ_ij. Six angles + three gains = the
//                    9 entries of M (non-orthogonality and mounting together); C_SB = 0.
// Scenario angles    the axis angles as scenario files give them (misalignment_deg with
//                    scale_ppm) and Deterministic holds them, mounting apart in C_SB:
//                    I + M_dev = matrix_of(AxisAngles{k = 1 + s, θ}), s_i the scale-factor
//                    error, θ = [θxy, θxz, θyx, θyz, θzx, θzy] in that order.
// imu_tk             calibrated = T K (raw − B), T upper unit-triangular
//                    [1 −mis_yz mis_zy; 0 1 −mis_zx; 0 0 1] ("body" case), K = diag(s) (raw
//                    to calibrated). imu_tk's calibrated frame C is tied to the triad (z along
//                    the z axis, y in the y–z sensor plane); R_CB rotates body axes into it:
//                    M = (T K)⁻¹ R_CB. Mapped as M_dev = (T K)⁻¹ − I, C_SB = R_CB.
// Kalibr             scale-misalignment model: y = M_k C_i_b f_B + b, M_k lower-triangular,
//                    C_i_b the rotation body → IMU frame. M_dev = M_k − I, C_SB = C_i_b.
//
// Every form determines the intrinsic (mount-invariant) set through its M: gains ‖row_i‖ and
// angles between rows (linear.hpp, intrinsic_of).
#include "accelbench/model/linear.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/model/rotation.hpp"  // rotvec_from_rotation for the C_SB of set_misalignment
#include "accelbench/model/types.hpp"

namespace accelbench::model {

/// Six tilt angles and three gains (see the header comment for the exact definition).
struct AxisAngles {
  Vec3 gain = Vec3::Ones();
  double xy_rad = 0, xz_rad = 0;  ///< axis x tilted toward body y, toward body z
  double yx_rad = 0, yz_rad = 0;  ///< axis y toward x, toward z
  double zx_rad = 0, zy_rad = 0;  ///< axis z toward x, toward y
};

/// imu_tk's accelerometer triad ("body" frame case) and the rotation of its calibrated frame.
struct ImuTkForm {
  double mis_yz = 0, mis_zy = 0, mis_zx = 0;  ///< T = [1 −mis_yz mis_zy; 0 1 −mis_zx; 0 0 1]
  Vec3 scale = Vec3::Ones();                  ///< K = diag(s_x, s_y, s_z), raw → calibrated
  Mat3 R_CB = Mat3::Identity();               ///< body axes → imu_tk calibrated frame

  Mat3 T() const;
  Mat3 K() const { return scale.asDiagonal(); }
};

/// Kalibr's scale-misalignment accelerometer: lower-triangular M_k and C_i_b.
struct KalibrForm {
  Mat3 M_k = Mat3::Identity();    ///< lower-triangular
  Mat3 C_i_b = Mat3::Identity();  ///< body → IMU rotation
};

/// M = (I + M_dev) C_SB.
Mat3 total_matrix(const Deterministic& d);
/// Sets M_dev = M − I and C_SB = 0 (keeps every other member).
void set_total_matrix(Deterministic& d, const Mat3& M);

AxisAngles axis_angles_of(const Mat3& M);
Mat3 matrix_of(const AxisAngles& a);

/// Six angles in the scenario order [θxy, θxz, θyx, θyz, θzx, θzy] (rad).
using AngleVector = Eigen::Matrix<double, 6, 1>;
/// M_dev = matrix_of(AxisAngles{1 + scale, angles_rad}) − I.
Mat3 M_dev_from_angles(const Vec3& scale, const AngleVector& angles_rad);
/// The inverse: axis_angles_of(I + M_dev), scale = gain − 1 (I + M_dev with a positive diagonal).
void angles_from_M_dev(const Mat3& M_dev, Vec3& scale, AngleVector& angles_rad);

Mat3 matrix_of_matlab_percent(const Mat3& P_pct);
Mat3 matlab_percent_of(const Mat3& M);

/// Decomposes M = U R_CB (U upper-triangular, positive diagonal; R_CB proper rotation).
/// Throws Error for a singular M or a left-handed triad (det M < 0).
ImuTkForm imu_tk_of(const Mat3& M);
Mat3 matrix_of(const ImuTkForm& f);

/// Decomposes M = M_k C_i_b (M_k lower-triangular, positive diagonal). Throws like imu_tk_of.
KalibrForm kalibr_of(const Mat3& M);
Mat3 matrix_of(const KalibrForm& f);

/// Into Deterministic: angles, full M and MATLAB set C_SB = 0; imu_tk and Kalibr keep their
/// rotation in C_SB (M_dev = U − I, resp. M_k − I).
void set_misalignment(Deterministic& d, const AxisAngles& a);
void set_misalignment(Deterministic& d, const ImuTkForm& f);
void set_misalignment(Deterministic& d, const KalibrForm& f);

inline Intrinsic intrinsic_of(const Mat3& M, const Vec3& b_mps2) {
  return intrinsic_of(LinearCalibration{M, b_mps2});
}
inline Intrinsic intrinsic_of(const AxisAngles& a, const Vec3& b) { return intrinsic_of(matrix_of(a), b); }
inline Intrinsic intrinsic_of(const ImuTkForm& f, const Vec3& b) { return intrinsic_of(matrix_of(f), b); }
inline Intrinsic intrinsic_of(const KalibrForm& f, const Vec3& b) { return intrinsic_of(matrix_of(f), b); }

}  // namespace accelbench::model
