#pragma once
// The noise method's orientation and temperature terms: the white noise of each axis scales as
//
//   σ_ik = σ_i (1 + c_u,i a_ik + c_t,i d_k),   σ_i = N_i √f_s,
//   a_ik = |u_ik| / g (the axis's input in g),  d_k = θ̄_k − θ0 (the interval's mean temperature),
//
// (model/params.hpp, Stochastic). Interval k's residual variance about its own line,
// s²_ik = RSS_ik / ν_k with ν_k = n_k − 2 (calib::interval_residuals), is σ_ik² χ²_ν/ν, so per
// axis the log-likelihood of θ = (N, [c_u], [c_t]) is
//
//   ℓ(θ) = −Σ_k (ν_k/2) (log σ_k² + s_k²/σ_k²),
//   score  Σ_k (ν_k/2) (s_k²/σ_k² − 1) ∇log σ_k²,
//   Fisher information  I(θ) = Σ_k (ν_k/2) ∇log σ_k² ∇log σ_k²ᵀ,
//   ∇log σ_k² = (2/N, 2 a_k/h_k, 2 d_k/h_k),  h_k = 1 + c_u a_k + c_t d_k,
//
// and the estimate is its maximum by Fisher scoring θ ← θ + I⁻¹ score (from the pooled N with
// c = 0; a step that lowers ℓ or makes some h_k ≤ 0 is halved). The covariance is I⁻¹ at the
// estimate; the same noise_scaling_information at the truth is the Cramér–Rao bound
// (study/engine/src/truth_noise_scaling.cpp). Without either term this is the pooled
// estimator of noise.hpp (the MLE of a common σ is Σ ν s² / Σ ν). With a term, N_i is the
// density at u = 0 and θ = θ0.
//
// a_ik without a reference: the interval mean reading corrected by the data's own linear
// calibration, a_ik = |ȳ_ik − b̂_i| / (ĝ_i g), with b̂, ĝ (bias, axis gain) of orientation_free
// (≥ 9 intervals in distinct directions) or else orientation_free_gain (≥ 6). Their errors are
// of order σ/√(Σn) and cost nothing against the bound. Where neither fit is determined,
// a_ik = |ȳ_ik| / g (said in the notes): its error is K0_i/g in the input and the scale error
// (K1_i − 1) a_ik; the second scales c_u by 1/K1 (a bias of (K1 − 1) c_u), the first acts as
// an error in the regressor, which attenuates ĉ_u by about (K0/g)² / var(a) of itself. At
// K0 = 0.08 g on the dodecahedron (var(a) ≈ 0.09) that is 7 % of c_u, half its standard error at
// c_u = 0.2: the reason for the correction.
//
// Observability (before solving): the variance inflation of each coefficient in I at the
// start (c = 0: scale-free), as known_pose_thermal does. A coefficient above
// kNoiseScalingInflationLimit is left out and reported undetermined by name, with the span of
// a (or d) the intervals have and the span they would need (inflation falls as 1/span²);
// readings without a temperature leave c_t undetermined too.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "accelbench/calib/estimate.hpp"

namespace accelbench::calib {

struct CalibInput;       // calibrate.hpp
struct NoiseStatistics;  // noise.hpp

/// The refusal limit on the variance inflation of c_u or c_t: its SE 100 times what its own
/// information gives (the limit of known_pose_thermal).
inline constexpr double kNoiseScalingInflationLimit = 1e4;

/// Which terms to fit (scenario calibration.noise.{orientation, temperature}; calibrate flags).
struct NoiseScalingTerms {
  bool orientation = false;
  bool temperature = false;
  bool any() const { return orientation || temperature; }
};

/// One interval for one axis: residual freedom ν_k, input a_k (g) and Δθ d_k (K).
struct NoiseScalingPoint {
  double dof = 0.0;
  double a_g = 0.0;
  double d_K = 0.0;
};

/// The parameter vector of one axis: (N, [c_u], [c_t]) in that order, the selected terms only.
struct NoiseScalingModel {
  double N_mps2_rthz = 0.0;
  double cu_per_g = 0.0;
  double ct_per_K = 0.0;
  /// h_k = 1 + c_u a + c_t d (the terms not selected are 0).
  double factor(const NoiseScalingPoint& p) const { return 1.0 + cu_per_g * p.a_g + ct_per_K * p.d_K; }
};

/// ∇log σ_k² with respect to the selected parameters (2/N, 2a/h, 2d/h).
Eigen::VectorXd noise_scaling_gradient(const NoiseScalingModel& m, const NoiseScalingPoint& p,
                                       const NoiseScalingTerms& terms);

/// Fisher information Σ_k (ν_k/2) ∇log σ_k² ∇log σ_k²ᵀ of the selected parameters at m.
Eigen::MatrixXd noise_scaling_information(const NoiseScalingModel& m,
                                          const std::vector<NoiseScalingPoint>& points,
                                          const NoiseScalingTerms& terms);

/// ℓ(m) above for per-interval residual variances s2[k] (m/s²)², at sample rate fs.
double noise_scaling_loglik(const NoiseScalingModel& m, const std::vector<NoiseScalingPoint>& points,
                            const std::vector<double>& s2_mps2sq, double sample_rate_hz);

/// The maximum-likelihood model of one axis by Fisher scoring (throws Error when it fails).
NoiseScalingModel fit_noise_scaling(const std::vector<NoiseScalingPoint>& points,
                                    const std::vector<double>& s2_mps2sq, double sample_rate_hz,
                                    const NoiseScalingTerms& terms);

/// The noise estimate e (noise_estimate of the same statistics) with the selected terms: N_x..
/// refitted, then Nu_x.. (per g) and Nt_x.. (per K) after the N block for the terms the
/// intervals determine, the others in e.observability.undetermined with the reason. The input
/// gives the intervals (means, temperatures; one per statistics interval), θ0 (theta0_c; unset:
/// the mean interval temperature, said in the notes) and g.
void add_noise_scaling(Estimate& e, const NoiseStatistics& stats, const CalibInput& input,
                       const NoiseScalingTerms& terms);

}  // namespace accelbench::calib
