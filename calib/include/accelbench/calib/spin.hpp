#pragma once
// Lever arm and size effect from constant-rate spin segments.
//
// At a constant body rate ω about the rotation point, axis i of a triad whose sensitive point
// sits at p_i (body axes, from the rotation point) reads
//
//   y_i = M_i · (g u + W p_i) + b_i,   W = [ω]×² = ω ωᵀ − |ω|² I   (ω×(ω×p) = W p)
//
// with u the gravity-reaction direction (constant during the spin: the spin axis must be along
// it) and M_i, b_i the row and bias of the linear model y = M f_B + b. At rest W = 0: the static
// poses are the known_pose model. The rotation point is common, so only the three points p_i
// are seen; with the x axis as the triad's reference point (Kalibr's convention):
//
//   lever arm  r  = p_0                     [lever_x, lever_y, lever_z]
//   size effect  d_1 = p_1 − p_0, d_2 = p_2 − p_0  [size_y_x .. size_y_z, size_z_x .. size_z_z]
//
// (in the model: r = mounting lever arm + size_effect_r_B_m[0], d_j = r_j − r_0). spin_lever_arm
// assumes one point for all axes (p_i = r, 3 parameters); spin_size_effect fits all nine.
//
// Both fit M, b and the spin parameters jointly (Gauss–Newton, all static poses and spins in
// one weighted least squares): the spins' gravity term g M u is then predicted from the whole
// static calibration rather than from one neighbouring pose, and the covariance is the one a
// Cramér–Rao bound of the joint model compares with.
//
// Observability (checked before solving, from the spin axes alone, M = I): spin s gives axis i
// the row e_iᵀ W_s of p_i, i.e. ω²(n_i n − e_i)ᵀ for a spin about n. A spin about z shows the
// x axis only its own p_0x and the y axis only p_1y, nothing of any z component; a component
// of p_i off axis i needs a spin axis tilted between the two axes. A parameter is undetermined
// when its unit vector is not in the row space of Σ_s (e_iᵀ W_s A_i)ᵀ(e_iᵀ W_s A_i) (relative
// eigenvalue threshold 1e-3: a component seen only through misalignment is not seen). Those are
// listed in Observability::undetermined and get no value; the fit keeps the spin parameters in
// the determined row space. All undetermined: Error.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/model/readings.hpp"

namespace accelbench::calib {

struct CalibInput;

/// A commanded spin of the schedule: the whole segment and its constant-rate part.
struct SpinWindow {
  Vec3 axis_B = Vec3::UnitZ();       ///< rotation axis, body axes (unit)
  double rate_radps = 0.0;           ///< commanded constant rate (signed about axis_B)
  std::int64_t start_ns = 0;         ///< spin-up begins
  std::int64_t end_ns = 0;           ///< spin-down ends
  std::int64_t steady_start_ns = 0;  ///< constant rate reached
  std::int64_t steady_end_ns = 0;    ///< spin-down begins
  /// Gravity-reaction direction during the spin (the pose it follows), body axes; absent: unknown.
  std::optional<Vec3> up_B;
  std::string label;  ///< for messages, e.g. "schedule.spins[0]"
};

/// One steady spin segment reduced to its mean.
struct SpinObservation {
  std::string label;
  std::int64_t start_ns = 0, end_ns = 0;  ///< first and last sample used
  Vec3 mean_mps2 = Vec3::Zero();
  Vec3 sd_mps2 = Vec3::Zero();  ///< population sd per axis
  double samples = 0.0;
  Vec3 up_B = Vec3::UnitZ();          ///< gravity-reaction direction (constant over the spin)
  Mat3 W_B = Mat3::Zero();            ///< mean of [ω]×² over the samples, rad²/s²
  Vec3 omega_B_radps = Vec3::Zero();  ///< mean rate
  std::string rate_source;            ///< "gyro" (the recording's columns) or "schedule" (commanded)
};

/// [ω]×² = ω ωᵀ − |ω|² I, so that ω×(ω×p) = W p.
Mat3 centripetal_matrix(const Vec3& omega_radps);

/// The steady part of each commanded spin in the readings. With a gyro channel
/// (readings.gyro_radps): the longest run inside [start_ns, end_ns] whose rate is within 1 % of
/// |ω| of the median rate over the commanded steady part, W the mean of [ω]×² of those samples;
/// without: the commanded steady part and W = [ω_cmd]×². Both then cut by trim_s at each end.
/// Throws Error naming the spin: no up_B, axis not along up_B (gravity would turn in the body),
/// fewer than 2 samples left.
std::vector<SpinObservation> spin_observations(const model::Readings& readings,
                                               const std::vector<SpinWindow>& windows, double trim_s);

/// Parameter names of the two models (all of them, before observability).
std::vector<std::string> spin_parameter_names(bool size_effect);

/// The spin parameters' true values from the points p_i = lever arm + size-effect offset r_i.
Eigen::VectorXd spin_parameters_of(const Vec3& lever_arm_B_m, const std::array<Vec3, 3>& size_effect_r_B_m,
                                   bool size_effect);

/// What the spin axes determine (see the header comment): the row space basis (columns,
/// orthonormal) and the determined / undetermined parameter indices.
struct SpinGeometry {
  Eigen::MatrixXd basis;
  std::vector<int> determined, undetermined;
  std::string reason;  ///< what the spins lack, empty when all determined
};
SpinGeometry spin_geometry(const std::vector<SpinObservation>& spins, bool size_effect);

/// Fisher information of x = [M row-major (9), b (3), z] (θ = basis z, the spin parameters
/// restricted to the determined space) for the static poses (u_k, weights w_k = n_k/σ²) and the
/// spins (weights per axis), evaluated at M, θ; and the covariance of the determined
/// parameters from it (its inverse, mapped through the basis). Used by the fit (at the solution)
/// and by the bound (at the truth).
Eigen::MatrixXd spin_information(const Mat3& M, const Eigen::VectorXd& theta, const SpinGeometry& geometry,
                                 const std::vector<Vec3>& u_static, const std::vector<Vec3>& w_static,
                                 const std::vector<SpinObservation>& spins, const std::vector<Vec3>& w_spin,
                                 double g, bool size_effect);
Eigen::MatrixXd spin_covariance(const Eigen::MatrixXd& information, const SpinGeometry& geometry);

Estimate spin_lever_arm(const CalibInput& input);
Estimate spin_size_effect(const CalibInput& input);

}  // namespace accelbench::calib
