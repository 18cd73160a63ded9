#pragma once
// Cramér–Rao bounds of the interval-mean model, for each estimator's parameter set.
//
// Data: K static intervals; interval k has n_k samples at the true specific force f_k
// (body axes). With white noise of per-sample sd σ_ik on axis i, the interval mean is
//
//   m_k = M f_k + b + e_k,      e_k ~ N(0, diag(σ_ik² / n_k))
//
// and the interval means are sufficient for (M, b) under that model, so the Fisher
// information of the samples equals that of the means: I = Σ_k J_kᵀ diag(n_k/σ_ik²) J_k.
//
// known_pose (12: M row-major, b): J_k = ∂m_k/∂(M, b); the bound does not depend on M, b.
//
// orientation_free (9 intrinsic: gain0..2, angle_xy, angle_xz, angle_yz, b0..b2): the poses
// are unknown, so each direction is a nuisance parameter (2 per interval). Write
// M = diag(k) T(angles) R with T the canonical triad (row x = e_x, row y in the xy plane);
// the rotation R is absorbed into the unknown directions v_k = (diag(k) T)⁻¹ M f_k:
//
//   m_k = diag(k) T(angles) v_k + b,   v_k on the sphere of radius |v_k| (2 tangent dof)
//
// The nuisance blocks are per interval, so the Schur complement is a sum of 11×11 pieces:
//   I_eff = Σ_k (I_θθ,k − I_θv,k I_vv,k⁻¹ I_vθ,k),   CRLB = I_eff⁻¹.
//
// Both are white-noise bounds. The *_noise variants (crlb_coloured.cpp) take the sensor's whole
// noise model instead: the means of one axis are jointly Gaussian with covariance Σ_i
// (interval_mean_covariance), which couples the intervals, and the information is
//   I = Σ_i J_iᵀ Σ_i⁻¹ J_i      (J_i: the rows of axis i, one per interval)
// known_pose: J_i's row k is [f_kᵀ, 1] on (M_i0..M_i2, b_i); orientation_free: the 9 intrinsic
// and all 2K direction nuisances at once (Σ couples the intervals, so the Schur complement is
// over the 2K together). Spikes, timing errors and the nonlinear terms are outside both.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/model/linear.hpp"
#include "accelbench/model/types.hpp"

namespace accelbench::study {

/// One static interval as the bound sees it.
struct CrlbInterval {
  Vec3 f_B_mps2 = Vec3::Zero();    ///< true specific force during the interval, body axes
  double samples = 0.0;            ///< samples the estimator averages over
  Vec3 sigma_mps2 = Vec3::Zero();  ///< per-sample white-noise sd on each axis
  double start_s = 0.0;            ///< time of the first averaged sample, from the record start
  double end_s = 0.0;              ///< time of the last averaged sample
};

/// Canonical unit-row triad T(angle_xy, angle_xz, angle_yz): row x = e_x, row y in the xy
/// plane, row z with a positive z component. Throws Error for angles that admit no triad.
Mat3 canonical_triad(double angle_xy_rad, double angle_xz_rad, double angle_yz_rad);

/// Inverse of a symmetric positive-definite information matrix (scaled to unit diagonal
/// first), or nullopt when it is singular or so ill-conditioned (smallest scaled eigenvalue
/// below 1e-12 of the largest) that the bound would be numerical noise. By the Cholesky factor
/// when it proves the matrix far from that (calib::inverse_if_well_conditioned), else by the
/// eigen-decomposition.
std::optional<Eigen::MatrixXd> invert_information(const Eigen::MatrixXd& information);

/// 12×12 CRLB covariance over [M row-major, b] (order of model::linear_names()).
/// nullopt when the intervals do not determine the 12 parameters.
std::optional<Eigen::MatrixXd> crlb_known_pose(const std::vector<CrlbInterval>& intervals);

/// 9×9 CRLB covariance over the intrinsic set (order of model::Intrinsic::names()) with
/// the poses unknown. nullopt when the intervals do not determine the 9 parameters.
std::optional<Eigen::MatrixXd> crlb_orientation_free(const model::LinearCalibration& truth,
                                                     const std::vector<CrlbInterval>& intervals);

/// Covariance of the interval means under the sensor's whole noise model, one K×K matrix per axis
/// (the axes are independent in the model), interval order as given. Per axis i, intervals
/// k, l with n_k, n_l samples starting at output sample a_k = round(start_s f_s):
///   white  σ_ik σ_il /(n_k n_l) Σ_{j∈k, j'∈l} ρ(j − j'),  ρ(h) = γ(h)/f_s, γ the anti-alias
///          filter's autocovariance (model::antialias_autocovariance; no filter: ρ = δ_h0)
///   GM     B²/(n_k n_l) Σ φ^|j−j'|,  φ = exp(−1/(f_s τ_c))    (closed-form geometric sums)
///   RW     K²/(n_k n_l f_s) Σ min(j, j')                       (the walk is 0 at the record start)
///   quant  LSB²/(12 n_k) on the diagonal
/// (docs/calibration.md, "Coloured noise"). sigma_mps2 is the white part's unfiltered sd, as
/// white_noise_sigma gives it. physics_rate_hz: the rate the filter runs at, required when
/// sensor.acq.antialias_order > 0. Throws Error for a filter without it, for overlapping
/// intervals where the noise couples them, and for a sample count below 1.
std::array<Eigen::MatrixXd, 3> interval_mean_covariance(const model::SensorParams& sensor,
                                                        const std::vector<CrlbInterval>& intervals,
                                                        double physics_rate_hz = 0.0);

/// The same as crlb_known_pose / crlb_orientation_free under the sensor's whole noise model
/// (sensor.noise + antialias + quantization; sample_rate_hz of the output). White noise only: equal.
/// physics_rate_hz as for interval_mean_covariance (needed with an anti-alias filter only).
std::optional<Eigen::MatrixXd> crlb_known_pose_noise(const model::SensorParams& sensor,
                                                     const std::vector<CrlbInterval>& intervals,
                                                     double physics_rate_hz = 0.0);
std::optional<Eigen::MatrixXd> crlb_orientation_free_noise(const model::LinearCalibration& truth,
                                                           const model::SensorParams& sensor,
                                                           const std::vector<CrlbInterval>& intervals,
                                                           double physics_rate_hz = 0.0);

/// Per-sample white-noise sd on each axis at specific force f_B, as the sensor model makes it:
/// σ_i = N_i √f_s (1 + c_u,i |u_i|/g + c_θ,i (θ − θ0)), u = T C_SB f_B (the sensitive-axis input,
/// before the scale factor) and g the standard gravity (c_u is per standard g, as the model has it).
Vec3 white_noise_sigma(const model::SensorParams& sensor, const Vec3& f_B_mps2, double temperature_c);

/// The sensor model's terms outside white noise and the linear model, as bits: an estimator's
/// bound may model some of them (TruthFamily::models), and those are then no caveat for it.
/// kCrlbQuantization modelled is still a caveat where the LSB exceeds the white noise's per-sample
/// sd after the filter (the rounding is then a signal-dependent bias, not noise).
enum CrlbTerm : unsigned {
  kCrlbColouredNoise = 1u << 0,  ///< bias instability, bias random walk
  kCrlbAntialias = 1u << 1,      ///< anti-alias filter (correlated samples)
  kCrlbQuantization = 1u << 2,
  kCrlbSpikes = 1u << 3,
  kCrlbTiming = 1u << 4,       ///< timestamp jitter, dropped samples
  kCrlbNonlinear = 1u << 5,    ///< K2, K3, cross-coupling
  kCrlbAsymmetry = 1u << 6,    ///< scale asymmetry δK1
  kCrlbTemperature = 1u << 7,  ///< TB, TSF
};

/// Reasons the bound of an estimator that models the terms `modelled` (CrlbTerm bits) is not a
/// bound for this sensor (empty: it is one). modelled = 0: the white-noise linear bound.
std::vector<std::string> crlb_caveats(const model::SensorParams& sensor, unsigned modelled = 0);

}  // namespace accelbench::study
