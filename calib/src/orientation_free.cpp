// The orientation-free rungs: m_k = g U u_k + b with unknown directions u_k ∈ S² (nuisance,
// solved by solve_free in free_solve.hpp), marginalised by the Schur complement in the covariance.
//   bias_gain_orthogonality (orientation_free)  U upper triangular, 9 parameters
//   bias_gain (orientation_free_gain)           U diagonal (U01, U02, U12 held at 0), 6 parameters
// Both run on the means normalised by the data (normalisation.hpp) and map the result back.
#include <Eigen/Dense>
#include <algorithm>
#include <memory>

#include "accelbench/calib/normalisation.hpp"
#include "ceres_common.hpp"
#include "common.hpp"
#include "fit_diagnostics.hpp"
#include "free_fit.hpp"
#include "free_solve.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

namespace {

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

// Closed-form axis-aligned ellipsoid Σ a_i (m_i − b_i)² = r (7 monomials, same scheme), so
// U = diag(√(r/a_i))/g; when that quadric is not determined (e.g. the corners of a cube) or not
// an ellipsoid, the data's sphere (normalisation.hpp): b = ĉ, U = (R/g) I.
void axis_aligned_start(const std::vector<PoseObservation>& poses, double g, Mat3* U, Vec3* b) {
  const auto K = static_cast<Eigen::Index>(poses.size());
  std::vector<Vec3> means;
  for (const auto& p : poses) means.push_back(p.mean_mps2);
  const DataCentre dc = data_centre(means);
  *b = dc.centre;
  *U = (dc.radius / g) * Mat3::Identity();
  Vec3 c = Vec3::Zero();
  for (const Vec3& m : means) c += m;
  c /= static_cast<double>(K);
  double s = 0.0;
  for (const Vec3& m : means) s += (m - c).squaredNorm();
  s = std::sqrt(s / static_cast<double>(K));
  if (!(s > 0.0) || K < 6) return;
  Eigen::Matrix<double, 7, 7> DtD = Eigen::Matrix<double, 7, 7>::Zero();
  for (const Vec3& m : means) {
    const Vec3 x = (m - c) / s;
    Eigen::Matrix<double, 7, 1> d;
    d << x(0) * x(0), x(1) * x(1), x(2) * x(2), x(0), x(1), x(2), 1.0;
    DtD += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 7, 7>> es(DtD);
  const Eigen::Matrix<double, 7, 1> lam = es.eigenvalues();
  if (!(lam(1) > 1e-6 * lam(6))) return;  // a family of quadrics fits: not determined
  Eigen::Matrix<double, 7, 1> q = es.eigenvectors().col(0);
  if (q.head<3>().sum() < 0) q = -q;
  if (!(q.head<3>().array() > 0.0).all()) return;
  Vec3 ctr, semi;
  double r = -q(6);
  for (int i = 0; i < 3; ++i) {
    ctr(i) = -q(3 + i) / (2 * q(i));
    r += q(i) * ctr(i) * ctr(i);
  }
  if (!(r > 0.0)) return;
  for (int i = 0; i < 3; ++i) semi(i) = std::sqrt(r / q(i));
  *b = c + s * ctr;
  *U = (s * semi / g).asDiagonal();
}

constexpr int kUpperIdx[6] = {0, 1, 2, 4, 5, 8};   // U00 U01 U02 U11 U12 U22 in row-major M
constexpr int kDiagIdx[6] = {0, 4, 8, 9, 10, 11};  // U00 U11 U22 b in [M row-major, b]

// 9×9 information over (U00 U01 U02 U11 U12 U22, b) from the 12×12 one.
Eigen::Matrix<double, 9, 9> reduce_upper(const Eigen::Matrix<double, 12, 12>& H12) {
  int idx[9] = {0, 1, 2, 4, 5, 8, 9, 10, 11};
  Eigen::Matrix<double, 9, 9> H;
  for (int a = 0; a < 9; ++a)
    for (int b = 0; b < 9; ++b) H(a, b) = H12(idx[a], idx[b]);
  return H;
}

Eigen::Matrix<double, 6, 6> reduce_diagonal(const Eigen::Matrix<double, 12, 12>& H12) {
  Eigen::Matrix<double, 6, 6> H;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) H(a, b) = H12(kDiagIdx[a], kDiagIdx[b]);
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

std::vector<double> pose_times(const CalibInput& in) {
  std::vector<double> t;
  bool all = true;
  for (const auto& p : in.poses) all = all && p.t_ns.has_value();
  for (std::size_t k = 0; k < in.poses.size(); ++k)
    t.push_back(all ? units::ns_to_s(*in.poses[k].t_ns) : static_cast<double>(k));
  return t;
}

}  // namespace

namespace detail {

Estimate fit_free(const CalibInput& original, FreeRung rung) {
  const bool full = rung == FreeRung::bias_gain_orthogonality;
  const std::string method = rung_method(rung);
  const int P = rung_parameters(rung);
  detail::check_input(method, original, false, 1);
  const Normalisation nz = solver_normalisation(original.poses, original.gravity_mps2);
  const CalibInput in = nz.apply(original);
  const double g = in.gravity_mps2;
  const std::size_t K = in.poses.size();
  const auto& inames = model::Intrinsic::names();
  const std::vector<std::string> names =
      full ? std::vector<std::string>(inames.begin(), inames.end())
           : std::vector<std::string>{"gain0", "gain1", "gain2", "b0", "b1", "b2"};
  // The means must spread beyond their own noise: poses all in one direction form one
  // cluster whose directions about its centre are the noise's, and would count as distinct.
  bool noise_known = !in.noise_from_residuals && K >= 2;
  for (const auto& p : in.poses) noise_known = noise_known && p.samples > 0.0 && p.sd_mps2.allFinite();
  if (noise_known) {
    double s2 = 0.0;  // variance of one mean, per axis, averaged
    Vec3 c = Vec3::Zero();
    for (const auto& p : in.poses) {
      s2 += (p.sd_mps2.array().square() / p.samples).sum() / 3.0;
      c += p.mean_mps2;
    }
    s2 /= static_cast<double>(K);
    c /= static_cast<double>(K);
    double spread2 = 0.0;  // Σ‖m − c‖²: its expectation for one cluster is 3 (K − 1) s2
    for (const auto& p : in.poses) spread2 += (p.mean_mps2 - c).squaredNorm();
    const double noise2 = 3.0 * static_cast<double>(K - 1) * s2;
    if (spread2 < 100.0 * noise2)
      throw Error(method + ": " + join(names) + " undetermined: the " + std::to_string(K) +
                  " interval means are one cluster (rms spread " + fmt(std::sqrt(spread2 / K)) + " against " +
                  fmt(std::sqrt(noise2 / K)) +
                  " of their noise): every pose is in the same direction; the fit needs poses in "
                  "at least " +
                  std::to_string(P) + " distinct directions");
  }
  // Directions are counted about the data's own centre (normalisation.hpp), not about the
  // origin of the readings: raw counts sit on a sphere far from it.
  const std::size_t distinct = distinct_directions(in.poses);
  if (distinct < static_cast<std::size_t>(P))
    throw Error(method + ": " + join(names) + " undetermined: only " + std::to_string(distinct) +
                " distinct directions among " + std::to_string(K) + " poses, and the " +
                (full ? std::string("9 intrinsic parameters need at least 9")
                      : std::string("6 parameters of bias_gain need at least 6")) +
                " (each pose adds one equation once its direction is unknown)");
  const std::vector<Vec3> w = detail::weights(method, in);

  // Observability at the ideal sensor with the measured directions about the data centre.
  std::vector<Vec3> means;
  for (const auto& p : in.poses) means.push_back(p.mean_mps2);
  std::vector<Vec3> u = centred_directions(means, data_centre(means));
  // Means in one plane lie on an ellipse, a plane section of the ellipsoid: 5 of its 9
  // parameters. Linearise at directions projected into that plane (through the origin) so the
  // null space names what is missing along its normal.
  std::string lack =
      full ? "the directions do not determine the ellipsoid"
           : "the directions do not determine the axis-aligned ellipsoid (e.g. the corners of a cube "
             "see only one combination of the three gains)";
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
  // The directions are measured: an exact degeneracy of the true ones (the corners of a cube
  // aligned with the axes for bias_gain) shows at the measured ones as an eigenvalue of order
  // σ_u² (σ_u ≈ σ_mean/R, the noise of a direction), so eigenvalues below 100 σ_u² of the
  // largest are within the noise of zero. Capped at 1e-6: a design is never refused for a
  // condition number below 10⁶ (above it no parameter would be usable anyway).
  double rel_tol = 1e-10;
  if (!in.noise_from_residuals) {
    double s2 = 0.0;
    for (const auto& p : in.poses) s2 += (p.sd_mps2.array().square() / p.samples).sum() / 3.0;
    const double R = data_centre(means).radius;
    if (R > 0.0) rel_tol = std::clamp(100.0 * s2 / static_cast<double>(K) / (R * R), 1e-10, 1e-6);
  }
  {
    const Eigen::Matrix<double, 12, 12> H12 =
        detail::linear_information(Mat3::Identity(), u, w, g, true, 0.0);
    // Name in intrinsic terms: at U = I, gains ↔ diagonal, angles ↔ off-diagonal entries.
    const std::vector<std::string> at_identity = {"gain0", "angle_xy", "angle_xz", "gain1", "angle_yz",
                                                  "gain2", "b0",       "b1",       "b2"};
    const Observability obs =
        full ? detail::observability_of(Eigen::MatrixXd(reduce_upper(H12)), at_identity, rel_tol, false)
             : detail::observability_of(Eigen::MatrixXd(reduce_diagonal(H12)), names, rel_tol, false);
    if (!obs.ok) throw Error(method + ": " + join(obs.undetermined) + " undetermined: " + lack);
  }

  Mat3 U;
  Vec3 b;
  std::string start_note;
  if (full) {
    try {
      ellipsoid_fit(in.poses, g, &U, &b);
    } catch (const Error& err) {
      // Not an ellipsoid at the algebraic fit (few or clustered directions, large noise): the
      // axis-aligned start still lets the solver find the maximum-likelihood ellipsoid.
      axis_aligned_start(in.poses, g, &U, &b);
      start_note = "start: axis-aligned ellipsoid (the full closed-form fit was not an ellipsoid)";
    }
  } else {
    axis_aligned_start(in.poses, g, &U, &b);
    U = Mat3(U.diagonal().asDiagonal());
  }
  double Uv[6];
  for (int a = 0; a < 6; ++a) Uv[a] = U(kUpperIdx[a] / 3, kUpperIdx[a] % 3);
  const Mat3 Uinv = U.triangularView<Eigen::Upper>().solve(Mat3::Identity());
  detail::FreeProblem fp;
  fp.g = g;
  fp.diagonal = !full;
  fp.max_iterations = in.max_iterations;
  const std::unique_ptr<ceres::LossFunction> loss(detail::robust_loss(in));
  fp.loss = loss.get();
  for (std::size_t k = 0; k < K; ++k) {
    fp.m.push_back(in.poses[k].mean_mps2);
    fp.sqrt_w.push_back(w[k].cwiseSqrt());
    u[k] = (Uinv * (in.poses[k].mean_mps2 - b)).normalized();
  }
  const detail::FreeSolution solved = detail::solve_free(fp, Uv, b, u);
  const double all[9] = {Uv[0], Uv[1], Uv[2], Uv[3], Uv[4], Uv[5], b(0), b(1), b(2)};
  detail::check_solve(method, solved.converged, std::to_string(solved.iterations) + " iterations",
                      solved.message, solved.cost, all, 9);

  model::LinearCalibration lc;
  lc.M.setZero();
  for (int a = 0; a < 6; ++a) lc.M(kUpperIdx[a] / 3, kUpperIdx[a] % 3) = Uv[a];
  lc.b_mps2 = b;
  if (!(lc.M.diagonal().array() > 0.0).all())
    throw Error(method + ": the solve ended with a gain <= 0 (" + fmt(Vec3(lc.M.diagonal())) +
                "): the data do not determine the model");

  // With a robust loss a pose keeps the weight ρ'(‖r‖²) in the information (IRLS at the solution).
  const bool robust = in.robust_loss != RobustLoss::none;
  std::vector<Vec3> wc = w;
  std::vector<double> rho(K, 1.0);
  double chi2_plain = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    const double s =
        w[k].cwiseSqrt().cwiseProduct(in.poses[k].mean_mps2 - lc.forward(g * u[k])).squaredNorm();
    chi2_plain += s;
    if (robust) {
      rho[k] = detail::robust_weight(in, s);
      wc[k] = w[k] * rho[k];
    }
  }
  // Covariance: Fisher information at the solution with the directions marginalised.
  const Eigen::Matrix<double, 12, 12> H12 = detail::linear_information(lc.M, u, wc, g, true, 0.0);
  double rss = 0.0;
  for (std::size_t k = 0; k < K; ++k) rss += (in.poses[k].mean_mps2 - lc.forward(g * u[k])).squaredNorm();
  Estimate e = detail::base_estimate(method, in);
  e.chi2 = robust ? chi2_plain : 2.0 * solved.cost;
  e.dof = static_cast<int>(K) - P;
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.iterations = solved.iterations;
  // Fixed-size matrices as before the ladder existed: the same products, the same bits.
  Eigen::Matrix<double, 9, 9> C9 = reduce_upper(H12).ldlt().solve(Eigen::Matrix<double, 9, 9>::Identity());
  Eigen::Matrix<double, 6, 6> C6 = reduce_diagonal(H12).ldlt().solve(Eigen::Matrix<double, 6, 6>::Identity());
  if (in.noise_from_residuals) {
    if (e.dof <= 0)
      throw Error(method + ": noise_from_residuals with " + std::to_string(K) +
                  " poses leaves no residual freedom (need at least " + std::to_string(P + 1) + ")");
    C9 *= e.chi2 / e.dof;
    C6 *= e.chi2 / e.dof;
    e.notes.push_back("noise estimated from the residuals (one variance for all axes)");
  }
  Eigen::MatrixXd G;  // d reported / d fitted parameters
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(12, 12);
  e.names = names;
  e.linear = lc;
  if (full) {
    const Eigen::Matrix<double, 9, 9>& C = C9;
    const Eigen::Matrix<double, 9, 9> J = intrinsic_jacobian_upper(lc);
    e.values = model::intrinsic_of(lc).vector();
    e.covariance = J * C * J.transpose();
    const int idx[9] = {0, 1, 2, 4, 5, 8, 9, 10, 11};
    for (int a = 0; a < 9; ++a)
      for (int c = 0; c < 9; ++c) L(idx[a], idx[c]) = C(a, c);
    e.linear_covariance = L;
    e.intrinsic = ParameterBlock{e.names, e.values, e.covariance};
    G = J;
  } else {
    const Eigen::Matrix<double, 6, 6>& C = C6;
    e.values.resize(6);
    e.values << lc.M(0, 0), lc.M(1, 1), lc.M(2, 2), lc.b_mps2;
    e.covariance = C;
    for (int a = 0; a < 6; ++a)
      for (int c = 0; c < 6; ++c) L(kDiagIdx[a], kDiagIdx[c]) = C(a, c);
    e.linear_covariance = L;
    G = Eigen::MatrixXd::Identity(6, 6);
  }
  e.observability =
      detail::observability_of(Eigen::MatrixXd(e.covariance.inverse()), e.names, 1e-10, in.diagnostics);
  if (full)
    e.notes.push_back(
        "linear = canonical frame: M upper triangular (sensor z = body z, sensor y in the body yz plane)");
  else
    e.notes.push_back(
        "linear = diag(gain): the sensor axes taken as orthogonal (angles pi/2, not estimated); the "
        "directions are in the sensor's own frame");
  if (!start_note.empty()) e.notes.push_back(start_note);

  // Diagnostics on the plain (unweighted by the loss) whitened residuals.
  detail::set_goodness_of_fit(e, !in.noise_from_residuals);
  if (in.diagnostics || in.exclude_flagged) {
    detail::LinearisedFit lin;
    lin.names = names;
    lin.G = G;
    lin.t = pose_times(in);
    const double noise_scale = in.noise_from_residuals && e.dof > 0 ? std::sqrt(e.chi2 / e.dof) : 1.0;
    for (std::size_t k = 0; k < K; ++k) {
      const Vec3 sw = w[k].cwiseSqrt() / noise_scale;
      const MeanJacobians J = mean_jacobians(lc.M, u[k], sw, g);
      Eigen::Matrix<double, 3, Eigen::Dynamic> X(3, P);
      if (full) {
        for (int a = 0; a < 6; ++a) X.col(a) = J.dM.col(kUpperIdx[a]);
      } else {
        for (int a = 0; a < 3; ++a) X.col(a) = J.dM.col(kDiagIdx[a]);
      }
      X.rightCols<3>() = J.db;
      lin.X.push_back(X);
      lin.Xu.push_back(detail::direction_columns(J.du, u[k]));
      lin.r.push_back(sw.cwiseProduct(in.poses[k].mean_mps2 - lc.forward(g * u[k])));
      lin.u.push_back(u[k]);
      lin.sqrt_w.push_back(sw);
      lin.pose.push_back(k);
    }
    detail::diagnose(e, lin, !in.noise_from_residuals);
  }
  detail::finish_fit(e, in, robust, rho, nz);
  return e;
}

}  // namespace detail

Estimate orientation_free(const CalibInput& in) {
  const auto fit = [](const CalibInput& x) {
    return detail::fit_free(x, detail::FreeRung::bias_gain_orthogonality);
  };
  return in.exclude_flagged ? detail::with_exclusion(fit, in) : fit(in);
}

Estimate orientation_free_gain(const CalibInput& in) {
  const auto fit = [](const CalibInput& x) { return detail::fit_free(x, detail::FreeRung::bias_gain); };
  return in.exclude_flagged ? detail::with_exclusion(fit, in) : fit(in);
}

}  // namespace accelbench::calib
