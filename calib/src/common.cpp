#include "common.hpp"

#include <Eigen/Eigenvalues>

#include "accelbench/calib/information.hpp"

namespace accelbench::calib::detail {

void check_input(const std::string& method, const CalibInput& in, bool need_up, std::size_t min_poses) {
  if (!(in.gravity_mps2 > 0.0) || !std::isfinite(in.gravity_mps2))
    throw Error(method + ": gravity_mps2 = " + fmt(in.gravity_mps2) + ", expected a finite value > 0");
  if (in.poses.size() < min_poses)
    throw Error(method + ": " + std::to_string(in.poses.size()) + " poses given, at least " +
                std::to_string(min_poses) + " needed");
  for (std::size_t k = 0; k < in.poses.size(); ++k) {
    const PoseObservation& p = in.poses[k];
    const std::string at = method + ": pose " + std::to_string(k) + ": ";
    if (!p.mean_mps2.allFinite()) throw Error(at + "mean_mps2 = " + fmt(p.mean_mps2) + " is not finite");
    if (!p.sd_mps2.allFinite() || (p.sd_mps2.array() < 0.0).any())
      throw Error(at + "sd_mps2 = " + fmt(p.sd_mps2) + ", expected finite values >= 0");
    if (!std::isfinite(p.samples) || p.samples < 0.0)
      throw Error(at + "samples = " + fmt(p.samples) + ", expected a count >= 0");
    if (p.up_B) {
      if (!p.up_B->allFinite() || std::abs(p.up_B->norm() - 1.0) > 1e-6)
        throw Error(at + "up_B = " + fmt(*p.up_B) + " is not a unit vector");
    } else if (need_up) {
      throw Error(at + "has no nominal direction up_B; " + method + " needs the pose of every interval");
    }
  }
}

std::vector<Vec3> weights(const std::string& method, const CalibInput& in) {
  std::vector<Vec3> w(in.poses.size(), Vec3::Ones());
  if (in.noise_from_residuals) return w;
  for (std::size_t k = 0; k < in.poses.size(); ++k) {
    const PoseObservation& p = in.poses[k];
    if (!(p.samples >= 1.0) || !(p.sd_mps2.array() > 0.0).all())
      throw Error(method + ": pose " + std::to_string(k) + " has samples = " + fmt(p.samples) +
                  ", sd_mps2 = " + fmt(p.sd_mps2) +
                  ": no noise information; give n and sd > 0, or set noise_from_residuals");
    w[k] = (p.samples / p.sd_mps2.array().square()).matrix();
  }
  return w;
}

Observability observability_of(const Eigen::MatrixXd& information, const std::vector<std::string>& names,
                               double rel_tol, bool condition_number) {
  Observability obs;
  const Eigen::Index p = information.rows();
  const Eigen::VectorXd d = information.diagonal();
  const double dmax = std::max(d.maxCoeff(), 1e-300);
  // Parameters with (numerically) no information at all are undetermined outright; scaling them
  // by 1/√d would only amplify rounding, so the eigen-analysis runs on the others.
  std::vector<bool> bad(static_cast<std::size_t>(p), false);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index j = 0; j < p; ++j) {
    if (!(d(j) > 1e-12 * dmax))
      bad[static_cast<std::size_t>(j)] = true;
    else
      keep.push_back(j);
  }
  const auto q = static_cast<Eigen::Index>(keep.size());
  Eigen::MatrixXd scaled(q, q);
  for (Eigen::Index a = 0; a < q; ++a)
    for (Eigen::Index b = 0; b < q; ++b)
      scaled(a, b) = information(keep[a], keep[b]) / std::sqrt(d(keep[a]) * d(keep[b]));
  double lmax = 1.0, lmin = 0.0;
  // Without the condition number, a Cholesky factor that proves every eigenvalue above
  // rel_tol · λmax shows there is no null direction, at a fifth of the eigen-decomposition.
  const bool proven = q > 0 && !condition_number && inverse_if_well_conditioned(scaled, rel_tol);
  if (q > 0 && !proven) {
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(scaled);
    const Eigen::VectorXd& lambda = es.eigenvalues();
    lmax = std::max(lambda.maxCoeff(), 1e-300);
    lmin = lambda.minCoeff();
    for (Eigen::Index e = 0; e < q; ++e) {
      if (lambda(e) > rel_tol * lmax) continue;
      const Eigen::VectorXd v = es.eigenvectors().col(e);
      const double vmax = v.cwiseAbs().maxCoeff();
      for (Eigen::Index a = 0; a < q; ++a)
        if (std::abs(v(a)) >= 0.1 * vmax) bad[static_cast<std::size_t>(keep[a])] = true;
    }
  }
  for (Eigen::Index j = 0; j < p; ++j)
    if (bad[static_cast<std::size_t>(j)]) obs.undetermined.push_back(names[static_cast<std::size_t>(j)]);
  obs.ok = obs.undetermined.empty();
  if (!obs.ok)
    obs.condition_number = std::numeric_limits<double>::infinity();
  else
    obs.condition_number = proven ? std::numeric_limits<double>::quiet_NaN()
                                  : (lmin > 0.0 ? lmax / lmin : std::numeric_limits<double>::infinity());
  return obs;
}

Eigen::Matrix<double, 3, 2> tangent_basis(const Vec3& u) {
  const Vec3 a = std::abs(u.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
  const Vec3 e1 = (a - a.dot(u) * u).normalized();
  Eigen::Matrix<double, 3, 2> B;
  B.col(0) = e1;
  B.col(1) = u.cross(e1);
  return B;
}

Eigen::Matrix<double, 12, 12> linear_information(const Mat3& M, const std::vector<Vec3>& u,
                                                 const std::vector<Vec3>& w, double g, bool free_directions,
                                                 double prior_info) {
  // r = m − (g M u + b). Row i of J_θ is g uᵀ in columns 3i..3i+2 and 1 in column 9 + i, so
  // J_θᵀ W J_θ is written block by block; J_u = g M B(u) (3×2, B a tangent basis at u).
  Eigen::Matrix<double, 12, 12> H = Eigen::Matrix<double, 12, 12>::Zero();
  for (std::size_t k = 0; k < u.size(); ++k) {
    const Vec3& uk = u[k];
    const Vec3& wk = w[k];
    const Mat3 uuT = uk * uk.transpose();
    for (int i = 0; i < 3; ++i) {
      H.block<3, 3>(3 * i, 3 * i) += (g * g * wk(i)) * uuT;
      H.block<3, 1>(3 * i, 9 + i) += (g * wk(i)) * uk;
      H(9 + i, 9 + i) += wk(i);
    }
    if (free_directions) {
      // Eliminate the direction: H −= H_θu H_uu⁻¹ H_uθ.
      const Eigen::Matrix<double, 3, 2> Ju = g * M * tangent_basis(uk);
      const Eigen::Matrix<double, 3, 2> WJu = wk.asDiagonal() * Ju;
      Eigen::Matrix<double, 12, 2> Htu;
      for (int i = 0; i < 3; ++i) {
        Htu.block<3, 2>(3 * i, 0) = g * uk * WJu.row(i);
        Htu.row(9 + i) = WJu.row(i);
      }
      const Eigen::Matrix2d Huu = Ju.transpose() * WJu + prior_info * Eigen::Matrix2d::Identity();
      const Eigen::Matrix<double, 12, 2> Z = Htu * Huu.inverse();
      H.noalias() -= Z * Htu.transpose();
    }
  }
  // Only the upper M–b blocks were accumulated; mirror them.
  for (int i = 0; i < 3; ++i) H.block<1, 3>(9 + i, 3 * i) = H.block<3, 1>(3 * i, 9 + i).transpose();
  return 0.5 * (H + H.transpose());
}

Estimate base_estimate(const std::string& method, const CalibInput& in) {
  Estimate e;
  e.method = method;
  e.intervals = in.intervals;
  return e;
}

}  // namespace accelbench::calib::detail
