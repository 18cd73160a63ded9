// known_pose_thermal: m_k = b + TB Δ_k + (1 + TSF Δ_k) ∘ (M g u_k) (+ quadratic terms), known
// directions; Gauss–Newton per axis row from the linear fit of the expanded model (thermal.hpp).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>

#include "accelbench/calib/thermal.hpp"
#include "common.hpp"
#include "fit_diagnostics.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

Vec3 ThermalModel::forward(const Vec3& f, double d) const {
  const Vec3 s = M * f;
  Vec3 m;
  for (int i = 0; i < 3; ++i)
    m(i) = b_mps2(i) + TB_mps2_per_K(i) * d + TBq_mps2_per_K2(i) * d * d +
           (1.0 + TSF_per_K(i) * d + TSFq_per_K2(i) * d * d) * s(i);
  return m;
}

std::vector<std::string> thermal_names(bool quadratic) {
  const auto& ln = model::linear_names();
  std::vector<std::string> n(ln.begin(), ln.end());
  const char* groups[4] = {"TB", "TSF", "TBq", "TSFq"};
  for (int g = 0; g < (quadratic ? 4 : 2); ++g)
    for (int i = 0; i < 3; ++i) n.push_back(groups[g] + std::to_string(i));
  return n;
}

Eigen::VectorXd thermal_vector(const ThermalModel& m, bool quadratic) {
  Eigen::VectorXd v(quadratic ? 24 : 18);
  for (int i = 0; i < 3; ++i) {
    v.segment<3>(3 * i) = m.M.row(i).transpose();
    v(9 + i) = m.b_mps2(i);
    v(12 + i) = m.TB_mps2_per_K(i);
    v(15 + i) = m.TSF_per_K(i);
    if (quadratic) {
      v(18 + i) = m.TBq_mps2_per_K2(i);
      v(21 + i) = m.TSFq_per_K2(i);
    }
  }
  return v;
}

namespace {

// Global indices of axis i's parameters: M row (3), b, TB, TSF, TBq, TSFq.
std::vector<Eigen::Index> axis_index(int i, bool quadratic) {
  std::vector<Eigen::Index> idx = {3 * i, 3 * i + 1, 3 * i + 2, 9 + i, 12 + i, 15 + i};
  if (quadratic) idx.insert(idx.end(), {18 + i, 21 + i});
  return idx;
}

// d m_ki / d (axis i's parameters) at the model, in axis_index order.
Eigen::VectorXd axis_row(const ThermalModel& m, int i, const ThermalPoint& p, bool quadratic) {
  const double d = p.dtheta_K;
  const double s = m.M.row(i).dot(p.f_mps2);
  const double c = 1.0 + m.TSF_per_K(i) * d + m.TSFq_per_K2(i) * d * d;
  Eigen::VectorXd r(quadratic ? 8 : 6);
  r.head<3>() = c * p.f_mps2;
  r(3) = 1.0;
  r(4) = d;
  r(5) = d * s;
  if (quadratic) {
    r(6) = d * d;
    r(7) = d * d * s;
  }
  return r;
}

void set_axis(ThermalModel& m, int i, const Eigen::VectorXd& x, bool quadratic) {
  m.M.row(i) = x.head<3>().transpose();
  m.b_mps2(i) = x(3);
  m.TB_mps2_per_K(i) = x(4);
  m.TSF_per_K(i) = x(5);
  m.TBq_mps2_per_K2(i) = quadratic ? x(6) : 0.0;
  m.TSFq_per_K2(i) = quadratic ? x(7) : 0.0;
}

Eigen::VectorXd get_axis(const ThermalModel& m, int i, bool quadratic) {
  Eigen::VectorXd x(quadratic ? 8 : 6);
  x.head<3>() = m.M.row(i).transpose();
  x(3) = m.b_mps2(i);
  x(4) = m.TB_mps2_per_K(i);
  x(5) = m.TSF_per_K(i);
  if (quadratic) {
    x(6) = m.TBq_mps2_per_K2(i);
    x(7) = m.TSFq_per_K2(i);
  }
  return x;
}

// The start: the expanded model m_i = M_i·f + b + TB Δ + (TSF M_i)·f Δ (+ Δ² terms) is linear in
// (M_i, b, TB, n = TSF M_i, ...); TSF is n's component along M_i.
ThermalModel linear_start(const std::vector<ThermalPoint>& pts, const std::vector<double>& y_axis0,
                          const std::vector<double>& y_axis1, const std::vector<double>& y_axis2,
                          bool quadratic) {
  const std::vector<double>* ys[3] = {&y_axis0, &y_axis1, &y_axis2};
  ThermalModel m;
  const auto K = static_cast<Eigen::Index>(pts.size());
  const Eigen::Index p = quadratic ? 12 : 8;
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd A(K, p);
    Eigen::VectorXd y(K);
    for (Eigen::Index k = 0; k < K; ++k) {
      const ThermalPoint& q = pts[static_cast<std::size_t>(k)];
      const double sw = std::sqrt(q.w(i)), d = q.dtheta_K;
      A.row(k).head<3>() = sw * q.f_mps2.transpose();
      A(k, 3) = sw;
      A(k, 4) = sw * d;
      A.row(k).segment<3>(5) = sw * d * q.f_mps2.transpose();
      if (quadratic) {
        A(k, 8) = sw * d * d;
        A.row(k).segment<3>(9) = sw * d * d * q.f_mps2.transpose();
      }
      y(k) = sw * (*ys[i])[static_cast<std::size_t>(k)];
    }
    // Columns scaled to unit norm: Δ in K and f in m/s² differ by orders of magnitude.
    Eigen::VectorXd cs = A.colwise().norm().transpose();
    for (Eigen::Index j = 0; j < p; ++j)
      if (!(cs(j) > 0.0)) cs(j) = 1.0;
    const Eigen::MatrixXd As = A * cs.cwiseInverse().asDiagonal();
    const Eigen::VectorXd x = cs.cwiseInverse().cwiseProduct(As.completeOrthogonalDecomposition().solve(y));
    const Vec3 Mi = x.head<3>();
    const double mm = std::max(Mi.squaredNorm(), std::numeric_limits<double>::min());
    m.M.row(i) = Mi.transpose();
    m.b_mps2(i) = x(3);
    m.TB_mps2_per_K(i) = x(4);
    m.TSF_per_K(i) = Vec3(x.segment<3>(5)).dot(Mi) / mm;
    if (quadratic) {
      m.TBq_mps2_per_K2(i) = x(8);
      m.TSFq_per_K2(i) = Vec3(x.segment<3>(9)).dot(Mi) / mm;
    }
  }
  return m;
}

std::string span_text(double lo, double hi) {
  return fmt(hi - lo) + " K (" + fmt(lo) + " to " + fmt(hi) + " C)";
}

}  // namespace

Eigen::MatrixXd thermal_information(const ThermalModel& m, const std::vector<ThermalPoint>& points,
                                    bool quadratic) {
  const Eigen::Index P = quadratic ? 24 : 18;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(P, P);
  for (int i = 0; i < 3; ++i) {
    const std::vector<Eigen::Index> idx = axis_index(i, quadratic);
    for (const ThermalPoint& p : points) {
      const Eigen::VectorXd r = axis_row(m, i, p, quadratic);
      for (std::size_t a = 0; a < idx.size(); ++a)
        for (std::size_t c = 0; c < idx.size(); ++c)
          H(idx[a], idx[c]) += p.w(i) * r(static_cast<Eigen::Index>(a)) * r(static_cast<Eigen::Index>(c));
    }
  }
  return H;
}

Eigen::VectorXd variance_inflation(const Eigen::MatrixXd& H) {
  const Eigen::Index P = H.rows();
  Eigen::VectorXd out = Eigen::VectorXd::Constant(P, std::numeric_limits<double>::infinity());
  Eigen::VectorXd d(P);
  for (Eigen::Index j = 0; j < P; ++j) d(j) = H(j, j) > 0.0 ? 1.0 / std::sqrt(H(j, j)) : 0.0;
  const Eigen::MatrixXd S = d.asDiagonal() * H * d.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(S);
  const Eigen::VectorXd& lam = es.eigenvalues();
  const double tol = 1e-14 * std::max(1.0, lam.maxCoeff());
  for (Eigen::Index j = 0; j < P; ++j) {
    if (!(d(j) > 0.0)) continue;
    double v = 0.0;
    bool null = false;
    for (Eigen::Index k = 0; k < P; ++k) {
      const double c = es.eigenvectors()(j, k);
      if (lam(k) <= tol) {
        if (std::abs(c) > 1e-6) null = true;
        continue;
      }
      v += c * c / lam(k);
    }
    if (!null) out(j) = v;
  }
  return out;
}

Estimate known_pose_thermal(const CalibInput& in) {
  const std::string method = "known_pose_thermal";
  detail::check_input(method, in, true, 6);
  if (in.robust_loss != RobustLoss::none || in.exclude_flagged)
    throw Error(method +
                ": a robust loss and exclude_flagged are not available for the thermal model (fit "
                "without them, or use known_pose)");
  const std::size_t K = in.poses.size();
  const std::vector<Vec3> w = detail::weights(method, in);
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, sum = 0.0;
  for (std::size_t k = 0; k < K; ++k) {
    const auto& t = in.poses[k].temperature_c;
    if (!t || !std::isfinite(*t))
      throw Error(method + ": pose " + std::to_string(k) +
                  " has no temperature (readings without a temperature column, or a table without one); "
                  "the thermal model needs each interval's mean temperature");
    lo = std::min(lo, *t);
    hi = std::max(hi, *t);
    sum += *t;
  }
  if (in.theta0_c && !std::isfinite(*in.theta0_c))
    throw Error(method + ": theta0_c = " + fmt(*in.theta0_c) + ", expected a finite temperature in C");
  const double theta0 = in.theta0_c ? *in.theta0_c : sum / static_cast<double>(K);
  const double g = in.gravity_mps2;
  std::vector<ThermalPoint> pts(K);
  std::vector<double> ys[3];
  for (std::size_t k = 0; k < K; ++k) {
    pts[k].f_mps2 = g * *in.poses[k].up_B;
    pts[k].dtheta_K = *in.poses[k].temperature_c - theta0;
    pts[k].w = w[k];
    for (int i = 0; i < 3; ++i) ys[i].push_back(in.poses[k].mean_mps2(i));
  }

  // Observability before solving, at the linear start.
  bool quadratic = in.thermal_quadratic;
  std::vector<std::string> notes;
  ThermalModel m;
  Eigen::VectorXd infl;
  std::vector<std::string> names;
  // The nested models are checked in turn: the linear 12 (the thermal terms held), the 18 with
  // TB and TSF, then the quadratic terms; a null direction of an inner model would otherwise
  // show on every parameter it touches.
  for (;;) {
    names = thermal_names(quadratic);
    m = linear_start(pts, ys[0], ys[1], ys[2], quadratic);
    const Eigen::MatrixXd H = thermal_information(m, pts, quadratic);
    const Eigen::VectorXd infl12 = variance_inflation(H.topLeftCorner(12, 12));
    std::vector<std::string> lin_bad, thermal_bad, quad_bad;
    for (Eigen::Index j = 0; j < 12; ++j)
      if (!std::isfinite(infl12(j))) lin_bad.push_back(names[static_cast<std::size_t>(j)]);
    if (!lin_bad.empty())
      throw Error(method + ": the 12-parameter linear model is not determined: " + join(lin_bad) +
                  " undetermined; the pose directions need 4 poses not in one plane (see known_pose)");
    const Eigen::VectorXd infl18 = variance_inflation(H.topLeftCorner(18, 18));
    double worst = 0.0;
    for (Eigen::Index j = 12; j < 18; ++j)
      if (!(infl18(j) <= kThermalInflationLimit)) {
        thermal_bad.push_back(names[static_cast<std::size_t>(j)]);
        worst = std::max(worst, infl18(j));
      }
    if (!thermal_bad.empty()) {
      std::string need;
      if (std::isfinite(worst) && hi > lo)
        need = "a span of about " + fmt((hi - lo) * std::sqrt(worst / kThermalInflationLimit)) +
               " K about their centre (variance inflation " + fmt(worst) + " > " +
               fmt(kThermalInflationLimit) + ")";
      else
        need = "intervals at 2 or more distinct temperatures";
      throw Error(method + ": the temperature coefficients are not determined: " + join(thermal_bad) +
                  " cannot be separated from the bias and scale: the intervals' temperatures span " +
                  span_text(lo, hi) + "; separating them needs " + need);
    }
    infl = quadratic ? variance_inflation(H) : infl18;
    if (quadratic) {
      bool any_bad = false;
      for (Eigen::Index j = 12; j < 24; ++j) {
        const bool bad = !(infl(j) <= kThermalInflationLimit);
        any_bad = any_bad || bad;
        if (bad && j >= 18) quad_bad.push_back(names[static_cast<std::size_t>(j)]);
      }
      if (any_bad) {
        if (quad_bad.empty()) quad_bad.assign(names.begin() + 18, names.end());
        notes.push_back("quadratic temperature terms dropped: " + join(quad_bad) +
                        " are not separated from the linear ones by the intervals' temperatures (span " +
                        span_text(lo, hi) +
                        "; the quadratic terms need intervals at 3 or more well-spread temperatures)");
        quadratic = false;
        continue;
      }
    }
    break;
  }

  // Gauss–Newton per axis row (the rows share no parameter).
  Estimate e = detail::base_estimate(method, in);
  e.names = names;
  double chi2 = 0.0, rss = 0.0;
  Vec3 chi2_axis = Vec3::Zero();
  const std::size_t P_axis = quadratic ? 8 : 6;
  int iterations = 0;
  for (int i = 0; i < 3; ++i) {
    Eigen::VectorXd x = get_axis(m, i, quadratic);
    const auto cost = [&](const ThermalModel& mm) {
      double c = 0.0;
      for (std::size_t k = 0; k < K; ++k) {
        const double r = ys[i][k] - mm.forward(pts[k].f_mps2, pts[k].dtheta_K)(i);
        c += pts[k].w(i) * r * r;
      }
      return c;
    };
    double c0 = cost(m);
    for (int it = 0; it < in.max_iterations; ++it) {
      Eigen::MatrixXd J(static_cast<Eigen::Index>(K), static_cast<Eigen::Index>(P_axis));
      Eigen::VectorXd r(static_cast<Eigen::Index>(K));
      for (std::size_t k = 0; k < K; ++k) {
        const double sw = std::sqrt(pts[k].w(i));
        const auto kk = static_cast<Eigen::Index>(k);
        J.row(kk) = sw * axis_row(m, i, pts[k], quadratic).transpose();
        r(kk) = sw * (ys[i][k] - m.forward(pts[k].f_mps2, pts[k].dtheta_K)(i));
      }
      Eigen::VectorXd cs = J.colwise().norm().transpose();
      for (Eigen::Index j = 0; j < cs.size(); ++j)
        if (!(cs(j) > 0.0)) cs(j) = 1.0;
      const Eigen::VectorXd step =
          cs.cwiseInverse().cwiseProduct((J * cs.cwiseInverse().asDiagonal()).householderQr().solve(r));
      ThermalModel trial = m;
      set_axis(trial, i, x + step, quadratic);
      const double c1 = cost(trial);
      ++iterations;
      if (!(c1 <= c0)) break;  // no further decrease: at the minimum to rounding
      x += step;
      m = trial;
      const bool converged = c0 - c1 <= 1e-14 * std::max(1.0, c0) ||
                             step.cwiseProduct(cs).norm() <= 1e-12 * std::max(1.0, x.cwiseProduct(cs).norm());
      c0 = c1;
      if (converged) break;
    }
    chi2_axis(i) = c0;
    chi2 += c0;
    for (std::size_t k = 0; k < K; ++k) {
      const double rr = ys[i][k] - m.forward(pts[k].f_mps2, pts[k].dtheta_K)(i);
      rss += rr * rr;
    }
  }
  const Eigen::Index P = static_cast<Eigen::Index>(names.size());
  e.values = thermal_vector(m, quadratic);
  const Eigen::MatrixXd H = thermal_information(m, pts, quadratic);
  e.covariance = H.ldlt().solve(Eigen::MatrixXd::Identity(P, P));
  e.covariance = (e.covariance + e.covariance.transpose()).eval() / 2.0;
  e.chi2 = chi2;
  e.dof = static_cast<int>(3 * K) - static_cast<int>(P);
  e.iterations = iterations;
  e.residual_rms_mps2 = std::sqrt(rss / static_cast<double>(3 * K));
  e.observability.ok = true;
  e.observability.condition_number = infl.maxCoeff();
  if (in.noise_from_residuals) {
    const int dof_axis = static_cast<int>(K) - static_cast<int>(P_axis);
    if (dof_axis <= 0)
      throw Error(method + ": noise_from_residuals with " + std::to_string(K) +
                  " poses leaves no residual freedom (need at least " + std::to_string(P_axis + 1) +
                  " poses)");
    Eigen::VectorXd f(P);
    for (int i = 0; i < 3; ++i)
      for (Eigen::Index j : axis_index(i, quadratic)) f(j) = std::sqrt(chi2_axis(i) / dof_axis);
    e.covariance = f.asDiagonal() * e.covariance * f.asDiagonal();
    e.notes.push_back("noise estimated per axis from the residuals (RSS_i / (K - " + std::to_string(P_axis) +
                      "))");
  }
  model::LinearCalibration lc;
  lc.M = m.M;
  lc.b_mps2 = m.b_mps2;
  e.linear = lc;
  e.linear_covariance = Eigen::MatrixXd(e.covariance.topLeftCorner(12, 12));
  e.intrinsic = intrinsic_block(lc, *e.linear_covariance);
  e.theta0_c = theta0;
  e.notes.push_back("temperature reference theta0 = " + fmt(theta0) + " C (" +
                    (in.theta0_c ? "given" : "the mean of the intervals' temperatures") +
                    "); M and b are the calibration at theta0; the intervals span " + span_text(lo, hi));
  e.notes.insert(e.notes.end(), notes.begin(), notes.end());
  detail::set_goodness_of_fit(e, !in.noise_from_residuals);
  return e;
}

}  // namespace accelbench::calib
