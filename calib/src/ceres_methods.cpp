// Estimators solved with Ceres: orientation_free (unknown directions) and pose_refine (known
// directions refined under a prior). Both fit interval means m_k = g M u_k + b with u_k ∈ S² on
// ceres::SphereManifold and marginalise the directions (Schur complement) in the covariance.
#include <ceres/ceres.h>
#include <ceres/covariance.h>
#include <ceres/manifold.h>

#include <Eigen/Dense>
#include <Eigen/SVD>

#include "common.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

namespace {

/// r = √w ∘ (m − (g U u + b)), U upper triangular from its 6 entries (U00 U01 U02 U11 U12 U22).
struct TriangularResidual {
  TriangularResidual(const Vec3& m, const Vec3& sqrt_w, double g) : m_(m), sqrt_w_(sqrt_w), g_(g) {}
  template <typename T>
  bool operator()(const T* U, const T* b, const T* u, T* r) const {
    const T p0 = U[0] * u[0] + U[1] * u[1] + U[2] * u[2];
    const T p1 = U[3] * u[1] + U[4] * u[2];
    const T p2 = U[5] * u[2];
    r[0] = sqrt_w_(0) * (m_(0) - (g_ * p0 + b[0]));
    r[1] = sqrt_w_(1) * (m_(1) - (g_ * p1 + b[1]));
    r[2] = sqrt_w_(2) * (m_(2) - (g_ * p2 + b[2]));
    return true;
  }
  static ceres::CostFunction* Create(const Vec3& m, const Vec3& sqrt_w, double g) {
    return new ceres::AutoDiffCostFunction<TriangularResidual, 3, 6, 3, 3>(
        new TriangularResidual(m, sqrt_w, g));
  }
  Vec3 m_, sqrt_w_;
  double g_;
};

/// r = √w ∘ (m − (g M u + b)), M full, row-major.
struct LinearResidual {
  LinearResidual(const Vec3& m, const Vec3& sqrt_w, double g) : m_(m), sqrt_w_(sqrt_w), g_(g) {}
  template <typename T>
  bool operator()(const T* M, const T* b, const T* u, T* r) const {
    for (int i = 0; i < 3; ++i)
      r[i] =
          sqrt_w_(i) * (m_(i) - (g_ * (M[3 * i] * u[0] + M[3 * i + 1] * u[1] + M[3 * i + 2] * u[2]) + b[i]));
    return true;
  }
  static ceres::CostFunction* Create(const Vec3& m, const Vec3& sqrt_w, double g) {
    return new ceres::AutoDiffCostFunction<LinearResidual, 3, 9, 3, 3>(new LinearResidual(m, sqrt_w, g));
  }
  Vec3 m_, sqrt_w_;
  double g_;
};

/// Prior on a pose direction: r = (u − u_nom) / σ (the radial component is second order on S²).
struct DirectionPrior {
  DirectionPrior(const Vec3& u_nom, double inv_sd) : u_nom_(u_nom), inv_sd_(inv_sd) {}
  template <typename T>
  bool operator()(const T* u, T* r) const {
    for (int i = 0; i < 3; ++i) r[i] = inv_sd_ * (u[i] - u_nom_(i));
    return true;
  }
  static ceres::CostFunction* Create(const Vec3& u_nom, double inv_sd) {
    return new ceres::AutoDiffCostFunction<DirectionPrior, 3, 3>(new DirectionPrior(u_nom, inv_sd));
  }
  Vec3 u_nom_;
  double inv_sd_;
};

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

void check_summary(const std::string& method, const ceres::Solver::Summary& s, const double* x, int n) {
  bool finite = std::isfinite(s.final_cost);
  for (int i = 0; i < n; ++i) finite = finite && std::isfinite(x[i]);
  if (s.termination_type != ceres::CONVERGENCE || !finite)
    throw Error(method + ": the solve failed (" +
                std::string(ceres::TerminationTypeToString(s.termination_type)) + ", " +
                std::to_string(s.iterations.size()) + " iterations): " + s.message +
                (finite ? "" : "; non-finite cost or parameters"));
}

// Distinct directions among the interval means (greedy, 1° apart).
std::size_t distinct_directions(const std::vector<PoseObservation>& poses) {
  std::vector<Vec3> reps;
  for (const auto& p : poses) {
    const Vec3 d = p.mean_mps2.normalized();
    bool seen = false;
    for (const Vec3& r : reps) seen = seen || r.dot(d) > std::cos(units::kDegToRad);
    if (!seen) reps.push_back(d);
  }
  return reps.size();
}

// Closed-form ellipsoid through the means: (m − b)ᵀ Q (m − b) = 1, Q = U⁻ᵀ U⁻¹ / g², U upper triangular.
void ellipsoid_fit(const std::vector<PoseObservation>& poses, double g, Mat3* U, Vec3* b) {
  const auto K = static_cast<Eigen::Index>(poses.size());
  Vec3 c = Vec3::Zero();
  for (const auto& p : poses) c += p.mean_mps2;
  c /= static_cast<double>(K);
  double s = 0.0;
  for (const auto& p : poses) s += (p.mean_mps2 - c).squaredNorm();
  s = std::sqrt(s / static_cast<double>(K));
  // Algebraic fit: the unit q minimising |D q| (rows d_k: the quadric's monomials at the centred,
  // scaled means), i.e. the eigenvector of DᵀD with the smallest eigenvalue. The monomials are
  // O(1) after scaling, so forming DᵀD costs no accuracy that matters for a starting point.
  Eigen::Matrix<double, 10, 10> DtD = Eigen::Matrix<double, 10, 10>::Zero();
  for (Eigen::Index k = 0; k < K; ++k) {
    const Vec3 x = (poses[static_cast<std::size_t>(k)].mean_mps2 - c) / s;
    Eigen::Matrix<double, 10, 1> d;
    d << x(0) * x(0), x(1) * x(1), x(2) * x(2), 2 * x(0) * x(1), 2 * x(0) * x(2), 2 * x(1) * x(2), x(0), x(1),
        x(2), 1.0;
    DtD.selfadjointView<Eigen::Lower>().rankUpdate(d);
  }
  const Eigen::Matrix<double, 10, 10> DtD_full = DtD.selfadjointView<Eigen::Lower>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 10, 10>> algebraic(DtD_full);
  const Eigen::Matrix<double, 10, 1> q = algebraic.eigenvectors().col(0);
  Mat3 A;
  A << q(0), q(3), q(4), q(3), q(1), q(5), q(4), q(5), q(2);
  const Vec3 p(q(6), q(7), q(8));
  const Vec3 bc = -0.5 * A.ldlt().solve(p);
  const double r = bc.dot(A * bc) - q(9);
  const Mat3 An = A / r;
  Eigen::SelfAdjointEigenSolver<Mat3> es(An);
  if (!std::isfinite(r) || !(es.eigenvalues().minCoeff() > 0.0))
    throw Error(
        "orientation_free: the closed-form ellipsoid fit of the interval means is not an ellipsoid "
        "(quadric eigenvalues " +
        fmt(Vec3(es.eigenvalues())) + "): the poses do not constrain the sensor model");
  *b = c + s * bc;
  const Mat3 Q = An / (s * s);
  const Eigen::LLT<Mat3> llt(g * g * Q);  // g²Q = L Lᵀ, U⁻¹ = Lᵀ (upper)
  const Mat3 Uinv = llt.matrixU();
  *U = Uinv.triangularView<Eigen::Upper>().solve(Mat3::Identity());
}

constexpr int kUpperIdx[6] = {0, 1, 2, 4, 5, 8};  // U00 U01 U02 U11 U12 U22 in row-major M

// 9×9 information over (U00 U01 U02 U11 U12 U22, b) from the 12×12 one.
Eigen::Matrix<double, 9, 9> reduce_upper(const Eigen::Matrix<double, 12, 12>& H12) {
  int idx[9] = {0, 1, 2, 4, 5, 8, 9, 10, 11};
  Eigen::Matrix<double, 9, 9> H;
  for (int a = 0; a < 9; ++a)
    for (int b = 0; b < 9; ++b) H(a, b) = H12(idx[a], idx[b]);
  return H;
}

// d intrinsic / d(U6, b) (9×9).
Eigen::Matrix<double, 9, 9> intrinsic_jacobian_upper(const model::LinearCalibration& c) {
  const Eigen::Matrix<double, 9, 12> J = intrinsic_jacobian(c);
  Eigen::Matrix<double, 9, 9> Ju;
  for (int a = 0; a < 6; ++a) Ju.col(a) = J.col(kUpperIdx[a]);
  Ju.rightCols<3>() = J.rightCols<3>();
  return Ju;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
Estimate orientation_free(const CalibInput& in) {
  const std::string method = "orientation_free";
  detail::check_input(method, in, false, 1);
  const double g = in.gravity_mps2;
  const std::size_t K = in.poses.size();
  const auto& inames = model::Intrinsic::names();
  const std::vector<std::string> names(inames.begin(), inames.end());
  const std::size_t distinct = distinct_directions(in.poses);
  if (distinct < 9)
    throw Error(
        method + ": " + join(names) + " undetermined: only " + std::to_string(distinct) +
        " distinct directions among " + std::to_string(K) +
        " poses, and the 9 intrinsic parameters need at least 9 (each pose adds one equation once its "
        "direction is unknown)");
  const std::vector<Vec3> w = detail::weights(method, in);

  // Observability at the ideal sensor with the measured directions.
  std::vector<Vec3> u(K);
  for (std::size_t k = 0; k < K; ++k) u[k] = in.poses[k].mean_mps2.normalized();
  // Means in one plane lie on an ellipse, a plane section of the ellipsoid: 5 of its 9
  // parameters. Linearise at directions projected into that plane (through the origin) so the
  // null space names what is missing along its normal.
  std::string lack = "the directions do not determine the ellipsoid";
  {
    Vec3 c = Vec3::Zero();
    for (const auto& p : in.poses) c += p.mean_mps2;
    c /= static_cast<double>(K);
    // Scatter matrix S = Σ (m − c)(m − c)ᵀ: its eigenvalues are the squared singular values of
    // the centred means, so s₃ < 10⁻³ s₁ is λ₃ < 10⁻⁶ λ₁ (well inside double precision).
    Mat3 S = Mat3::Zero();
    for (const auto& p : in.poses) S += (p.mean_mps2 - c) * (p.mean_mps2 - c).transpose();
    const Eigen::SelfAdjointEigenSolver<Mat3> es(S);  // eigenvalues ascending
    if (es.eigenvalues()(0) < 1e-6 * es.eigenvalues()(2)) {
      const Vec3 n = es.eigenvectors().col(0);
      for (std::size_t k = 0; k < K; ++k) {
        const Vec3 d = in.poses[k].mean_mps2 - c;
        u[k] = (d - d.dot(n) * n).normalized();
      }
      lack = "the interval means lie in one plane (normal " + fmt(n) +
             " in sensor axes): an ellipse, not an ellipsoid, so nothing is seen along the normal; add poses "
             "out of "
             "that plane";
    }
  }
  {
    const Eigen::Matrix<double, 9, 9> H =
        reduce_upper(detail::linear_information(Mat3::Identity(), u, w, g, true, 0.0));
    // Name in intrinsic terms: at U = I, gains ↔ diagonal, angles ↔ off-diagonal entries.
    const std::vector<std::string> at_identity = {"gain0", "angle_xy", "angle_xz", "gain1", "angle_yz",
                                                  "gain2", "b0",       "b1",       "b2"};
    Observability obs = detail::observability_of(Eigen::MatrixXd(H), at_identity);
    if (!obs.ok) throw Error(method + ": " + join(obs.undetermined) + " undetermined: " + lack);
  }

  Mat3 U;
  Vec3 b;
  ellipsoid_fit(in.poses, g, &U, &b);
  double Uv[6];
  for (int a = 0; a < 6; ++a) Uv[a] = U(kUpperIdx[a] / 3, kUpperIdx[a] % 3);
  double bv[3] = {b(0), b(1), b(2)};
  std::vector<std::array<double, 3>> uv(K);
  const Mat3 Uinv = U.triangularView<Eigen::Upper>().solve(Mat3::Identity());
  ceres::Problem::Options po;
  po.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  ceres::SphereManifold<3> sphere;
  for (std::size_t k = 0; k < K; ++k) {
    const Vec3 d = (Uinv * (in.poses[k].mean_mps2 - b)).normalized();
    uv[k] = {d(0), d(1), d(2)};
    problem.AddResidualBlock(TriangularResidual::Create(in.poses[k].mean_mps2, w[k].cwiseSqrt(), g), nullptr,
                             Uv, bv, uv[k].data());
    problem.SetManifold(uv[k].data(), &sphere);
  }
  // The Schur ordering given, not searched for: directions first (eliminated), then U, b.
  ceres::Solver::Options options = solver_options(in);
  options.linear_solver_ordering = std::make_shared<ceres::ParameterBlockOrdering>();
  for (auto& d : uv) options.linear_solver_ordering->AddElementToGroup(d.data(), 0);
  options.linear_solver_ordering->AddElementToGroup(Uv, 1);
  options.linear_solver_ordering->AddElementToGroup(bv, 1);
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  double all[9] = {Uv[0], Uv[1], Uv[2], Uv[3], Uv[4], Uv[5], bv[0], bv[1], bv[2]};
  check_summary(method, summary, all, 9);

  model::LinearCalibration lc;
  lc.M.setZero();
  for (int a = 0; a < 6; ++a) lc.M(kUpperIdx[a] / 3, kUpperIdx[a] % 3) = Uv[a];
  lc.b_mps2 = Vec3(bv[0], bv[1], bv[2]);
  for (std::size_t k = 0; k < K; ++k) u[k] = Vec3(uv[k][0], uv[k][1], uv[k][2]);

  // Covariance: Fisher information at the solution with the directions marginalised.
  Eigen::Matrix<double, 9, 9> H = reduce_upper(detail::linear_information(lc.M, u, w, g, true, 0.0));
  double rss = 0.0;
  for (std::size_t k = 0; k < K; ++k) rss += (in.poses[k].mean_mps2 - lc.forward(g * u[k])).squaredNorm();
  Estimate e = detail::base_estimate(method, in);
  e.chi2 = 2.0 * summary.final_cost;
  e.dof = static_cast<int>(K) - 9;
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.iterations = static_cast<int>(summary.iterations.size());
  Eigen::Matrix<double, 9, 9> C = H.ldlt().solve(Eigen::Matrix<double, 9, 9>::Identity());
  if (in.noise_from_residuals) {
    if (e.dof <= 0)
      throw Error(method + ": noise_from_residuals with " + std::to_string(K) +
                  " poses leaves no residual freedom (need at least 10)");
    C *= e.chi2 / e.dof;
    e.notes.push_back("noise estimated from the residuals (one variance for all axes)");
  }
  const Eigen::Matrix<double, 9, 9> J = intrinsic_jacobian_upper(lc);
  e.names = names;
  e.values = model::intrinsic_of(lc).vector();
  e.covariance = J * C * J.transpose();
  e.linear = lc;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(12, 12);
  const int idx[9] = {0, 1, 2, 4, 5, 8, 9, 10, 11};
  for (int a = 0; a < 9; ++a)
    for (int c = 0; c < 9; ++c) L(idx[a], idx[c]) = C(a, c);
  e.linear_covariance = L;
  e.intrinsic = ParameterBlock{e.names, e.values, e.covariance};
  e.observability = detail::observability_of(Eigen::MatrixXd(e.covariance.inverse()), e.names);
  e.notes.push_back(
      "linear = canonical frame: M upper triangular (sensor z = body z, sensor y in the body yz plane)");
  return e;
}

// ---------------------------------------------------------------------------------------------
Estimate pose_refine(const CalibInput& in) {
  const std::string method = "pose_refine";
  detail::check_input(method, in, true, 1);
  if (!(in.pose_sd_rad > 0.0) || !std::isfinite(in.pose_sd_rad))
    throw Error(
        method + ": pose_sd_rad = " + fmt(in.pose_sd_rad) +
        ", expected the table's positioning error (rms tilt angle, rad) > 0; with exact poses use "
        "known_pose. "
        "Without this prior the rotation of the whole triad in the body (3 degrees of freedom of M) is "
        "undetermined");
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
    problem.AddResidualBlock(LinearResidual::Create(in.poses[k].mean_mps2, w[k].cwiseSqrt(), g), nullptr, Mv,
                             bv, uv[k].data());
    problem.AddResidualBlock(DirectionPrior::Create(u[k], 1.0 / sd_tangent), nullptr, uv[k].data());
    problem.SetManifold(uv[k].data(), &sphere);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options(in), &problem, &summary);
  double all[12];
  std::copy(Mv, Mv + 9, all);
  std::copy(bv, bv + 3, all + 9);
  check_summary(method, summary, all, 12);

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
  return e;
}

}  // namespace accelbench::calib
