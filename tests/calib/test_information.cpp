// The Cholesky shortcut for well-conditioned information matrices proves what it claims
// (test_observability.cpp: fits that use it differ only by the condition number left out).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "accelbench/calib/information.hpp"
#include "accelbench/model/rng.hpp"

namespace accelbench::calib {
namespace {

// A random symmetric matrix with eigenvalues spread log-uniformly over [1/kappa, 1], scaled to
// unit diagonal.
Eigen::MatrixXd scaled_with_condition(int q, double kappa, model::RandomStream& r) {
  Eigen::MatrixXd G(q, q);
  for (int i = 0; i < q; ++i)
    for (int j = 0; j < q; ++j) G(i, j) = r.normal();
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(G);
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd lambda(q);
  for (int i = 0; i < q; ++i) lambda(i) = std::pow(kappa, -static_cast<double>(i) / (q - 1));
  const Eigen::MatrixXd A = Q * lambda.asDiagonal() * Q.transpose();
  const Eigen::VectorXd s = A.diagonal().cwiseSqrt().cwiseInverse();
  return s.asDiagonal() * A * s.asDiagonal();
}

// Whenever it answers, every eigenvalue is above rel_tol · λmax and the inverse is the matrix's;
// it answers for every well-conditioned one (κ ≤ 1e6 here, far inside the bound of q / rel_tol)
// and for none whose λmin is below rel_tol · λmax.
TEST(Information, TheCholeskyShortcutProvesWhatItClaims) {
  model::RandomStream r(5, 0, "information");
  const double rel_tol = 1e-10;
  int answered = 0;
  for (int q : {3, 9, 12, 30})
    for (double kappa : {1.0, 1e2, 1e6, 1e9, 1e11, 1e13, 1e16})
      for (int rep = 0; rep < 20; ++rep) {
        const Eigen::MatrixXd S = scaled_with_condition(q, kappa, r);
        const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
        const double lmin = es.eigenvalues().minCoeff(), lmax = es.eigenvalues().maxCoeff();
        const auto inv = inverse_if_well_conditioned(S, rel_tol);
        if (kappa <= 1e6) {
          EXPECT_TRUE(inv.has_value()) << q << " " << kappa;
        }
        if (!inv) continue;
        ++answered;
        EXPECT_GT(lmin, rel_tol * lmax) << q << " " << kappa;
        // The eigen-decomposition's inverse, which it replaces, to the last digits κ·ε allow.
        const Eigen::MatrixXd by_eigen =
            es.eigenvectors() * es.eigenvalues().cwiseInverse().asDiagonal() * es.eigenvectors().transpose();
        EXPECT_LT((*inv - by_eigen).cwiseAbs().maxCoeff(),
                  1e-14 * q * (lmax / lmin) * by_eigen.cwiseAbs().maxCoeff())
            << q << " " << kappa;
        const Eigen::MatrixXd I = S * *inv;
        // Backward-stable Cholesky: the residual of S S⁻¹ grows like κ · ε.
        EXPECT_LT((I - Eigen::MatrixXd::Identity(q, q)).cwiseAbs().maxCoeff(), 1e-14 * q * lmax / lmin)
            << q << " " << kappa;
      }
  EXPECT_GE(answered, 4 * 3 * 20);
  // Not positive definite, empty, not square: no answer.
  Eigen::MatrixXd N = Eigen::MatrixXd::Identity(3, 3);
  N(0, 1) = N(1, 0) = 1.5;
  EXPECT_FALSE(inverse_if_well_conditioned(N, rel_tol));
  EXPECT_FALSE(inverse_if_well_conditioned(Eigen::MatrixXd(0, 0), rel_tol));
  EXPECT_FALSE(inverse_if_well_conditioned(Eigen::MatrixXd::Identity(3, 4), rel_tol));
}

}  // namespace
}  // namespace accelbench::calib
