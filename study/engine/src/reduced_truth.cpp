#include "accelbench/study/engine/reduced_truth.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "accelbench/calib/tumble.hpp"
#include "accelbench/model/accelerometer.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/io/trials_csv.hpp"  // kNaN

namespace accelbench::study {

namespace {

// The estimators' default direction tolerance (calib::CalibInput::direction_tolerance_rad).
constexpr double kDirectionTolRad = 1e-6;

int axis_of_letter(char c) { return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : -1; }

/// First pose whose up_B is along s·e_a, as the estimators pick it; -1 none.
int pose_along(const std::vector<ReducedPose>& poses, int a, double s) {
  for (std::size_t k = 0; k < poses.size(); ++k)
    if (poses[k].up_B.dot(s * Vec3::Unit(a)) >= std::cos(kDirectionTolRad)) return static_cast<int>(k);
  return -1;
}

Vec3 noise_free(const model::DeterministicModel& m, const Vec3& turn_on, const ReducedPose& p, double g) {
  const Vec3 zero = Vec3::Zero();
  return m.output<double>(g * p.up_B, zero, zero, p.temperature_c) + turn_on;
}

}  // namespace

ReducedTruthBound two_point_truth_bound(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                        const std::vector<ReducedPose>& poses, int axis, double g) {
  if (axis < 0 || axis > 2) throw Error("two_point truth: axis " + std::to_string(axis) + " not in 0..2");
  const int plus = pose_along(poses, axis, 1.0), minus = pose_along(poses, axis, -1.0);
  if (plus < 0 || minus < 0)
    throw Error("two_point truth: no pose along " + std::string(plus < 0 ? "+" : "-") + "e_" +
                std::to_string(axis));
  const model::DeterministicModel m(det);
  const auto& pp = poses[static_cast<std::size_t>(plus)];
  const auto& pm = poses[static_cast<std::size_t>(minus)];
  const double y1 = noise_free(m, turn_on_bias_mps2, pp, g)(axis);
  const double y2 = noise_free(m, turn_on_bias_mps2, pm, g)(axis);
  ReducedTruthBound r;
  r.truth.resize(2);
  r.truth << (y1 - y2) / (2 * g), (y1 + y2) / 2;
  // m± = b ± k g: rows [±g, 1].
  Eigen::Matrix2d info = Eigen::Matrix2d::Zero();
  for (const auto& [s, w] : {std::pair{1.0, pp.weight(axis)}, std::pair{-1.0, pm.weight(axis)}}) {
    const Eigen::Vector2d h(s * g, 1.0);
    info += w * h * h.transpose();
  }
  r.bound = invert_information(info);
  return r;
}

ReducedTruthBound planar_four_truth_bound(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                          const std::vector<ReducedPose>& poses,
                                          const std::vector<std::string>& names, double g) {
  std::vector<int> axes;  // the named axes, in order of first appearance
  for (const auto& n : names) {
    const auto u = n.find('_');
    const int a = (u != std::string::npos && u + 2 == n.size()) ? axis_of_letter(n.back()) : -1;
    const std::string what = u == std::string::npos ? n : n.substr(0, u);
    if (a < 0 || (what != "k" && what != "b" && what != "alpha"))
      throw Error("planar_four truth: unknown parameter '" + n + "'");
    if (std::find(axes.begin(), axes.end(), a) == axes.end()) axes.push_back(a);
  }
  if (axes.size() != 2)
    throw Error("planar_four truth: the estimate names " + std::to_string(axes.size()) +
                " axes, expected the two of one plane");
  const model::DeterministicModel m(det);
  const double nan3[3] = {kNaN, kNaN, kNaN};
  std::array<std::array<double, 3>, 3> value{};  // [axis] (k, b, alpha)
  for (auto& v : value) std::copy(nan3, nan3 + 3, v.begin());
  std::array<Eigen::Matrix3d, 3> info{};
  for (int q = 0; q < 2; ++q) {
    const int i = axes[static_cast<std::size_t>(q)], j = axes[static_cast<std::size_t>(1 - q)];
    const std::array<int, 4> at = {pose_along(poses, i, 1), pose_along(poses, i, -1), pose_along(poses, j, 1),
                                   pose_along(poses, j, -1)};
    for (int t = 0; t < 4; ++t)
      if (at[static_cast<std::size_t>(t)] < 0)
        throw Error(std::string("planar_four truth: no pose along ") + (t % 2 ? "-" : "+") +
                    "xyz"[t < 2 ? i : j]);
    Eigen::Vector4d y, w;
    for (int t = 0; t < 4; ++t) {
      const auto& p = poses[static_cast<std::size_t>(at[static_cast<std::size_t>(t)])];
      y(t) = noise_free(m, turn_on_bias_mps2, p, g)(i);
      w(t) = p.weight(i);
    }
    const double A = (y(0) - y(1)) / 2, B = (y(2) - y(3)) / 2;
    const double k = std::hypot(A, B) / g, alpha = std::atan2(B, A);
    value[static_cast<std::size_t>(i)] = {k, y.sum() / 4, alpha};
    // m(±i) = b ± g k cos α, m(±j) = b ± g k sin α; columns ∂/∂(k, b, α).
    const double c = std::cos(alpha), s = std::sin(alpha);
    Eigen::Matrix<double, 4, 3> J;
    J << g * c, 1, -g * k * s,  //
        -g * c, 1, g * k * s,   //
        g * s, 1, g * k * c,    //
        -g * s, 1, -g * k * c;
    info[static_cast<std::size_t>(i)] = J.transpose() * w.asDiagonal() * J;
  }
  ReducedTruthBound r;
  const auto n = static_cast<Eigen::Index>(names.size());
  r.truth.resize(n);
  Eigen::MatrixXd I = Eigen::MatrixXd::Zero(n, n);
  std::vector<std::pair<int, int>> slot(names.size());  // (axis, 0 k | 1 b | 2 alpha)
  for (std::size_t q = 0; q < names.size(); ++q) {
    const int a = axis_of_letter(names[q].back());
    const std::string what = names[q].substr(0, names[q].find('_'));
    slot[q] = {a, what == "k" ? 0 : what == "b" ? 1 : 2};
    r.truth(static_cast<Eigen::Index>(q)) =
        value[static_cast<std::size_t>(a)][static_cast<std::size_t>(slot[q].second)];
  }
  for (std::size_t u = 0; u < names.size(); ++u)
    for (std::size_t v = 0; v < names.size(); ++v)
      if (slot[u].first == slot[v].first)
        I(static_cast<Eigen::Index>(u), static_cast<Eigen::Index>(v)) =
            info[static_cast<std::size_t>(slot[u].first)](slot[u].second, slot[v].second);
  r.bound = invert_information(I);
  return r;
}

Eigen::Matrix<double, 7, 1> tumble_harmonics(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                             int i, int j, int p, double g, double temperature_c) {
  const model::DeterministicModel m(det);
  const Mat3& t = m.TC();
  const double dtheta = temperature_c - det.theta0_c;
  const double K0 = det.K0_mps2(i) + turn_on_bias_mps2(i) + det.TB_mps2_per_K(i) * dtheta;
  const double K1 = m.K1()(i) * (1 + det.TSF_per_K(i) * dtheta);
  const double A = t(i, j), B = t(i, p), r2 = A * A + B * B;
  const double K2 = det.K2_per_mps2(i), K3 = det.K3_per_mps2sq(i);
  const double g2 = g * g, g3 = g2 * g;
  Eigen::Matrix<double, 7, 1> x;  // x_i(θ): 1, cos θ, sin θ, cos 2θ, sin 2θ, cos 3θ, sin 3θ
  x << K2 * g2 * r2 / 2, g * A * (1 + 0.75 * K3 * g2 * r2), g * B * (1 + 0.75 * K3 * g2 * r2),
      K2 * g2 * (A * A - B * B) / 2, K2 * g2 * A * B, K3 * g3 * (A * A * A - 3 * A * B * B) / 4,
      K3 * g3 * (3 * A * A * B - B * B * B) / 4;
  const std::array<std::pair<int, double>, 2> cross = {std::pair{(i + 1) % 3, det.Kip_per_mps2(i)},
                                                       std::pair{(i + 2) % 3, det.Kio_per_mps2(i)}};
  for (const auto& [q, Kq] : cross) {
    const double a = t(q, j), b = t(q, p);
    x(0) += Kq * g2 * (A * a + B * b) / 2;
    x(3) += Kq * g2 * (A * a - B * b) / 2;
    x(4) += Kq * g2 * (A * b + B * a) / 2;
  }
  Eigen::Matrix<double, 7, 1> y = K1 * x;
  y(0) += K0;
  return y;
}

namespace {

// One tumble parameter as a function of the fitted coefficients c (by column, NaN unseen):
// its value and gradient, the inversion of calib/src/tumble.cpp.
struct TumbleParam {
  double value = kNaN;
  std::array<double, calib::kTumbleColumnsMax> grad{};
};

TumbleParam tumble_param(const std::string& kind, const std::array<double, calib::kTumbleColumnsMax>& c,
                         double g) {
  TumbleParam r;
  const double K1 = (c[1] - 3 * c[5]) / g;
  // Q = κ c_h / K1: ∂Q/∂c_h = κ/K1, and through K1: ∂Q/∂c1 −= Q/(K1 g), ∂Q/∂c3 += 3Q/(K1 g).
  const auto over_K1 = [&](int h, double kappa) {
    r.value = kappa * c[static_cast<std::size_t>(h)] / K1;
    r.grad[static_cast<std::size_t>(h)] += kappa / K1;
    r.grad[1] -= r.value / (K1 * g);
    r.grad[5] += 3 * r.value / (K1 * g);
  };
  if (kind == "K0") {
    r.value = c[0] - c[3];
    r.grad[0] = 1;
    r.grad[3] = -1;
  } else if (kind == "K1") {
    r.value = K1;
    r.grad[1] = 1 / g;
    r.grad[5] = -3 / g;
  } else if (kind == "K1eff") {
    r.value = c[1] / g;
    r.grad[1] = 1 / g;
  } else if (kind == "K3") {
    over_K1(5, 4 / (g * g * g));
  } else if (kind == "K2") {
    over_K1(3, 2 / (g * g));
  } else if (kind == "Kip" || kind == "Kio") {
    over_K1(4, 2 / (g * g));
  } else if (kind == "delta") {
    over_K1(2, 1 / g);
  } else if (kind == "dK1") {
    over_K1(calib::kTumbleAsymmetryColumn, 1 / g);
  } else {
    throw Error("ieee1293_tumble truth: unknown parameter kind '" + kind + "'");
  }
  return r;
}

// The asymmetry's share of sensor axis i's noise-free output at a pose, K1 δK1 sgn(u_i) x_i: the
// model with and without δK1 (sgn of the sensitive-axis input, through mounting and misalignment).
double asymmetry_part(const model::Deterministic& det, int i, const ReducedPose& p, double g) {
  model::Deterministic sym = det;
  sym.dK1_asym.setZero();
  const Vec3 zero = Vec3::Zero(), f = g * p.up_B;
  return model::DeterministicModel(det).output<double>(f, zero, zero, p.temperature_c)(i) -
         model::DeterministicModel(sym).output<double>(f, zero, zero, p.temperature_c)(i);
}

}  // namespace

ReducedTruthBound tumble_truth_bound(const model::Deterministic& det, const Vec3& turn_on_bias_mps2,
                                     const std::vector<ReducedPose>& poses,
                                     const std::vector<std::string>& names, double g) {
  if (poses.empty()) throw Error("ieee1293_tumble truth: no poses");
  int k_axis = -1;
  for (int a = 0; a < 3 && k_axis < 0; ++a) {
    bool all = true;
    for (const auto& p : poses)
      all = all && std::abs(p.up_B.dot(Vec3::Unit(a))) <= std::sin(kDirectionTolRad);
    if (all) k_axis = a;
  }
  if (k_axis < 0) throw Error("ieee1293_tumble truth: the poses are not one tumble plane about a body axis");
  const auto K = static_cast<Eigen::Index>(poses.size());
  const auto n = static_cast<Eigen::Index>(names.size());
  ReducedTruthBound r;
  r.truth = Eigen::VectorXd::Constant(n, kNaN);
  Eigen::MatrixXd bound = Eigen::MatrixXd::Zero(n, n);
  bool have_bound = true;
  for (int i = 0; i < 3; ++i) {
    // Angles: axis i against its plane partner; the tumble axis uses the first in-plane pair,
    // as the estimator does.
    const int j = i == k_axis ? (k_axis + 1) % 3 : i;
    const int p = 3 - j - k_axis;
    std::vector<Eigen::Index> mine;  // name indices of this axis
    std::vector<std::string> kinds;
    for (Eigen::Index q = 0; q < n; ++q) {
      const std::string& nm = names[static_cast<std::size_t>(q)];
      const auto u = nm.find('_');
      if (u == std::string::npos) throw Error("ieee1293_tumble truth: unknown parameter '" + nm + "'");
      const std::string kind = nm.substr(0, u);
      const std::string rest = nm.substr(u + 1);
      const bool ours =
          kind == "delta" ? rest == std::to_string(i) + "_" + std::to_string(p) : rest == std::to_string(i);
      if (ours) {
        mine.push_back(q);
        kinds.push_back(kind);
      }
    }
    if (mine.empty()) continue;
    // The asymmetry is in the estimator's model (and so in the truth) only when it fitted dK1.
    const bool asym = std::find(kinds.begin(), kinds.end(), "dK1") != kinds.end();
    const int ncol = asym ? calib::kTumbleColumnsMax : calib::kTumbleColumns;
    Eigen::MatrixXd X7(K, 7), Xf(K, ncol);
    Eigen::VectorXd y(K), w(K);
    for (Eigen::Index k = 0; k < K; ++k) {
      const auto& ps = poses[static_cast<std::size_t>(k)];
      const double th = calib::tumble_angle(ps.up_B, j, p);
      X7.row(k) << calib::tumble_row(th), std::sin(3 * th);
      y(k) = X7.row(k).dot(tumble_harmonics(det, turn_on_bias_mps2, i, j, p, g, ps.temperature_c));
      Xf.row(k).head(calib::kTumbleColumns) = X7.row(k).head(calib::kTumbleColumns);
      if (asym) {
        Xf(k, calib::kTumbleAsymmetryColumn) = calib::tumble_asymmetry_column(th);
        y(k) += asymmetry_part(det, i, ps, g);
      }
      w(k) = ps.weight(i);
    }
    // The columns the estimator fits: only the constant for the tumble axis.
    std::vector<int> cols;
    if (i == k_axis) {
      cols = {0, 1, 2};  // the constant and the axis's own misalignment toward the plane
    } else {
      const auto seen = calib::tumble_columns_seen(Xf);
      for (int c = 0; c < ncol; ++c)
        if (seen[static_cast<std::size_t>(c)] == calib::HarmonicSeen::seen) cols.push_back(c);
    }
    const auto nc = static_cast<Eigen::Index>(cols.size());
    Eigen::MatrixXd Xs(K, nc);
    for (Eigen::Index c = 0; c < nc; ++c) Xs.col(c) = Xf.col(cols[static_cast<std::size_t>(c)]);
    // Fitted coefficients of the noise-free means: the weighted projection (equal weights where
    // the poses carry none, so the truth is defined for a noise-free sensor too).
    const Eigen::VectorXd wt = (w.array() > 0).all() ? w : Eigen::VectorXd::Ones(K);
    const Eigen::MatrixXd Ic = Xs.transpose() * wt.asDiagonal() * Xs;
    const Eigen::VectorXd coef = Ic.ldlt().solve(Xs.transpose() * wt.asDiagonal() * y);
    std::array<double, calib::kTumbleColumnsMax> c_by{};
    c_by.fill(kNaN);
    for (Eigen::Index c = 0; c < nc; ++c)
      c_by[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)])] = coef(c);
    const std::optional<Eigen::MatrixXd> Cc =
        (w.array() > 0).all() ? invert_information(Xs.transpose() * w.asDiagonal() * Xs) : std::nullopt;
    if (!Cc) have_bound = false;
    Eigen::MatrixXd G = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(mine.size()), nc);
    for (std::size_t q = 0; q < mine.size(); ++q) {
      TumbleParam tp;
      if (i == k_axis) {
        if (kinds[q] != "K0")
          throw Error("ieee1293_tumble truth: '" + names[static_cast<std::size_t>(mine[q])] +
                      "' of the tumble axis (only K0 is seen)");
        tp.value = coef(0);
        tp.grad[0] = 1;
      } else {
        tp = tumble_param(kinds[q], c_by, g);
      }
      r.truth(mine[q]) = tp.value;
      for (Eigen::Index c = 0; c < nc; ++c)
        G(static_cast<Eigen::Index>(q), c) =
            tp.grad[static_cast<std::size_t>(cols[static_cast<std::size_t>(c)])];
    }
    if (Cc) {
      const Eigen::MatrixXd B = G * (*Cc) * G.transpose();
      for (std::size_t u = 0; u < mine.size(); ++u)
        for (std::size_t v = 0; v < mine.size(); ++v)
          bound(mine[u], mine[v]) = B(static_cast<Eigen::Index>(u), static_cast<Eigen::Index>(v));
    }
  }
  for (Eigen::Index q = 0; q < n; ++q)
    if (!std::isfinite(r.truth(q)))
      throw Error("ieee1293_tumble truth: parameter '" + names[static_cast<std::size_t>(q)] +
                  "' is not one this tumble plane defines");
  if (have_bound) r.bound = bound;
  return r;
}

}  // namespace accelbench::study
