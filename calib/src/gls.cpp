// known_pose_gls and orientation_free_gls: the known-pose and orientation-free models fitted by
// generalised least squares under the noise model's covariance of the means (CalibInput::
// mean_covariance, one K×K matrix Σ_i per axis):
//
//   min Σ_i r_iᵀ Σ_i⁻¹ r_i,   r_i(k) = m_k,i − (g M u_k + b)_i
//
// Each axis is whitened by its Cholesky factor (Σ_i = L_i L_iᵀ, r ← L_i⁻¹ r). known_pose: per
// axis a linear problem in (M_i0..M_i2, b_i), covariance (A_iᵀ Σ_i⁻¹ A_i)⁻¹. orientation_free:
// U upper triangular and the directions u_k ∈ S² by Gauss–Newton from the white-noise fit, the
// covariance the inverse information with all 2K direction nuisances marginalised at once (Σ
// couples the intervals). Both are the maximum-likelihood estimators when Σ is the truth.
#include <Eigen/Dense>
#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "common.hpp"
#include "fit_diagnostics.hpp"

namespace accelbench::calib {

using detail::fmt;

namespace {

std::array<Eigen::LLT<Eigen::MatrixXd>, 3> whiteners(const std::string& method, const CalibInput& in) {
  if (!in.mean_covariance)
    throw Error(method +
                ": needs the noise model's covariance of the interval means (a scenario's sensor "
                "noise, or the record's own noise estimate); none was given");
  const auto K = static_cast<Eigen::Index>(in.poses.size());
  std::array<Eigen::LLT<Eigen::MatrixXd>, 3> L;
  for (int i = 0; i < 3; ++i) {
    const Eigen::MatrixXd& S = (*in.mean_covariance)[static_cast<std::size_t>(i)];
    if (S.rows() != K || S.cols() != K)
      throw Error(method + ": the covariance of the means of axis " + std::to_string(i) + " is " +
                  std::to_string(S.rows()) + "×" + std::to_string(S.cols()) + " for " + std::to_string(K) +
                  " poses");
    L[static_cast<std::size_t>(i)].compute(S);
    if (L[static_cast<std::size_t>(i)].info() != Eigen::Success || !S.allFinite())
      throw Error(method + ": the covariance of the means of axis " + std::to_string(i) +
                  " is not positive definite (noise-free axis?)");
  }
  return L;
}

void refuse_options(const std::string& method, const CalibInput& in) {
  if (in.robust_loss != RobustLoss::none || in.exclude_flagged)
    throw Error(method +
                ": a robust loss or exclude_flagged is not supported (the GLS fit trusts the noise "
                "model); use known_pose or orientation_free for disturbed poses");
  if (in.noise_from_residuals) throw Error(method + ": noise_from_residuals contradicts a given noise model");
}

constexpr int kUpperIdx[6] = {0, 1, 2, 4, 5, 8};  // U00 U01 U02 U11 U12 U22 in row-major M

}  // namespace

Estimate known_pose_gls(const CalibInput& in) {
  const std::string method = "known_pose_gls";
  detail::check_input(method, in, true, 4);
  refuse_options(method, in);
  const auto L = whiteners(method, in);
  const double g = in.gravity_mps2;
  const auto K = static_cast<Eigen::Index>(in.poses.size());
  const auto& ln = model::linear_names();
  Estimate e = detail::base_estimate(method, in);
  e.names.assign(ln.begin(), ln.end());
  e.values.resize(12);
  e.covariance = Eigen::MatrixXd::Zero(12, 12);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(12, 12);
  double chi2 = 0.0, rss = 0.0;
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd A(K, 4);
    Eigen::VectorXd y(K);
    for (Eigen::Index k = 0; k < K; ++k) {
      const PoseObservation& p = in.poses[static_cast<std::size_t>(k)];
      A.row(k) << g * p.up_B->transpose(), 1.0;
      y(k) = p.mean_mps2(i);
    }
    const auto& Li = L[static_cast<std::size_t>(i)].matrixL();
    const Eigen::MatrixXd Aw = Li.solve(A);
    const Eigen::VectorXd yw = Li.solve(y);
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(Aw);
    const Eigen::Vector4d x = qr.solve(yw);
    const Eigen::Matrix4d Ii = Aw.transpose() * Aw;
    const int idx[4] = {3 * i, 3 * i + 1, 3 * i + 2, 9 + i};
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) info(idx[a], idx[b]) = Ii(a, b);
    chi2 += (Aw * x - yw).squaredNorm();
    rss += (A * x - y).squaredNorm();
    e.values.segment<3>(3 * i) = x.head<3>();
    e.values(9 + i) = x(3);
  }
  Observability obs = detail::observability_of(info, e.names);
  if (!obs.ok)
    throw Error(method + ": the 12-parameter model is not determined: " + detail::join(obs.undetermined) +
                " undetermined (the pose directions do not span 3-D)");
  for (int i = 0; i < 3; ++i) {
    const int idx[4] = {3 * i, 3 * i + 1, 3 * i + 2, 9 + i};
    Eigen::Matrix4d Ii;
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) Ii(a, b) = info(idx[a], idx[b]);
    const Eigen::Matrix4d C = Ii.ldlt().solve(Eigen::Matrix4d::Identity());
    for (int a = 0; a < 4; ++a)
      for (int b = 0; b < 4; ++b) e.covariance(idx[a], idx[b]) = C(a, b);
  }
  e.chi2 = chi2;
  e.dof = static_cast<int>(3 * K) - 12;
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.observability = obs;
  e.linear = model::from_vector(e.values);
  e.linear_covariance = e.covariance;
  e.intrinsic = intrinsic_block(*e.linear, e.covariance);
  detail::set_goodness_of_fit(e, true);
  e.notes.push_back("generalised least squares under the noise model's covariance of the interval means");
  return e;
}

Estimate orientation_free_gls(const CalibInput& in) {
  const std::string method = "orientation_free_gls";
  detail::check_input(method, in, false, 10);
  refuse_options(method, in);
  const auto L = whiteners(method, in);
  const double g = in.gravity_mps2;
  const std::size_t K = in.poses.size();
  const auto Ki = static_cast<Eigen::Index>(K);

  // Start: the white-noise fit with each mean weighted by its own variance (the diagonal of Σ).
  CalibInput start = in;
  start.mean_covariance.reset();
  start.diagnostics = false;
  for (std::size_t k = 0; k < K; ++k) {
    auto& p = start.poses[k];
    p.samples = 1.0;
    for (int i = 0; i < 3; ++i)
      p.sd_mps2(i) = std::sqrt((*in.mean_covariance)[static_cast<std::size_t>(i)](
          static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(k)));
  }
  const Estimate e0 = orientation_free(start);
  Mat3 U = e0.linear->M;
  Vec3 b = e0.linear->b_mps2;
  std::vector<Vec3> u(K);
  for (std::size_t k = 0; k < K; ++k)
    u[k] = Vec3(U.triangularView<Eigen::Upper>().solve(Vec3(in.poses[k].mean_mps2 - b))).normalized();

  // Parameters: U upper (6), b (3), then 2 tangent steps per pose.
  const Eigen::Index P = 9 + 2 * Ki;
  std::vector<Eigen::Matrix<double, 3, 2>> T(K);
  const auto residuals = [&](const Mat3& Uc, const Vec3& bc, const std::vector<Vec3>& uc) {
    std::array<Eigen::VectorXd, 3> r;
    for (int i = 0; i < 3; ++i) {
      r[static_cast<std::size_t>(i)].resize(Ki);
      for (std::size_t k = 0; k < K; ++k)
        r[static_cast<std::size_t>(i)](static_cast<Eigen::Index>(k)) =
            in.poses[k].mean_mps2(i) - (g * Uc.row(i).dot(uc[k]) + bc(i));
      L[static_cast<std::size_t>(i)].matrixL().solveInPlace(r[static_cast<std::size_t>(i)]);
    }
    return r;
  };
  const auto cost_of = [](const std::array<Eigen::VectorXd, 3>& r) {
    return r[0].squaredNorm() + r[1].squaredNorm() + r[2].squaredNorm();
  };
  // Whitened Jacobian of the predictions (the residuals' is its negative) and the normal equations.
  Eigen::MatrixXd H(P, P);
  Eigen::VectorXd grad(P);
  const auto normal_equations = [&](const std::array<Eigen::VectorXd, 3>& r) {
    H.setZero();
    grad.setZero();
    for (std::size_t k = 0; k < K; ++k) T[k] = detail::tangent_basis(u[k]);
    for (int i = 0; i < 3; ++i) {
      Eigen::MatrixXd J = Eigen::MatrixXd::Zero(Ki, P);
      for (std::size_t k = 0; k < K; ++k) {
        const auto kk = static_cast<Eigen::Index>(k);
        for (int a = 0; a < 6; ++a)
          if (kUpperIdx[a] / 3 == i) J(kk, a) = g * u[k](kUpperIdx[a] % 3);
        J(kk, 6 + i) = 1.0;
        J.block(kk, 9 + 2 * kk, 1, 2) = g * U.row(i) * T[k];
      }
      const Eigen::MatrixXd W = L[static_cast<std::size_t>(i)].matrixL().solve(J);
      H.selfadjointView<Eigen::Lower>().rankUpdate(W.transpose());
      grad += W.transpose() * r[static_cast<std::size_t>(i)];
    }
    const Eigen::MatrixXd full = H.selfadjointView<Eigen::Lower>();
    H = full;
  };

  std::array<Eigen::VectorXd, 3> r = residuals(U, b, u);
  double cost = cost_of(r);
  int iterations = 0;
  bool converged = false;
  for (; iterations < in.max_iterations && !converged; ++iterations) {
    normal_equations(r);
    const Eigen::VectorXd step = H.ldlt().solve(grad);
    if (!step.allFinite())
      throw Error(method + ": the Gauss–Newton step is not finite: the data do not determine the model");
    // Halve the step until the cost does not rise (the white-noise start is close: rarely needed).
    double scale = 1.0;
    bool accepted = false;
    for (int h = 0; h < 30 && !accepted; ++h, scale *= 0.5) {
      Mat3 Un = U;
      for (int a = 0; a < 6; ++a) Un(kUpperIdx[a] / 3, kUpperIdx[a] % 3) += scale * step(a);
      const Vec3 bn = b + scale * step.segment<3>(6);
      std::vector<Vec3> un(K);
      for (std::size_t k = 0; k < K; ++k)
        un[k] = (u[k] + T[k] * (scale * step.segment<2>(9 + 2 * static_cast<Eigen::Index>(k)))).normalized();
      const auto rn = residuals(Un, bn, un);
      const double cn = cost_of(rn);
      if (cn <= cost) {
        accepted = true;
        const double drop = cost - cn;
        U = Un, b = bn, u = un, r = rn, cost = cn;
        converged = drop <= 1e-12 * std::max(1.0, cost);
      }
    }
    converged = converged || !accepted;  // no decrease along the step: at the minimum to rounding
  }
  if (!(U.diagonal().array() > 0.0).all())
    throw Error(method + ": the solve ended with a gain <= 0 (" + fmt(Vec3(U.diagonal())) +
                "): the data do not determine the model");

  // Covariance: the information at the solution, the 2K nuisances marginalised together.
  normal_equations(r);
  const Eigen::LLT<Eigen::MatrixXd> vv(H.bottomRightCorner(2 * Ki, 2 * Ki));
  if (vv.info() != Eigen::Success)
    throw Error(method + ": the pose directions are not determined (singular nuisance information)");
  const Eigen::MatrixXd Hvt = H.bottomLeftCorner(2 * Ki, 9);
  Eigen::MatrixXd I9 = H.topLeftCorner(9, 9) - Hvt.transpose() * vv.solve(Hvt);
  I9 = 0.5 * (I9 + I9.transpose()).eval();
  const std::vector<std::string> upper_names = {"M00", "M01", "M02", "M11", "M12", "M22", "b0", "b1", "b2"};
  const Observability obs9 = detail::observability_of(I9, upper_names);
  if (!obs9.ok)
    throw Error(method + ": the 9-parameter model is not determined: " + detail::join(obs9.undetermined) +
                " undetermined (the directions do not span the sphere enough)");
  const Eigen::MatrixXd C9 = I9.ldlt().solve(Eigen::MatrixXd::Identity(9, 9));
  Eigen::MatrixXd C12 = Eigen::MatrixXd::Zero(12, 12);
  const int idx[9] = {0, 1, 2, 4, 5, 8, 9, 10, 11};
  for (int a = 0; a < 9; ++a)
    for (int c = 0; c < 9; ++c) C12(idx[a], idx[c]) = C9(a, c);

  Estimate e = detail::base_estimate(method, in);
  model::LinearCalibration lc;
  lc.M = U.triangularView<Eigen::Upper>();
  lc.b_mps2 = b;
  e.linear = lc;
  e.linear_covariance = C12;
  e.intrinsic = intrinsic_block(lc, C12);
  e.names = e.intrinsic->names;
  e.values = e.intrinsic->values;
  e.covariance = e.intrinsic->covariance;
  e.observability = detail::observability_of(Eigen::MatrixXd(e.covariance.inverse()), e.names);
  e.chi2 = cost;
  e.dof = static_cast<int>(K) - 9;
  double rss = 0.0;
  for (std::size_t k = 0; k < K; ++k) rss += (in.poses[k].mean_mps2 - lc.forward(g * u[k])).squaredNorm();
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.iterations = iterations;
  detail::set_goodness_of_fit(e, true);
  e.notes.push_back("generalised least squares under the noise model's covariance of the interval means");
  e.notes.push_back(
      "linear = canonical frame: M upper triangular (sensor z = body z, sensor y in the body yz plane)");
  return e;
}

}  // namespace accelbench::calib
