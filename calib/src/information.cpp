#include "accelbench/calib/information.hpp"

#include <Eigen/Cholesky>

namespace accelbench::calib {

std::optional<Eigen::MatrixXd> inverse_if_well_conditioned(const Eigen::MatrixXd& scaled, double rel_tol) {
  const Eigen::Index q = scaled.rows();
  if (q == 0 || scaled.cols() != q) return std::nullopt;
  const Eigen::LLT<Eigen::MatrixXd> llt(scaled);
  if (llt.info() != Eigen::Success) return std::nullopt;
  Eigen::MatrixXd inverse = llt.solve(Eigen::MatrixXd::Identity(q, q));
  const double trace = inverse.trace();
  if (!inverse.allFinite() || !(1.0 / trace > rel_tol * static_cast<double>(q))) return std::nullopt;
  return inverse;
}

}  // namespace accelbench::calib
