#pragma once
// Ceres plumbing shared by the solved estimators (internal): solver options, the failure check,
// cost functions from the residual functors and the robust losses.
#include <ceres/ceres.h>

#include <memory>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/normalisation.hpp"
#include "accelbench/calib/residuals.hpp"

namespace accelbench::calib::detail {

ceres::Solver::Options solver_options(const CalibInput& in);
/// Throws Error "METHOD: the solve failed (WHAT): MESSAGE" unless the solve converged to a finite
/// cost and parameters x[0, n).
void check_solve(const std::string& method, bool converged, const std::string& what,
                 const std::string& message, double cost, const double* x, int n);
/// check_solve with Ceres's termination type, iterations and message.
void check_summary(const std::string& method, const ceres::Solver::Summary& s, const double* x, int n);

inline ceres::CostFunction* triangular_cost(const Vec3& m, const Vec3& sqrt_w, double g) {
  return new ceres::AutoDiffCostFunction<TriangularMeanResidual, 3, 6, 3, 3>(
      new TriangularMeanResidual(m, sqrt_w, g));
}
inline ceres::CostFunction* linear_cost(const Vec3& m, const Vec3& sqrt_w, double g) {
  return new ceres::AutoDiffCostFunction<LinearMeanResidual, 3, 9, 3, 3>(
      new LinearMeanResidual(m, sqrt_w, g));
}
inline ceres::CostFunction* prior_cost(const Vec3& u_nom, double inv_sd) {
  return new ceres::AutoDiffCostFunction<DirectionPrior, 3, 3>(new DirectionPrior(u_nom, inv_sd));
}

/// The loss of in.robust_loss (nullptr for none; the problem takes ownership).
ceres::LossFunction* robust_loss(const CalibInput& in);
/// ρ'(s) of that loss at s = ‖r‖² (1 without a loss): the weight a pose keeps in the covariance.
double robust_weight(const CalibInput& in, double s);
/// "huber (scale 3 sigma)", "" for none.
std::string robust_name(const CalibInput& in);

/// The end of a fit on normalised means: with a robust loss, its name and each pose's weight rho
/// into the diagnostics; the estimate mapped back to the input's units (nz.restore), and a note
/// saying so when the normalisation was not the identity.
void finish_fit(Estimate& e, const CalibInput& in, bool robust, const std::vector<double>& rho,
                const Normalisation& nz);

}  // namespace accelbench::calib::detail
