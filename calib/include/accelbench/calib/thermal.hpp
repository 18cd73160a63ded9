#pragma once
// known_pose_thermal: the linear model with temperature bias and scale terms, known poses.
//
// The sensor model (model/params.hpp) for axis i with only linear and thermal defects is
//   y_i = K0_i + TB_i Δθ + K1_i (1 + TSF_i Δθ) x_i,   Δθ = θ − θ0,   K1_i x_i = (M f)_i,
// so with b = K0 (turn-on bias included) the fitted model of pose k (f_k = g u_k) is
//   m_ki = b_i + TB_i Δ_k + TBq_i Δ_k² + (1 + TSF_i Δ_k + TSFq_i Δ_k²) (M f_k)_i,  Δ_k = θ_k − θ0
// (TBq, TSFq only with thermal_quadratic; the simulated sensor has none, so their truth is 0).
// θ_k is the interval's mean temperature. Each axis row is its own weighted least-squares problem
// (w_ki = n_k / sd_ki²), nonlinear only through TSF·M: Gauss–Newton from the linear fit of
// (M, b, TB, TSF·M), which the product form reduces to.
//
// Observability (before solving): the variance inflation of every coefficient in the Fisher
// information at the starting point (scaled to unit diagonal). A coefficient with inflation above
// kThermalInflationLimit is not separated from the bias and scale by the intervals' temperatures:
// a quadratic term alone is dropped with a note; a linear term refuses with the span the
// intervals have and the span they would need (inflation falls as 1/span² when the intervals'
// temperatures are spread further about their centre).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"

namespace accelbench::calib {

/// The refusal limit on the variance inflation of a temperature coefficient: its SE 100 times
/// what its own information gives (above kInflationLimit of the diagnostics, which only warns).
inline constexpr double kThermalInflationLimit = 1e4;

/// The coefficients of the thermal model (SI: m/s², 1/K, m/s²/K; q: per K²).
struct ThermalModel {
  Mat3 M = Mat3::Identity();
  Vec3 b_mps2 = Vec3::Zero();
  Vec3 TB_mps2_per_K = Vec3::Zero();
  Vec3 TSF_per_K = Vec3::Zero();
  Vec3 TBq_mps2_per_K2 = Vec3::Zero();
  Vec3 TSFq_per_K2 = Vec3::Zero();
  /// m for specific force f at Δθ = θ − θ0.
  Vec3 forward(const Vec3& f_mps2, double dtheta_K) const;
};

/// M00..M22, b0..b2, TB0..2, TSF0..2 and, with quadratic, TBq0..2, TSFq0..2.
std::vector<std::string> thermal_names(bool quadratic);
/// The model's values in thermal_names order.
Eigen::VectorXd thermal_vector(const ThermalModel& m, bool quadratic);

/// One pose as the thermal model sees it: specific force, Δθ and the weights n/σ² per axis.
struct ThermalPoint {
  Vec3 f_mps2 = Vec3::Zero();
  double dtheta_K = 0.0;
  Vec3 w = Vec3::Zero();
};

/// Fisher information of thermal_names(quadratic) at the model m (white noise, known f): the
/// estimator's covariance at its solution and, at the truth, its Cramér–Rao bound.
Eigen::MatrixXd thermal_information(const ThermalModel& m, const std::vector<ThermalPoint>& points,
                                    bool quadratic);

/// Variance inflation per parameter of an information matrix scaled to unit diagonal
/// (∞ where a null direction touches the parameter).
Eigen::VectorXd variance_inflation(const Eigen::MatrixXd& information);

}  // namespace accelbench::calib
