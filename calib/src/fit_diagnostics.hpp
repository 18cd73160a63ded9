#pragma once
// The diagnostics of a least-squares fit from its linearisation at the solution (internal).
// Pose k contributes 3 whitened residuals r_k and the model Jacobian X_k = dp_k/dθ (3 × p); an
// unknown direction adds Xu_k = dp_k/du (3 × 2, tangent). The direction is the pose's own
// nuisance, so the pose is checked in the complement of span(Xu_k) (basis Q_k):
//   X̃_k = Q_kᵀ X_k,  r̃_k = Q_kᵀ r_k,  S = Σ X̃_kᵀ X̃_k (= the marginalised information),  C = S⁻¹,
//   H_kk = X̃_k C X̃_kᵀ (restricted), leverage = tr H_kk + dim u_k.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "accelbench/calib/estimate.hpp"

namespace accelbench::calib::detail {

struct LinearisedFit {
  std::vector<std::string> names;                            ///< reported parameter names (Estimate::names)
  Eigen::MatrixXd G;                                         ///< d reported / dθ (square, invertible)
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> X;   ///< per pose, dp_k/dθ, whitened
  std::vector<Eigen::Matrix<double, 3, Eigen::Dynamic>> Xu;  ///< per pose, dp_k/du (0 or 2 columns)
  std::vector<Vec3> r;                                       ///< whitened residuals
  std::vector<Vec3> u;                                       ///< directions (known or fitted)
  std::vector<Vec3> sqrt_w;                                  ///< whitening per pose and axis
  std::vector<double> t;                                     ///< time per pose (s) or its index
  std::vector<std::size_t> pose;  ///< index of each pose in the caller's CalibInput::poses
};

/// e.chi2_per_dof, chi2_p_value, misfit, covariance_scaled and primary from e.chi2, e.dof and
/// e.covariance (noise_known = false: χ²/dof is 1 by construction, nothing is set).
void set_goodness_of_fit(Estimate& e, bool noise_known);

/// e.diagnostics from the linearised fit (after set_goodness_of_fit). Never throws: a
/// degenerate linearisation leaves diagnostics.available = false with a note.
void diagnose(Estimate& e, const LinearisedFit& fit, bool noise_known);

/// Writes e.diagnostics.notes from its fields (after diagnose, and again after pose indices change).
void describe_diagnostics(Estimate& e);

/// Tangent basis columns of a direction's Jacobian: du · B(u) (3 × 2).
Eigen::Matrix<double, 3, 2> direction_columns(const Mat3& du, const Vec3& u);

}  // namespace accelbench::calib::detail
