#include "ceres_common.hpp"

#include <cmath>

#include "common.hpp"
#include "fit_diagnostics.hpp"

namespace accelbench::calib::detail {

ceres::Solver::Options solver_options(const CalibInput& in) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_SCHUR;
  o.max_num_iterations = in.max_iterations;
  // Relative changes of 1e-12 in the cost (~1e-6 of a standard error in the parameters) are
  // converged; much below that the cost's own rounding decides when to stop, and 1e-14 took
  // 5 to 12 iterations where 3 reach the same optimum.
  o.function_tolerance = 1e-12;
  o.gradient_tolerance = 1e-16;
  o.parameter_tolerance = 1e-12;
  o.num_threads = 1;  // studies parallelise over trials
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  return o;
}

void check_solve(const std::string& method, bool converged, const std::string& what,
                 const std::string& message, double cost, const double* x, int n) {
  bool finite = std::isfinite(cost);
  for (int i = 0; i < n; ++i) finite = finite && std::isfinite(x[i]);
  if (!converged || !finite)
    throw Error(method + ": the solve failed (" + what + "): " + message +
                (finite ? "" : "; non-finite cost or parameters"));
}

void check_summary(const std::string& method, const ceres::Solver::Summary& s, const double* x, int n) {
  check_solve(method, s.termination_type == ceres::CONVERGENCE,
              std::string(ceres::TerminationTypeToString(s.termination_type)) + ", " +
                  std::to_string(s.iterations.size()) + " iterations",
              s.message, s.final_cost, x, n);
}

namespace {
void check_scale(const CalibInput& in) {
  if (in.robust_loss != RobustLoss::none &&
      (!(in.robust_scale_sigma > 0.0) || !std::isfinite(in.robust_scale_sigma)))
    throw Error("robust_scale_sigma = " + fmt(in.robust_scale_sigma) + ", expected a finite value > 0");
}
}  // namespace

ceres::LossFunction* robust_loss(const CalibInput& in) {
  check_scale(in);
  switch (in.robust_loss) {
    case RobustLoss::huber:
      return new ceres::HuberLoss(in.robust_scale_sigma);
    case RobustLoss::cauchy:
      return new ceres::CauchyLoss(in.robust_scale_sigma);
    case RobustLoss::none:
      break;
  }
  return nullptr;
}

double robust_weight(const CalibInput& in, double s) {
  if (in.robust_loss == RobustLoss::none) return 1.0;
  std::unique_ptr<ceres::LossFunction> loss(robust_loss(in));
  double rho[3];
  loss->Evaluate(s, rho);
  return rho[1];
}

std::string robust_name(const CalibInput& in) {
  switch (in.robust_loss) {
    case RobustLoss::huber:
      return "huber (scale " + fmt(in.robust_scale_sigma) + " sigma)";
    case RobustLoss::cauchy:
      return "cauchy (scale " + fmt(in.robust_scale_sigma) + " sigma)";
    case RobustLoss::none:
      break;
  }
  return "";
}

void finish_fit(Estimate& e, const CalibInput& in, bool robust, const std::vector<double>& rho,
                const Normalisation& nz) {
  if (robust) {
    e.diagnostics.robust_loss = robust_name(in);
    e.diagnostics.robust_weight = rho;
    describe_diagnostics(e);
  }
  nz.restore(e);
  if (!nz.identity())
    e.notes.push_back("solved on the means normalised by the data, (m - c)/q with c = " + fmt(nz.centre) +
                      ", q = " + fmt(nz.scale) + " (input units)");
}

}  // namespace accelbench::calib::detail
