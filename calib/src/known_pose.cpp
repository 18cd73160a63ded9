// known_pose: m_k = g M u_k + b with known directions, weighted least squares per axis row
// (Householder QR); with a robust loss, Ceres on the same residuals with the directions held.
#include <Eigen/Dense>
#include <Eigen/SVD>

#include "accelbench/calib/normalisation.hpp"
#include "ceres_common.hpp"
#include "common.hpp"
#include "fit_diagnostics.hpp"
#include "free_fit.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

namespace {

// What a set of directions lacks for the 12-parameter affine model.
std::string known_pose_geometry(const std::vector<Vec3>& u, Vec3* normal) {
  Vec3 mean = Vec3::Zero();
  for (const Vec3& x : u) mean += x;
  mean /= static_cast<double>(u.size());
  Eigen::Matrix3Xd C(3, static_cast<Eigen::Index>(u.size()));
  for (std::size_t k = 0; k < u.size(); ++k) C.col(static_cast<Eigen::Index>(k)) = u[k] - mean;
  Eigen::JacobiSVD<Eigen::Matrix3Xd> svd(C, Eigen::ComputeFullU);
  const Eigen::Vector3d s = svd.singularValues();
  const double tol = 1e-6 * std::max(1.0, s(0));
  *normal = svd.matrixU().col(2);
  if (u.size() < 4)
    return "only " + std::to_string(u.size()) + " poses; at least 4 not in one plane are needed";
  if (s(0) <= tol) return "all poses share one direction " + detail::fmt(mean);
  if (s(1) <= tol)
    return "the pose directions lie on one line (along " + detail::fmt(Vec3(svd.matrixU().col(0))) +
           "): only the response along it is seen";
  if (s(2) <= tol)
    return "the pose directions lie in one plane (normal " + detail::fmt(*normal) +
           " in body axes): the response along the normal cannot be told from the bias; add poses out of "
           "that plane";
  return "the poses are nearly degenerate";
}

// The robust solve: Ceres on r = √w ∘ (m − (g M u + b)) with u held, from the least-squares values.
Eigen::VectorXd robust_solve(const CalibInput& in, const std::vector<Vec3>& u, const std::vector<Vec3>& w,
                             const Eigen::VectorXd& start, int* iterations) {
  double Mv[9], bv[3];
  for (int a = 0; a < 9; ++a) Mv[a] = start(a);
  for (int i = 0; i < 3; ++i) bv[i] = start(9 + i);
  std::vector<std::array<double, 3>> uv(u.size());
  ceres::Problem problem;
  for (std::size_t k = 0; k < u.size(); ++k) {
    uv[k] = {u[k](0), u[k](1), u[k](2)};
    problem.AddResidualBlock(detail::linear_cost(in.poses[k].mean_mps2, w[k].cwiseSqrt(), in.gravity_mps2),
                             detail::robust_loss(in), Mv, bv, uv[k].data());
    problem.SetParameterBlockConstant(uv[k].data());
  }
  ceres::Solver::Options o = detail::solver_options(in);
  o.linear_solver_type = ceres::DENSE_QR;
  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  double all[12];
  std::copy(Mv, Mv + 9, all);
  std::copy(bv, bv + 3, all + 9);
  detail::check_summary("known_pose", summary, all, 12);
  *iterations = static_cast<int>(summary.iterations.size());
  return Eigen::Map<Eigen::VectorXd>(all, 12);
}

Estimate known_pose_fit(const CalibInput& original) {
  const std::string method = "known_pose";
  detail::check_input(method, original, true, 1);
  const Normalisation nz = solver_normalisation(original.poses, original.gravity_mps2);
  const CalibInput in = nz.apply(original);
  const double g = in.gravity_mps2;
  const std::size_t K = in.poses.size();
  const std::vector<Vec3> w = detail::weights(method, in);
  std::vector<Vec3> u(K);
  for (std::size_t k = 0; k < K; ++k) u[k] = *in.poses[k].up_B;
  const auto& ln = model::linear_names();
  const std::vector<std::string> names(ln.begin(), ln.end());

  // Observability before solving (the information of the known-direction model).
  const Eigen::Matrix<double, 12, 12> H = detail::linear_information(Mat3::Identity(), u, w, g, false, 0.0);
  Observability obs = detail::observability_of(H, names, 1e-10, in.diagnostics);
  if (!obs.ok || K < 4) {
    Vec3 normal;
    obs.ok = false;
    if (obs.undetermined.empty()) obs.undetermined = names;
    obs.reason = known_pose_geometry(u, &normal);
    throw Error(method + ": the 12-parameter model is not determined: " + join(obs.undetermined) +
                " undetermined; " + obs.reason);
  }
  if (in.noise_from_residuals && K <= 4)
    throw Error(method + ": noise_from_residuals with " + std::to_string(K) +
                " poses leaves no residual freedom (need at least 5 poses)");

  Estimate e = detail::base_estimate(method, in);
  e.names = names;
  e.values.resize(12);
  e.covariance = Eigen::MatrixXd::Zero(12, 12);
  double rss = 0.0, chi2 = 0.0;
  Vec3 sigma_hat = Vec3::Ones();  // per-axis noise sd when estimated from the residuals
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd A(static_cast<Eigen::Index>(K), 4);
    Eigen::VectorXd y(static_cast<Eigen::Index>(K));
    for (std::size_t k = 0; k < K; ++k) {
      const double sw = std::sqrt(w[k](i));
      const auto r = static_cast<Eigen::Index>(k);
      A.row(r) << sw * g * u[k].transpose(), sw;
      y(r) = sw * in.poses[k].mean_mps2(i);
    }
    Eigen::HouseholderQR<Eigen::MatrixXd> qr(A);
    const Eigen::Vector4d x = qr.solve(y);
    const Eigen::Matrix4d R = qr.matrixQR().topLeftCorner<4, 4>().triangularView<Eigen::Upper>();
    const Eigen::Matrix4d Rinv = R.triangularView<Eigen::Upper>().solve(Eigen::Matrix4d::Identity());
    Eigen::Matrix4d C = Rinv * Rinv.transpose();  // (AᵀA)⁻¹
    const double chi2_i = (A * x - y).squaredNorm();
    chi2 += chi2_i;
    for (std::size_t k = 0; k < K; ++k) {
      const double r = in.poses[k].mean_mps2(i) - (g * u[k].dot(x.head<3>()) + x(3));
      rss += r * r;
    }
    if (in.noise_from_residuals) {
      C *= chi2_i / static_cast<double>(K - 4);
      sigma_hat(i) = std::sqrt(chi2_i / static_cast<double>(K - 4));
    }
    e.values.segment<3>(3 * i) = x.head<3>();
    e.values(9 + i) = x(3);
    const int idx[4] = {3 * i, 3 * i + 1, 3 * i + 2, 9 + i};
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) e.covariance(idx[a], idx[b]) = C(a, b);
  }
  e.chi2 = chi2;
  e.dof = static_cast<int>(3 * K) - 12;
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.observability = obs;

  // A robust loss: the same residuals through Ceres; each pose keeps the weight ρ'(‖r‖²) in the
  // covariance.
  const bool robust = in.robust_loss != RobustLoss::none;
  std::vector<double> rho(K, 1.0);
  if (robust) {
    e.values = robust_solve(in, u, w, e.values, &e.iterations);
    const model::LinearCalibration lc = model::from_vector(e.values);
    std::vector<Vec3> wc = w;
    rss = chi2 = 0.0;
    for (std::size_t k = 0; k < K; ++k) {
      const Vec3 d = in.poses[k].mean_mps2 - lc.forward(g * u[k]);
      const double s = w[k].cwiseSqrt().cwiseProduct(d).squaredNorm();
      rho[k] = detail::robust_weight(in, s);
      wc[k] = w[k] * rho[k];
      chi2 += s;
      rss += d.squaredNorm();
    }
    e.chi2 = chi2;
    e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
    const Eigen::Matrix<double, 12, 12> Hc =
        detail::linear_information(Mat3::Identity(), u, wc, g, false, 0.0);
    e.covariance = Hc.ldlt().solve(Eigen::Matrix<double, 12, 12>::Identity());
    if (in.noise_from_residuals) {
      Eigen::VectorXd f(12);
      for (int j = 0; j < 12; ++j) f(j) = sigma_hat(j < 9 ? j / 3 : j - 9);
      e.covariance = f.asDiagonal() * e.covariance * f.asDiagonal();
    }
  }
  e.linear = model::from_vector(e.values);
  e.linear_covariance = e.covariance;
  e.intrinsic = intrinsic_block(*e.linear, e.covariance);
  if (in.noise_from_residuals)
    e.notes.push_back("noise estimated per axis from the residuals (RSS_i / (K - 4))");

  detail::set_goodness_of_fit(e, !in.noise_from_residuals);
  if (in.diagnostics || in.exclude_flagged) {
    detail::LinearisedFit lin;
    lin.names = names;
    lin.G = Eigen::MatrixXd::Identity(12, 12);
    bool timed = true;
    for (const auto& p : in.poses) timed = timed && p.t_ns.has_value();
    for (std::size_t k = 0; k < K; ++k) {
      const Vec3 sw = w[k].cwiseSqrt().cwiseQuotient(sigma_hat);
      const MeanJacobians J = mean_jacobians(e.linear->M, u[k], sw, g);
      Eigen::Matrix<double, 3, Eigen::Dynamic> X(3, 12);
      X << J.dM, J.db;
      lin.X.push_back(X);
      lin.Xu.emplace_back(3, 0);
      lin.r.push_back(sw.cwiseProduct(in.poses[k].mean_mps2 - e.linear->forward(g * u[k])));
      lin.u.push_back(u[k]);
      lin.sqrt_w.push_back(sw);
      lin.t.push_back(timed ? units::ns_to_s(*in.poses[k].t_ns) : static_cast<double>(k));
      lin.pose.push_back(k);
    }
    detail::diagnose(e, lin, !in.noise_from_residuals);
  }
  detail::finish_fit(e, in, robust, rho, nz);
  return e;
}

}  // namespace

Estimate known_pose(const CalibInput& in) {
  return in.exclude_flagged ? detail::with_exclusion(known_pose_fit, in) : known_pose_fit(in);
}

}  // namespace accelbench::calib
