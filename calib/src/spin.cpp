// spin_lever_arm, spin_size_effect: the centripetal term of steady spins against the static
// poses, M, b and the points fitted jointly (Gauss–Newton on the weighted interval means).
#include "accelbench/calib/spin.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "common.hpp"

namespace accelbench::calib {

using detail::fmt;
using detail::join;

namespace {

// The relative eigenvalue below which a direction of the points counts as unseen: a component
// seen only through a misalignment of ~1e-3 has a relative information of ~1e-6.
constexpr double kSeenTolerance = 1e-3;
// A gyro sample belongs to the steady part when within this fraction of |ω| of the median rate.
constexpr double kSteadyRateTolerance = 0.01;
// The spin axis must be along gravity within this angle (else gravity turns in the body).
constexpr double kAxisAlongUpTolerance = 1e-6;

// p_i = A_i θ.
Eigen::MatrixXd point_map(int axis, bool size_effect) {
  if (!size_effect) return Eigen::Matrix3d::Identity();
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(3, 9);
  A.block<3, 3>(0, 0).setIdentity();
  if (axis > 0) A.block<3, 3>(0, 3 * axis).setIdentity();
  return A;
}

int theta_size(bool size_effect) { return size_effect ? 9 : 3; }

}  // namespace

Mat3 centripetal_matrix(const Vec3& w) { return w * w.transpose() - w.squaredNorm() * Mat3::Identity(); }

std::vector<SpinObservation> spin_observations(const model::Readings& r,
                                               const std::vector<SpinWindow>& windows, double trim_s) {
  std::vector<SpinObservation> out;
  const bool gyro = !r.gyro_radps.empty();
  if (gyro && r.gyro_radps.size() != r.size())
    throw Error("spin segments: " + std::to_string(r.gyro_radps.size()) + " gyro samples for " +
                std::to_string(r.size()) + " accelerometer samples");
  const std::int64_t trim_ns = units::s_to_ns(trim_s);
  for (const SpinWindow& sw : windows) {
    const std::string& at = sw.label;
    if (!sw.up_B) throw Error(at + ": no gravity direction for the spin (the pose it follows is unknown)");
    const Vec3 n = sw.axis_B.normalized();
    if (n.cross(*sw.up_B).norm() > kAxisAlongUpTolerance)
      throw Error(at + ": spin axis " + fmt(n) + " is not along the gravity direction " + fmt(*sw.up_B) +
                  " of the pose it follows, so gravity turns in the body during the spin; spin about the "
                  "vertical");
    const auto first_at = [&](std::int64_t t) {
      return static_cast<std::size_t>(std::lower_bound(r.t_ns.begin(), r.t_ns.end(), t) - r.t_ns.begin());
    };
    const auto end_at = [&](std::int64_t t) {
      return static_cast<std::size_t>(std::upper_bound(r.t_ns.begin(), r.t_ns.end(), t) - r.t_ns.begin());
    };
    std::size_t lo = first_at(sw.steady_start_ns), hi = end_at(sw.steady_end_ns);
    SpinObservation o;
    o.label = at;
    o.up_B = *sw.up_B;
    if (gyro && hi > lo) {
      // The plateau: median rate over the commanded steady part, then the longest run of samples
      // near it inside the whole segment (the spin-up and spin-down ends excluded by the rate).
      Vec3 med;
      for (int a = 0; a < 3; ++a) {
        std::vector<double> v;
        for (std::size_t k = lo; k < hi; ++k) v.push_back(r.gyro_radps[k](a));
        std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
        med(a) = v[v.size() / 2];
      }
      // Gyro columns that show no spin (e.g. written as zeros) do not count: the schedule's rate.
      if (med.norm() < 0.5 * std::abs(sw.rate_radps)) hi = lo = 0;
      const double tol = kSteadyRateTolerance * med.norm();
      std::size_t best_lo = lo, best_hi = lo, run = 0;
      const std::size_t s0 = first_at(sw.start_ns), s1 = end_at(sw.end_ns);
      for (std::size_t k = s0; k < s1; ++k) {
        if ((r.gyro_radps[k] - med).norm() <= tol) {
          if (run == 0) run = k + 1;  // start index + 1
          if (k + 1 - (run - 1) > best_hi - best_lo) best_lo = run - 1, best_hi = k + 1;
        } else {
          run = 0;
        }
      }
      if (hi > lo) {
        lo = best_lo;
        hi = best_hi;
        o.rate_source = "gyro";
      }
    }
    if (o.rate_source.empty()) {
      lo = first_at(sw.steady_start_ns);
      hi = end_at(sw.steady_end_ns);
      o.rate_source = "schedule";
    }
    // Trim both ends (the steady part's edges carry what is left of the ramps and the filter).
    if (hi > lo) {
      const std::int64_t t0 = r.t_ns[lo] + trim_ns, t1 = r.t_ns[hi - 1] - trim_ns;
      lo = first_at(t0);
      hi = end_at(t1);
    }
    if (hi < lo + 2)
      throw Error(at + ": fewer than 2 samples in the steady part of the spin (" +
                  std::to_string(hi > lo ? hi - lo : 0) + " after the trim of " + fmt(trim_s) + " s)");
    const double N = static_cast<double>(hi - lo);
    Vec3 s = Vec3::Zero(), ss = Vec3::Zero();
    Mat3 W = Mat3::Zero();
    Vec3 wbar = Vec3::Zero();
    for (std::size_t k = lo; k < hi; ++k) s += r.y_mps2[k];
    o.mean_mps2 = s / N;
    for (std::size_t k = lo; k < hi; ++k) ss += (r.y_mps2[k] - o.mean_mps2).cwiseAbs2();
    o.sd_mps2 = (ss / N).cwiseSqrt();
    if (o.rate_source == "gyro") {
      for (std::size_t k = lo; k < hi; ++k) {
        W += centripetal_matrix(r.gyro_radps[k]);
        wbar += r.gyro_radps[k];
      }
      o.W_B = W / N;
      o.omega_B_radps = wbar / N;
    } else {
      o.omega_B_radps = sw.rate_radps * n;
      o.W_B = centripetal_matrix(o.omega_B_radps);
    }
    o.samples = N;
    o.start_ns = r.t_ns[lo];
    o.end_ns = r.t_ns[hi - 1];
    out.push_back(o);
  }
  return out;
}

std::vector<std::string> spin_parameter_names(bool size_effect) {
  std::vector<std::string> n = {"lever_x", "lever_y", "lever_z"};
  if (size_effect)
    for (const char* a : {"y", "z"})
      for (const char* c : {"x", "y", "z"}) n.push_back(std::string("size_") + a + "_" + c);
  return n;
}

Eigen::VectorXd spin_parameters_of(const Vec3& lever, const std::array<Vec3, 3>& r, bool size_effect) {
  Eigen::VectorXd t(theta_size(size_effect));
  t.head<3>() = lever + r[0];
  if (size_effect) {
    t.segment<3>(3) = r[1] - r[0];
    t.segment<3>(6) = r[2] - r[0];
  }
  return t;
}

SpinGeometry spin_geometry(const std::vector<SpinObservation>& spins, bool size_effect) {
  const int q = theta_size(size_effect);
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(q, q);
  for (const SpinObservation& s : spins)
    for (int i = 0; i < 3; ++i) {
      const Eigen::RowVectorXd row = s.W_B.row(i) * point_map(i, size_effect);
      info += row.transpose() * row;
    }
  SpinGeometry g;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(info);
  const double lmax = std::max(es.eigenvalues().maxCoeff(), 0.0);
  std::vector<int> cols;
  for (int e = 0; e < q; ++e)
    if (lmax > 0.0 && es.eigenvalues()(e) > kSeenTolerance * lmax) cols.push_back(e);
  g.basis.resize(q, static_cast<Eigen::Index>(cols.size()));
  for (std::size_t c = 0; c < cols.size(); ++c)
    g.basis.col(static_cast<Eigen::Index>(c)) = es.eigenvectors().col(cols[c]);
  const Eigen::MatrixXd P = g.basis * g.basis.transpose();
  const auto names = spin_parameter_names(size_effect);
  std::vector<std::string> missing;
  for (int j = 0; j < q; ++j) {
    if ((Eigen::VectorXd::Unit(q, j) - P.col(j)).norm() < 1e-6)
      g.determined.push_back(j);
    else {
      g.undetermined.push_back(j);
      missing.push_back(names[static_cast<std::size_t>(j)]);
    }
  }
  if (!missing.empty()) {
    std::string axes;
    for (const auto& s : spins) axes += (axes.empty() ? "" : ", ") + fmt(Vec3(s.omega_B_radps.normalized()));
    g.reason = "spins about " + (axes.empty() ? std::string("no axis") : axes) + " do not see " +
               join(missing) +
               " (a spin about n shows axis i its point only along n_i n − e_i: nothing along the spin "
               "axis, and a component off axis i only for an axis tilted between the two)";
  }
  return g;
}

Eigen::MatrixXd spin_information(const Mat3& M, const Eigen::VectorXd& theta, const SpinGeometry& geo,
                                 const std::vector<Vec3>& u_static, const std::vector<Vec3>& w_static,
                                 const std::vector<SpinObservation>& spins, const std::vector<Vec3>& w_spin,
                                 double g, bool size_effect) {
  const auto q = geo.basis.cols();
  const Eigen::Index n = 12 + q;
  Eigen::MatrixXd F = Eigen::MatrixXd::Zero(n, n);
  const auto add = [&](const Vec3& u, const Mat3& W, const Vec3& w) {
    for (int i = 0; i < 3; ++i) {
      const Eigen::MatrixXd A = point_map(i, size_effect);
      const Vec3 p = A * theta;
      Eigen::RowVectorXd J = Eigen::RowVectorXd::Zero(n);
      J.segment<3>(3 * i) = (g * u + W * p).transpose();
      J(9 + i) = 1.0;
      if (q > 0) J.tail(q) = M.row(i) * W * A * geo.basis;
      F += w(i) * J.transpose() * J;
    }
  };
  for (std::size_t k = 0; k < u_static.size(); ++k) add(u_static[k], Mat3::Zero(), w_static[k]);
  for (std::size_t s = 0; s < spins.size(); ++s) add(spins[s].up_B, spins[s].W_B, w_spin[s]);
  return F;
}

Eigen::MatrixXd spin_covariance(const Eigen::MatrixXd& F, const SpinGeometry& geo) {
  const auto q = geo.basis.cols();
  const Eigen::MatrixXd C = F.ldlt().solve(Eigen::MatrixXd::Identity(F.rows(), F.cols()));
  const Eigen::MatrixXd Ct = geo.basis * C.bottomRightCorner(q, q) * geo.basis.transpose();
  const auto d = static_cast<Eigen::Index>(geo.determined.size());
  Eigen::MatrixXd out(d, d);
  for (Eigen::Index a = 0; a < d; ++a)
    for (Eigen::Index b = 0; b < d; ++b) out(a, b) = Ct(geo.determined[a], geo.determined[b]);
  return out;
}

namespace {

Estimate spin_fit(const std::string& method, const CalibInput& in, bool size_effect) {
  detail::check_input(method, in, true, 4);
  if (in.spins.empty())
    throw Error(method + ": no spin segments (schedule.spins: spins about the vertical after a pose)");
  const double g = in.gravity_mps2;
  const std::vector<Vec3> w_static = detail::weights(method, in);
  std::vector<Vec3> u(in.poses.size());
  for (std::size_t k = 0; k < u.size(); ++k) u[k] = *in.poses[k].up_B;
  std::vector<Vec3> w_spin(in.spins.size(), Vec3::Ones());
  for (std::size_t s = 0; s < in.spins.size(); ++s) {
    const SpinObservation& o = in.spins[s];
    if (!o.mean_mps2.allFinite() || !o.W_B.allFinite() || !o.up_B.allFinite())
      throw Error(method + ": " + o.label + ": non-finite mean, rate or direction");
    if (in.noise_from_residuals) continue;
    if (!(o.samples >= 1.0) || !(o.sd_mps2.array() > 0.0).all())
      throw Error(method + ": " + o.label + " has samples = " + fmt(o.samples) + ", sd_mps2 = " +
                  fmt(o.sd_mps2) + ": no noise information; give n and sd > 0, or set noise_from_residuals");
    w_spin[s] = (o.samples / o.sd_mps2.array().square()).matrix();
  }
  const SpinGeometry geo = spin_geometry(in.spins, size_effect);
  const auto names_all = spin_parameter_names(size_effect);
  Estimate e = detail::base_estimate(method, in);
  for (int j : geo.undetermined)
    e.observability.undetermined.push_back(names_all[static_cast<std::size_t>(j)]);
  e.observability.reason = geo.reason;
  e.observability.ok = geo.undetermined.empty();
  if (geo.determined.empty()) throw Error(method + ": nothing determined: " + geo.reason);

  // Start: M, b from the static poses alone (per axis: y_i = [g uᵀ, 1] [M_i; b_i]), θ = 0.
  const std::size_t K = u.size();
  Mat3 M;
  Vec3 b;
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd A(K, 4);
    Eigen::VectorXd y(K);
    for (std::size_t k = 0; k < K; ++k) {
      const double sw = std::sqrt(w_static[k](i));
      A.row(static_cast<Eigen::Index>(k)) << sw * g * u[k].transpose(), sw;
      y(static_cast<Eigen::Index>(k)) = sw * in.poses[k].mean_mps2(i);
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
    if (qr.rank() < 4)
      throw Error(method +
                  ": the static poses do not determine the linear model (directions in one plane or "
                  "fewer than 4)");
    const Eigen::Vector4d x = qr.solve(y);
    M.row(i) = x.head<3>().transpose();
    b(i) = x(3);
  }
  const auto q = geo.basis.cols();
  Eigen::VectorXd z = Eigen::VectorXd::Zero(q);
  const auto residuals = [&](const Mat3& Mx, const Vec3& bx, const Eigen::VectorXd& zx, double* rss) {
    const Eigen::VectorXd th = geo.basis * zx;
    Eigen::VectorXd g_x = Eigen::VectorXd::Zero(12 + q);  // Jᵀ W r
    double chi2 = 0.0, ss = 0.0;
    const auto add = [&](const Vec3& uu, const Mat3& W, const Vec3& m, const Vec3& w) {
      for (int i = 0; i < 3; ++i) {
        const Eigen::MatrixXd A = point_map(i, size_effect);
        const Vec3 v = g * uu + W * (A * th);
        const double r = m(i) - (Mx.row(i).dot(v) + bx(i));
        Eigen::RowVectorXd J = Eigen::RowVectorXd::Zero(12 + q);
        J.segment<3>(3 * i) = v.transpose();
        J(9 + i) = 1.0;
        J.tail(q) = Mx.row(i) * W * A * geo.basis;
        g_x += w(i) * r * J.transpose();
        chi2 += w(i) * r * r;
        ss += r * r;
      }
    };
    for (std::size_t k = 0; k < K; ++k) add(u[k], Mat3::Zero(), in.poses[k].mean_mps2, w_static[k]);
    for (std::size_t s = 0; s < in.spins.size(); ++s)
      add(in.spins[s].up_B, in.spins[s].W_B, in.spins[s].mean_mps2, w_spin[s]);
    if (rss) *rss = ss;
    return std::make_pair(g_x, chi2);
  };
  int it = 0;
  for (; it < 50; ++it) {
    const Eigen::VectorXd th = geo.basis * z;
    const Eigen::MatrixXd F = spin_information(M, th, geo, u, w_static, in.spins, w_spin, g, size_effect);
    const Eigen::VectorXd grad = residuals(M, b, z, nullptr).first;
    const Eigen::VectorXd dx = F.ldlt().solve(grad);
    if (!dx.allFinite()) throw Error(method + ": the normal equations are singular");
    for (int i = 0; i < 3; ++i) M.row(i) += dx.segment<3>(3 * i).transpose();
    b += dx.segment<3>(9);
    z += dx.tail(q);
    if (dx.tail(q).norm() <= 1e-14 * std::max(1e-3, z.norm()) &&
        dx.head(12).norm() <= 1e-14 * std::max(1.0, M.norm() + b.norm())) {
      ++it;
      break;
    }
  }
  const Eigen::VectorXd th = geo.basis * z;
  double ss = 0.0;
  e.chi2 = residuals(M, b, z, &ss).second;
  const std::size_t comps = 3 * (K + in.spins.size());
  e.dof = static_cast<int>(comps) - static_cast<int>(12 + q);
  e.residual_rms_mps2 = std::sqrt(ss / static_cast<double>(comps));
  const Eigen::MatrixXd F = spin_information(M, th, geo, u, w_static, in.spins, w_spin, g, size_effect);
  e.covariance = spin_covariance(F, geo);
  if (in.noise_from_residuals) e.covariance *= e.dof > 0 ? e.chi2 / e.dof : 0.0;
  e.iterations = it;
  for (int j : geo.determined) e.names.push_back(names_all[static_cast<std::size_t>(j)]);
  e.values.resize(static_cast<Eigen::Index>(geo.determined.size()));
  for (std::size_t a = 0; a < geo.determined.size(); ++a)
    e.values(static_cast<Eigen::Index>(a)) = th(geo.determined[a]);
  model::LinearCalibration lc;
  lc.M = M;
  lc.b_mps2 = b;
  e.linear = lc;
  if (e.dof > 0 && !in.noise_from_residuals) {
    e.chi2_per_dof = e.chi2 / e.dof;
  }
  std::string sources;
  for (const auto& s : in.spins)
    sources += (sources.empty() ? "" : ", ") + s.label + ": rate from " + s.rate_source;
  e.notes.push_back("spin rates: " + sources);
  e.notes.push_back(std::string("joint fit of M, b and ") +
                    (size_effect ? "the three axis points" : "one lever arm for all axes") +
                    " over the static poses and the steady spins; lever arm = the x axis's point from the "
                    "rotation point, body axes, m" +
                    (size_effect ? "; size_<axis>_<c> = that axis's point minus the x axis's" : ""));
  if (!geo.undetermined.empty()) e.notes.push_back("undetermined (no value): " + geo.reason);
  return e;
}

}  // namespace

Estimate spin_lever_arm(const CalibInput& in) { return spin_fit("spin_lever_arm", in, false); }
Estimate spin_size_effect(const CalibInput& in) { return spin_fit("spin_size_effect", in, true); }

}  // namespace accelbench::calib
