// The Cholesky shortcut for well-conditioned information matrices: it proves what it claims, and
// skipping the eigen-decomposition changes nothing but the condition number left out.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/information.hpp"
#include "accelbench/model/rng.hpp"
#include "synth.hpp"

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

CalibInput table(const std::vector<Vec3>& dirs, bool diagnostics) {
  CalibInput in =
      test::noisy_table(model::linear_part(test::linear_sensor()), dirs, 1e-3 * test::kG, 500, 9, 0, true);
  in.diagnostics = diagnostics;
  return in;
}

std::string error_of(const std::string& method, const CalibInput& in) {
  try {
    estimate(method, in);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

// A fit without its diagnostics (as a study runs it) refuses the same schedules with the same
// message, gives the same estimate bit for bit, and leaves only the condition number out.
TEST(Information, WithoutTheDiagnosticsOnlyTheConditionNumberIsLeftOut) {
  std::vector<Vec3> plane;
  for (int k = 0; k < 8; ++k) plane.emplace_back(std::cos(0.785 * k), std::sin(0.785 * k), 0.0);
  for (const std::string method : {"known_pose", "orientation_free"}) {
    SCOPED_TRACE(method);
    EXPECT_EQ(error_of(method, table(plane, true)), error_of(method, table(plane, false)));
    EXPECT_THAT(error_of(method, table(plane, false)), ::testing::HasSubstr("undetermined"));
    CalibInput with = table(test::dodecahedron(), true), without = table(test::dodecahedron(), false);
    if (method == "orientation_free")
      for (CalibInput* in : {&with, &without})
        for (auto& p : in->poses) p.up_B.reset();
    const Estimate a = estimate(method, with), b = estimate(method, without);
    EXPECT_GT(a.observability.condition_number, 1.0);
    EXPECT_TRUE(std::isfinite(a.observability.condition_number));
    EXPECT_TRUE(std::isnan(b.observability.condition_number));
    EXPECT_TRUE(a.observability.ok && b.observability.ok);
    ASSERT_EQ(a.values.size(), b.values.size());
    for (Eigen::Index j = 0; j < a.values.size(); ++j) EXPECT_EQ(a.values(j), b.values(j)) << a.names[j];
    EXPECT_TRUE(a.covariance == b.covariance);
  }
}

}  // namespace
}  // namespace accelbench::calib
