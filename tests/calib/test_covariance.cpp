// The orientation_free covariance (Schur complement over the unknown directions) equals the
// corresponding block of the inverse of the full information matrix over all 9 + 2K unknowns,
// built here from a numerical Jacobian.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "accelbench/calib/calibrate.hpp"
#include "support/normal_draws.hpp"
#include "synth.hpp"

namespace accelbench::calib {
namespace {

using test::kG;

TEST(Covariance, OrientationFreeMarginalisesTheDirections) {
  const auto dirs = test::fibonacci(15);
  const model::LinearCalibration truth = model::linear_part(test::linear_sensor());
  model::RandomStream rng(5, 0, "cov");
  CalibInput in;
  for (const Vec3& u : dirs) {
    PoseObservation p;
    p.samples = 300;
    p.sd_mps2 = Vec3(1e-3, 2e-3, 1.5e-3) * kG;
    p.mean_mps2 = truth.forward(kG * u);
    for (int i = 0; i < 3; ++i) p.mean_mps2(i) += p.sd_mps2(i) / std::sqrt(p.samples) * rng.normal();
    in.poses.push_back(p);
  }
  const Estimate e = orientation_free(in);
  const Mat3 U = e.linear->M;
  const Vec3 b = e.linear->b_mps2;
  const auto K = static_cast<Eigen::Index>(dirs.size());
  // Unknowns: U00 U01 U02 U11 U12 U22, b (9), then per pose two spherical angles.
  const int idx[6][2] = {{0, 0}, {0, 1}, {0, 2}, {1, 1}, {1, 2}, {2, 2}};
  Eigen::VectorXd x(9 + 2 * K);
  for (int a = 0; a < 6; ++a) x(a) = U(idx[a][0], idx[a][1]);
  x.segment<3>(6) = b;
  const Mat3 Uinv = U.inverse();
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec3 d = (Uinv * (in.poses[static_cast<std::size_t>(k)].mean_mps2 - b)).normalized();
    x(9 + 2 * k) = std::acos(d.z());
    x(9 + 2 * k + 1) = std::atan2(d.y(), d.x());
  }
  auto residuals = [&](const Eigen::VectorXd& p) {
    Mat3 Up = Mat3::Zero();
    for (int a = 0; a < 6; ++a) Up(idx[a][0], idx[a][1]) = p(a);
    Eigen::VectorXd r(3 * K);
    for (Eigen::Index k = 0; k < K; ++k) {
      const double th = p(9 + 2 * k), ph = p(9 + 2 * k + 1);
      const Vec3 u(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      const auto& o = in.poses[static_cast<std::size_t>(k)];
      const Vec3 sw = (o.samples / o.sd_mps2.array().square()).sqrt().matrix();
      r.segment<3>(3 * k) = sw.cwiseProduct(o.mean_mps2 - (kG * Up * u + p.segment<3>(6)));
    }
    return r;
  };
  Eigen::MatrixXd J(3 * K, x.size());
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const double h = 1e-6 * std::max(1.0, std::abs(x(j)));
    Eigen::VectorXd xp = x, xm = x;
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (residuals(xp) - residuals(xm)) / (2 * h);
  }
  const Eigen::MatrixXd full = (J.transpose() * J).inverse().topLeftCorner(9, 9);
  // Map to the intrinsic set with the estimator's own Jacobian.
  const Eigen::Matrix<double, 9, 12> Ji = intrinsic_jacobian(*e.linear);
  Eigen::Matrix<double, 9, 9> Ju;
  const int col[9] = {0, 1, 2, 4, 5, 8, 9, 10, 11};
  for (int a = 0; a < 9; ++a) Ju.col(a) = Ji.col(col[a]);
  const Eigen::MatrixXd expect = Ju * full * Ju.transpose();
  // The directions here are U⁻¹(m − b) normalised, not the fitted ones: they differ at the noise
  // level (~1e-4 relative), which is the tolerance on the standard errors.
  for (int j = 0; j < 9; ++j)
    EXPECT_NEAR(e.std_errors()(j), std::sqrt(expect(j, j)), 2e-3 * std::sqrt(expect(j, j)))
        << e.names[static_cast<std::size_t>(j)];
}

TEST(Covariance, IntrinsicJacobianMatchesCentralDifferences) {
  // ∂(intrinsic)/∂(M row-major, b) of calibrate.hpp against central differences of
  // model::intrinsic_of, at misaligned triads with gains off 1 and axes up to ~20° off
  // orthogonal. h = 1e-6: truncation h²·∂³ ≈ 1e-12, rounding ε/h ≈ 1e-10; tolerance 1e-8
  // against entries of order 1. Caught when broken: the angle row's denominator ‖a‖ sinθ
  // replaced by sinθ (wrong by the gain, ~5 %), the cosθ â term dropped, the b̂/â roles of the
  // second block swapped, gain_i's row r̂_i replaced by r_i.
  model::RandomStream rng(5, 1, "intrinsic-jacobian");
  for (int trial = 0; trial < 20; ++trial) {
    model::LinearCalibration c;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) c.M(i, j) = (i == j ? 1.0 : 0.0) + 0.15 * rng.normal();
    c.b_mps2 = accelbench::test::normal_vec3(rng);
    const Eigen::Matrix<double, 9, 12> J = intrinsic_jacobian(c);
    const double h = 1e-6;
    for (int p = 0; p < 12; ++p) {
      model::LinearCalibration cp = c, cm = c;
      if (p < 9) {
        cp.M(p / 3, p % 3) += h;
        cm.M(p / 3, p % 3) -= h;
      } else {
        cp.b_mps2(p - 9) += h;
        cm.b_mps2(p - 9) -= h;
      }
      const Eigen::Matrix<double, 9, 1> col =
          (model::intrinsic_of(cp).vector() - model::intrinsic_of(cm).vector()) / (2 * h);
      for (int q = 0; q < 9; ++q)
        EXPECT_NEAR(J(q, p), col(q), 1e-8)
            << "trial " << trial << " d" << model::Intrinsic::names()[q] << "/d" << model::linear_names()[p];
    }
  }
}

}  // namespace
}  // namespace accelbench::calib
