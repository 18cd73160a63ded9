#pragma once
// A symmetric information matrix's inverse by its Cholesky factor, when the factor itself proves
// the matrix well conditioned, so the eigen-decomposition (about 5 µs at 12 × 12, five times the
// factor) is needed only near singularity.
#include <Eigen/Core>
#include <optional>

namespace accelbench::calib {

/// S⁻¹ for a symmetric S scaled to unit diagonal (q × q), when S = L Lᵀ and
/// 1 / tr(S⁻¹) > rel_tol · q. Since λmin ≥ 1 / tr(S⁻¹) and λmax ≤ tr(S) = q, every eigenvalue
/// is then above rel_tol · λmax. nullopt when the factor fails or the bound does not prove it:
/// the caller decides by the eigenvalues.
std::optional<Eigen::MatrixXd> inverse_if_well_conditioned(const Eigen::MatrixXd& scaled, double rel_tol);

}  // namespace accelbench::calib
