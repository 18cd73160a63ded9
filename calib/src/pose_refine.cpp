// pose_refine: known_pose with each direction free on ceres::SphereManifold under a prior from
// the table's positioning error; the directions are marginalised (Schur complement) in the
// covariance.
#include <ceres/manifold.h>

#include <Eigen/Dense>

#include "accelbench/calib/normalisation.hpp"
#include "ceres_common.hpp"
#include "common.hpp"
#include "fit_diagnostics.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

Estimate pose_refine(const CalibInput& original) {
  const std::string method = "pose_refine";
  detail::check_input(method, original, true, 1);
  if (!(original.pose_sd_rad > 0.0) || !std::isfinite(original.pose_sd_rad))
    throw Error(
        method + ": pose_sd_rad = " + fmt(original.pose_sd_rad) +
        ", expected the table's positioning error (rms tilt angle, rad) > 0; with exact poses use "
        "known_pose. "
        "Without this prior the rotation of the whole triad in the body (3 degrees of freedom of M) is "
        "undetermined");
  const Normalisation nz = solver_normalisation(original.poses, original.gravity_mps2);
  const CalibInput in = nz.apply(original);
  const double g = in.gravity_mps2;
  const std::size_t K = in.poses.size();
  const std::vector<Vec3> w = detail::weights(method, in);
  const auto& ln = model::linear_names();
  const std::vector<std::string> names(ln.begin(), ln.end());
  // Prior per tangent direction: the rms tilt angle spreads over two directions.
  const double sd_tangent = in.pose_sd_rad / std::sqrt(2.0);
  const double prior_info = 1.0 / (sd_tangent * sd_tangent);

  // Start from known_pose at the nominal directions (also its observability check).
  CalibInput start = in;
  start.robust_loss = RobustLoss::none;
  start.exclude_flagged = false;
  const Estimate kp = known_pose(start);
  Mat3 M = kp.linear->M;
  std::vector<Vec3> u(K);
  for (std::size_t k = 0; k < K; ++k) u[k] = *in.poses[k].up_B;
  {
    const Eigen::Matrix<double, 12, 12> H = detail::linear_information(M, u, w, g, true, prior_info);
    const Observability obs = detail::observability_of(Eigen::MatrixXd(H), names);
    if (!obs.ok)
      throw Error(method + ": " + join(obs.undetermined) +
                  " undetermined once the pose directions are free within the prior (pose_sd_rad = " +
                  fmt(in.pose_sd_rad) + "): the poses do not pin the triad's orientation");
  }

  double Mv[9], bv[3];
  for (int a = 0; a < 9; ++a) Mv[a] = M(a / 3, a % 3);
  for (int i = 0; i < 3; ++i) bv[i] = kp.linear->b_mps2(i);
  std::vector<std::array<double, 3>> uv(K);
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::SphereManifold<3> sphere;
  for (std::size_t k = 0; k < K; ++k) {
    uv[k] = {u[k](0), u[k](1), u[k](2)};
    problem.AddResidualBlock(detail::linear_cost(in.poses[k].mean_mps2, w[k].cwiseSqrt(), g), nullptr, Mv, bv,
                             uv[k].data());
    problem.AddResidualBlock(detail::prior_cost(u[k], 1.0 / sd_tangent), nullptr, uv[k].data());
    problem.SetManifold(uv[k].data(), &sphere);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(detail::solver_options(in), &problem, &summary);
  double all[12];
  std::copy(Mv, Mv + 9, all);
  std::copy(bv, bv + 3, all + 9);
  detail::check_summary(method, summary, all, 12);

  model::LinearCalibration lc;
  for (int a = 0; a < 9; ++a) lc.M(a / 3, a % 3) = Mv[a];
  lc.b_mps2 = Vec3(bv[0], bv[1], bv[2]);
  for (std::size_t k = 0; k < K; ++k) u[k] = Vec3(uv[k][0], uv[k][1], uv[k][2]);
  const Eigen::Matrix<double, 12, 12> H = detail::linear_information(lc.M, u, w, g, true, prior_info);
  Estimate e = detail::base_estimate(method, in);
  e.names = names;
  e.values = model::to_vector(lc);
  Eigen::MatrixXd C = H.ldlt().solve(Eigen::Matrix<double, 12, 12>::Identity());
  double rss = 0.0;
  for (std::size_t k = 0; k < K; ++k) rss += (in.poses[k].mean_mps2 - lc.forward(g * u[k])).squaredNorm();
  e.chi2 = 2.0 * summary.final_cost;
  e.dof = static_cast<int>(3 * K) - 12;
  if (in.noise_from_residuals) {
    if (e.dof <= 0) throw Error(method + ": noise_from_residuals leaves no residual freedom");
    C *= e.chi2 / e.dof;
  }
  e.covariance = C;
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.iterations = static_cast<int>(summary.iterations.size());
  e.linear = lc;
  e.linear_covariance = C;
  e.intrinsic = intrinsic_block(lc, C);
  e.observability = detail::observability_of(C.inverse(), names);
  e.notes.push_back("pose directions refined on S^2 with a prior of sd " + fmt(sd_tangent) +
                    " rad per tangent direction (pose_sd_rad / sqrt 2); the prior fixes the gauge M -> M R");
  // χ² includes the priors' terms (dof counts the 3K mean components against 12 parameters).
  detail::set_goodness_of_fit(e, !in.noise_from_residuals);
  nz.restore(e);
  return e;
}

}  // namespace accelbench::calib
