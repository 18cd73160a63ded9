#include "free_solve.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace accelbench::calib::detail {

namespace {

using Vec9 = Eigen::Matrix<double, 9, 1>;
using Mat9 = Eigen::Matrix<double, 9, 9>;
using Mat32 = Eigen::Matrix<double, 3, 2>;
using Mat92 = Eigen::Matrix<double, 9, 2>;

constexpr int kHeld[3] = {1, 2, 4};  // U01, U02, U12: held at 0 for bias_gain

Mat3 upper(const Vec9& x) {
  Mat3 U;
  U << x(0), x(1), x(2), 0.0, x(3), x(4), 0.0, 0.0, x(5);
  return U;
}

/// r_k = √w_k ∘ (m_k − (g U u_k + b)) at x = (U6, b): TriangularMeanResidual's value, written
/// with the products the recorded outputs were computed with.
Vec3 residual(const FreeProblem& p, const Vec9& x, const Vec3& uk, std::size_t k) {
  return p.sqrt_w[k].cwiseProduct(p.m[k] - (p.g * upper(x) * uk + x.tail<3>()));
}

/// ½ Σ ρ(‖r_k‖²) at x = (U6, b) and directions u.
double cost_at(const FreeProblem& p, const Vec9& x, const std::vector<Vec3>& u) {
  double c = 0.0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double s = residual(p, x, u[k], k).squaredNorm();
    if (p.loss) {
      double rho[3];
      p.loss->Evaluate(s, rho);
      c += rho[0];
    } else {
      c += s;
    }
  }
  return 0.5 * c;
}

/// The reweighted normal equations at (x, u): A δx + Σ E_k δu_k = −gx, E_kᵀ δx + D_k δu_k = −gu_k.
struct Normal {
  Mat9 A = Mat9::Zero();
  Vec9 gx = Vec9::Zero();
  std::vector<Mat92> E;
  std::vector<Eigen::Matrix2d> D;
  std::vector<Eigen::Vector2d> gu;
  std::vector<Mat32> B;               // tangent basis of each u_k
  std::vector<Eigen::Matrix2d> Dinv;  // scratch of damped_step: the damped D_k⁻¹
};

void linearise(const FreeProblem& p, const Vec9& x, const std::vector<Vec3>& u, Normal& n) {
  const std::size_t K = u.size();
  const Mat3 U = upper(x);
  n.A.setZero();
  n.gx.setZero();
  n.E.resize(K);
  n.D.resize(K);
  n.gu.resize(K);
  n.B.resize(K);
  for (std::size_t k = 0; k < K; ++k) {
    const Vec3& sw = p.sqrt_w[k];
    const Vec3& uk = u[k];
    Vec3 r = residual(p, x, uk, k);
    double scale = 1.0;  // √ρ'(s): the step's weight of this pose
    if (p.loss) {
      double rho[3];
      p.loss->Evaluate(r.squaredNorm(), rho);
      scale = std::sqrt(std::max(rho[1], 0.0));
    }
    r *= scale;
    // ∂r/∂(U6, b): row i holds −√w_i g u_j at U_ij and −√w_i at b_i.
    Eigen::Matrix<double, 3, 9> Jx = Eigen::Matrix<double, 3, 9>::Zero();
    const double gs0 = -scale * sw(0) * p.g, gs1 = -scale * sw(1) * p.g, gs2 = -scale * sw(2) * p.g;
    Jx(0, 0) = gs0 * uk(0);
    Jx(0, 1) = gs0 * uk(1);
    Jx(0, 2) = gs0 * uk(2);
    Jx(1, 3) = gs1 * uk(1);
    Jx(1, 4) = gs1 * uk(2);
    Jx(2, 5) = gs2 * uk(2);
    Jx(0, 6) = -scale * sw(0);
    Jx(1, 7) = -scale * sw(1);
    Jx(2, 8) = -scale * sw(2);
    if (p.diagonal)
      for (int a : kHeld) Jx.col(a).setZero();
    n.B[k] = tangent_basis(uk);
    const Mat32 Ju = -scale * (sw.asDiagonal() * (p.g * U * n.B[k]));
    n.A.noalias() += Jx.transpose() * Jx;
    n.gx.noalias() += Jx.transpose() * r;
    n.E[k].noalias() = Jx.transpose() * Ju;
    n.D[k].noalias() = Ju.transpose() * Ju;
    n.gu[k].noalias() = Ju.transpose() * r;
  }
  if (p.diagonal)
    for (int a : kHeld) n.A(a, a) = 1.0;  // their rows are zero: δ = 0
}

/// The damped step (Marquardt: μ times the diagonal added) by the Schur complement of the
/// directions. False when the reduced system is not positive definite.
bool damped_step(Normal& n, double mu, Vec9& dx, std::vector<Eigen::Vector2d>& du) {
  const std::size_t K = n.D.size();
  Mat9 S = n.A;
  S.diagonal() += mu * n.A.diagonal();
  Vec9 rhs = -n.gx;
  std::vector<Eigen::Matrix2d>& Dinv = n.Dinv;
  Dinv.resize(K);
  for (std::size_t k = 0; k < K; ++k) {
    Eigen::Matrix2d D = n.D[k];
    D.diagonal() += mu * n.D[k].diagonal();
    const double det = D.determinant();
    if (!(det > 0.0)) return false;
    Dinv[k] = D.inverse();
    const Mat92 EDinv = n.E[k] * Dinv[k];
    S.noalias() -= EDinv * n.E[k].transpose();
    rhs.noalias() += EDinv * n.gu[k];
  }
  const Eigen::LDLT<Mat9> ldlt(S);
  if (ldlt.info() != Eigen::Success || !(ldlt.vectorD().array() > 0.0).all()) return false;
  dx = ldlt.solve(rhs);
  du.resize(K);
  for (std::size_t k = 0; k < K; ++k) du[k] = -Dinv[k] * (n.gu[k] + n.E[k].transpose() * dx);
  return dx.allFinite();
}

}  // namespace

FreeSolution solve_free(const FreeProblem& p, double U6[6], Vec3& b, std::vector<Vec3>& u) {
  const std::size_t K = u.size();
  Vec9 x;
  x << U6[0], U6[1], U6[2], U6[3], U6[4], U6[5], b;
  FreeSolution sol;
  sol.iterations = 1;
  double cost = cost_at(p, x, u);
  if (!std::isfinite(cost)) {
    sol.message = "the cost at the start is not finite";
    return sol;
  }
  Normal n;
  linearise(p, x, u, n);
  double mu = 1e-4, nu = 2.0;  // Nielsen's schedule for the damping
  Vec9 dx;
  std::vector<Eigen::Vector2d> du;
  std::vector<Vec3> u_new(K);
  for (int it = 0; it < p.max_iterations; ++it) {
    ++sol.iterations;
    if (!damped_step(n, mu, dx, du)) {
      mu *= nu;
      nu *= 2.0;
      if (!(mu < 1e32)) {
        sol.message = "the damped normal equations stayed singular";
        break;
      }
      continue;
    }
    // Parameter tolerance: the step is 1e-12 of the parameters (directions included).
    double step2 = dx.squaredNorm(), norm2 = x.squaredNorm() + static_cast<double>(K);
    for (const auto& d : du) step2 += d.squaredNorm();
    if (std::sqrt(step2) <= 1e-12 * (std::sqrt(norm2) + 1e-12)) {
      sol.converged = true;
      sol.message = "parameter tolerance reached";
      break;
    }
    const Vec9 x_new = x + dx;
    for (std::size_t k = 0; k < K; ++k) u_new[k] = (u[k] + n.B[k] * du[k]).normalized();
    const double cost_new = cost_at(p, x_new, u_new);
    // Predicted decrease of the linearised cost: ½ δᵀ(μ diag δ − g).
    double predicted = 0.5 * dx.dot(mu * n.A.diagonal().cwiseProduct(dx) - n.gx);
    for (std::size_t k = 0; k < K; ++k)
      predicted += 0.5 * du[k].dot(mu * n.D[k].diagonal().cwiseProduct(du[k]) - n.gu[k]);
    const double gain = predicted > 0.0 ? (cost - cost_new) / predicted : -1.0;
    if (std::isfinite(cost_new) && cost_new <= cost && gain > 0.0) {
      const double change = cost - cost_new;
      x = x_new;
      u.swap(u_new);
      cost = cost_new;
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * gain - 1.0, 3));
      nu = 2.0;
      if (change <= 1e-12 * cost) {
        sol.converged = true;
        sol.message = "function tolerance reached";
        break;
      }
      linearise(p, x, u, n);
    } else {
      mu *= nu;
      nu *= 2.0;
    }
  }
  if (!sol.converged && sol.message.empty())
    sol.message =
        "no convergence: the maximum number of iterations (" + std::to_string(p.max_iterations) + ") reached";
  sol.cost = cost;
  for (int a = 0; a < 6; ++a) U6[a] = x(a);
  b = x.tail<3>();
  return sol;
}

}  // namespace accelbench::calib::detail
