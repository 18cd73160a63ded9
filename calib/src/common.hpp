#pragma once
// Shared pieces of the estimators: input checks, weights, observability from an information matrix.
#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/text.hpp"

namespace accelbench::calib::detail {

// Numbers in messages and notes: 6 significant digits, vectors 4 (notes are in the result
// files, so these digits are part of the outputs).
inline std::string fmt(double v) { return model::num(v, 6); }
inline std::string fmt(const Vec3& v) { return model::vec(v, 4); }
// A p-value: below 1e-300 as a bound (the digits there say nothing).
inline std::string fmt_p(double p) { return p < 1e-300 ? std::string("< 1e-300") : fmt(p); }

/// The axis suffixes of per-axis parameter names (N_x, B_y, ...).
inline const char* const kAxis[3] = {"x", "y", "z"};
inline std::string join(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size(); ++i) s += (i ? ", " : "") + names[i];
  return s;
}

/// Checks every pose (finite mean, sd ≥ 0, n ≥ 0, unit up_B) and the gravity; throws naming the
/// pose and field. need_up: every pose must carry up_B.
void check_input(const std::string& method, const CalibInput& in, bool need_up, std::size_t min_poses);

/// Per-pose per-axis weights w_ki = n_k / sd_ki² (inverse variance of the mean), or 1 with
/// noise_from_residuals. Throws naming the pose when sd or n is missing and noise is not
/// estimated from residuals.
std::vector<Vec3> weights(const std::string& method, const CalibInput& in);

/// Observability of a symmetric information matrix: scaled to unit diagonal, eigenvalues below
/// rel_tol·λmax are null directions; parameters with a component ≥ 0.1 of a null vector (in
/// scaled units) are undetermined. condition_number = false (a fit without its diagnostics)
/// leaves Observability::condition_number NaN when a Cholesky factor proves the matrix well
/// conditioned, and skips the eigen-decomposition.
Observability observability_of(const Eigen::MatrixXd& information, const std::vector<std::string>& names,
                               double rel_tol = 1e-10, bool condition_number = true);

/// Orthonormal basis (3×2) of the tangent plane of S² at unit u.
Eigen::Matrix<double, 3, 2> tangent_basis(const Vec3& u);

/// Fisher information of θ = [M row-major (9), b (3)] for m_k = g M u_k + b + e_k, e_k ~ N(0, diag(1/w_k)),
/// with each u_k ∈ S² a nuisance (free_directions) carrying a prior of information prior_info
/// per tangent direction (0 = no prior), marginalised by the Schur complement. With
/// free_directions = false, the u_k are known (the known_pose information).
Eigen::Matrix<double, 12, 12> linear_information(const Mat3& M, const std::vector<Vec3>& u,
                                                 const std::vector<Vec3>& w, double g, bool free_directions,
                                                 double prior_info);

Estimate base_estimate(const std::string& method, const CalibInput& in);

}  // namespace accelbench::calib::detail
