// The search of `accelbench design`: candidate schedules, their bound and objective, and a
// quasi-Newton refinement of directions and dwells (design_search.hpp has the equations).
#include "accelbench/study/scale/design_search.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

namespace accelbench::study::design_detail {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// Optimiser variables: per pose a free 3-vector (its direction) and a logit of its dwell share.
struct Layout {
  int n = 0;
  double free_s = 0.0;  ///< dwell time above n · min_dwell_s, split by the softmax of the logits
};

std::vector<Pose> decode(const Model& m, const Layout& lay, const Eigen::VectorXd& x) {
  std::vector<Pose> poses(static_cast<std::size_t>(lay.n));
  const Eigen::VectorXd z = x.tail(lay.n);
  const double zmax = z.maxCoeff();
  const Eigen::VectorXd e = (z.array() - zmax).exp();
  const double sum = e.sum();
  for (int k = 0; k < lay.n; ++k) {
    const Vec3 v = x.segment<3>(3 * k);
    const double norm = v.norm();
    poses[static_cast<std::size_t>(k)].up_B = norm > 0 ? Vec3(v / norm) : Vec3::UnitZ();
    poses[static_cast<std::size_t>(k)].dwell_s = m.min_dwell_s + lay.free_s * e(k) / sum;
  }
  return poses;
}

/// log of the objective's smooth form: the worst case through a q-norm (q = 24: within 1.5 % of
/// the maximum for 12 parameters, and differentiable).
double smooth_log(const Criterion& c, const std::optional<Eigen::MatrixXd>& cov) {
  if (!cov) return kInf;
  const Eigen::MatrixXd& C = *cov;
  if (c.kind == Kind::d_optimal) return std::log(objective(c, cov));
  std::vector<double> a;
  for (Eigen::Index j = 0; j < C.rows(); ++j) {
    if (!c.mask[static_cast<std::size_t>(j)]) continue;
    const double v = C(j, j) * c.weight(j) * c.weight(j);
    if (!(std::isfinite(v) && v > 0)) return kInf;
    a.push_back(0.5 * std::log(v));
  }
  if (a.empty()) return kInf;
  const double q = c.kind == Kind::worst ? 24.0 : 2.0;
  const double amax = *std::max_element(a.begin(), a.end());
  double s = 0.0;
  for (double v : a) s += std::exp(q * (v - amax));
  return amax + std::log(s / static_cast<double>(a.size())) / q;
}

double smooth_value(const Model& m, const Criterion& c, const Layout& lay, const Eigen::VectorXd& x) {
  return smooth_log(c, m.bound(intervals(m, decode(m, lay, x))));
}

Eigen::VectorXd gradient(const Model& m, const Criterion& c, const Layout& lay, const Eigen::VectorXd& x) {
  Eigen::VectorXd g(x.size());
  Eigen::VectorXd xp = x;
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    const double h = 1e-6;
    xp(i) = x(i) + h;
    const double fp = smooth_value(m, c, lay, xp);
    xp(i) = x(i) - h;
    const double fm = smooth_value(m, c, lay, xp);
    xp(i) = x(i);
    g(i) = std::isfinite(fp) && std::isfinite(fm) ? (fp - fm) / (2 * h) : 0.0;
  }
  return g;
}

/// Quasi-Newton (BFGS, Armijo backtracking) on the smooth objective from x.
Eigen::VectorXd refine(const Model& m, const Criterion& c, const Layout& lay, Eigen::VectorXd x,
                       int iterations) {
  double f = smooth_value(m, c, lay, x);
  if (!std::isfinite(f)) return x;
  Eigen::VectorXd g = gradient(m, c, lay, x);
  const Eigen::Index dim = x.size();
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(dim, dim);
  bool scaled = false;
  for (int it = 0; it < iterations; ++it) {
    Eigen::VectorXd p = -H * g;
    if (!scaled) p *= 0.1 / std::max(g.norm(), 1e-12);  // first step: 0.1 in variable space
    if (g.dot(p) >= 0) {
      H.setIdentity();
      scaled = false;
      p = -g * (0.1 / std::max(g.norm(), 1e-12));
    }
    double alpha = 1.0, f_new = kInf;
    Eigen::VectorXd x_new;
    for (int ls = 0; ls < 30; ++ls, alpha *= 0.5) {
      x_new = x + alpha * p;
      f_new = smooth_value(m, c, lay, x_new);
      if (std::isfinite(f_new) && f_new <= f + 1e-4 * alpha * g.dot(p)) break;
      f_new = kInf;
    }
    if (!std::isfinite(f_new)) break;
    // Directions back to unit length: the objective does not depend on it, the step sizes do.
    for (int k = 0; k < lay.n; ++k) x_new.segment<3>(3 * k).normalize();
    f_new = smooth_value(m, c, lay, x_new);
    const Eigen::VectorXd g_new = gradient(m, c, lay, x_new);
    const Eigen::VectorXd s = x_new - x, y = g_new - g;
    const double sy = s.dot(y);
    const double change = f - f_new;
    x = x_new;
    g = g_new;
    f = f_new;
    if (sy > 1e-14) {
      if (!scaled) {
        H = Eigen::MatrixXd::Identity(dim, dim) * (sy / y.squaredNorm());
        scaled = true;
      }
      const double rho = 1.0 / sy;
      const Eigen::MatrixXd I = Eigen::MatrixXd::Identity(dim, dim);
      H = (I - rho * s * y.transpose()) * H * (I - rho * y * s.transpose()) + rho * s * s.transpose();
    }
    if (std::abs(change) < 1e-10 * (1.0 + std::abs(f))) break;
  }
  return x;
}

double angle_rad(const Vec3& a, const Vec3& b) { return std::atan2(a.cross(b).norm(), a.dot(b)); }

}  // namespace

double duration_s(const Model& m, const std::vector<Pose>& poses) {
  double t = m.rest_s + m.move_s * static_cast<double>(poses.empty() ? 0 : poses.size() - 1);
  for (const auto& p : poses) t += p.dwell_s;
  return t;
}

std::vector<CrlbInterval> intervals(const Model& m, const std::vector<Pose>& poses) {
  std::vector<CrlbInterval> out;
  out.reserve(poses.size());
  double dwell_start_s = m.rest_s;
  for (std::size_t k = 0; k < poses.size(); ++k) {
    const Pose& p = poses[k];
    CrlbInterval iv;
    iv.f_B_mps2 = m.gravity_mps2 * p.up_B;
    iv.start_s = k == 0 ? 0.0 : dwell_start_s + 0.5 * m.loss_s;
    iv.end_s = std::max(iv.start_s, dwell_start_s + p.dwell_s - 0.5 * m.loss_s);
    iv.samples = (iv.end_s - iv.start_s) * m.sample_rate_hz;
    iv.sigma_mps2 = white_noise_sigma(m.sensor, iv.f_B_mps2, m.temperature_c);
    out.push_back(iv);
    dwell_start_s += p.dwell_s + m.move_s;
  }
  return out;
}

double objective(const Criterion& c, const std::optional<Eigen::MatrixXd>& cov) {
  if (!cov) return kInf;
  const Eigen::MatrixXd& C = *cov;
  std::vector<Eigen::Index> idx;
  for (Eigen::Index j = 0; j < C.rows(); ++j)
    if (c.mask[static_cast<std::size_t>(j)]) idx.push_back(j);
  if (idx.empty()) return kInf;
  for (auto j : idx)
    if (!(std::isfinite(C(j, j)) && C(j, j) > 0)) return kInf;
  switch (c.kind) {
    case Kind::worst: {
      double w = 0.0;
      for (auto j : idx) w = std::max(w, c.weight(j) * std::sqrt(C(j, j)));
      return w;
    }
    case Kind::a_optimal: {
      double s = 0.0;
      for (auto j : idx) s += c.weight(j) * c.weight(j) * C(j, j);
      return std::sqrt(s / static_cast<double>(idx.size()));
    }
    case Kind::d_optimal: {
      const auto p = static_cast<Eigen::Index>(idx.size());
      Eigen::MatrixXd S(p, p);
      for (Eigen::Index a = 0; a < p; ++a)
        for (Eigen::Index b = 0; b < p; ++b)
          S(a, b) = c.weight(idx[a]) * C(idx[a], idx[b]) * c.weight(idx[b]);
      const Eigen::LDLT<Eigen::MatrixXd> ldlt(S);
      const Eigen::VectorXd d = ldlt.vectorD();
      if (ldlt.info() != Eigen::Success || (d.array() <= 0).any()) return kInf;
      return std::exp(d.array().log().sum() / (2.0 * static_cast<double>(p)));
    }
  }
  return kInf;
}

double evaluate(const Model& m, const Criterion& c, const std::vector<Pose>& poses) {
  return objective(c, m.bound(intervals(m, poses)));
}

std::optional<std::vector<Pose>> equal_dwell(const Model& m, const std::vector<Vec3>& up_B, double budget_s) {
  if (up_B.empty()) return std::nullopt;
  const double n = static_cast<double>(up_B.size());
  // Whole milliseconds, rounded down: the schedule stays within the budget.
  const double dwell_s = std::floor((budget_s - m.rest_s - (n - 1) * m.move_s) / n * 1000.0) / 1000.0;
  if (!(dwell_s >= m.min_dwell_s)) return std::nullopt;
  std::vector<Pose> poses;
  for (const auto& u : up_B) poses.push_back({u.normalized(), dwell_s});
  return poses;
}

std::optional<Found> best_of_n(const Model& m, const Criterion& c, int n, double budget_s,
                               const std::vector<std::vector<Pose>>& starts, int iterations) {
  Layout lay;
  lay.n = n;
  lay.free_s = budget_s - m.rest_s - (n - 1) * m.move_s - n * m.min_dwell_s;
  if (n < 1 || lay.free_s < 0) return std::nullopt;
  std::optional<Found> best;
  for (const auto& start : starts) {
    if (static_cast<int>(start.size()) != n) continue;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(4 * n);
    for (int k = 0; k < n; ++k) {
      const Pose& p = start[static_cast<std::size_t>(k)];
      x.segment<3>(3 * k) = p.up_B.normalized();
      // The split's logits: log of each dwell's share above the minimum (equal when none given).
      if (p.dwell_s > 0) x(3 * n + k) = std::log(std::max(p.dwell_s - m.min_dwell_s, 1e-3));
    }
    x = refine(m, c, lay, x, iterations);
    std::vector<Pose> poses = decode(m, lay, x);
    // Whole milliseconds, rounded down, as the schedule file and the scenario carry them.
    for (auto& p : poses) p.dwell_s = std::floor(p.dwell_s * 1000.0) / 1000.0;
    const double v = evaluate(m, c, poses);
    if (std::isfinite(v) && (!best || v < best->value)) best = Found{poses, v};
  }
  return best;
}

double travel_rad(const std::vector<Pose>& poses) {
  double a = 0.0;
  for (std::size_t k = 1; k < poses.size(); ++k) a += angle_rad(poses[k - 1].up_B, poses[k].up_B);
  return a;
}

std::vector<Pose> shortest_path_order(const std::vector<Pose>& poses) {
  if (poses.size() < 3) return poses;
  std::vector<std::size_t> order{0};
  std::vector<bool> used(poses.size(), false);
  used[0] = true;
  for (std::size_t step = 1; step < poses.size(); ++step) {
    std::size_t best = 0;
    double best_a = kInf;
    for (std::size_t j = 0; j < poses.size(); ++j) {
      if (used[j]) continue;
      const double a = angle_rad(poses[order.back()].up_B, poses[j].up_B);
      if (a < best_a) best_a = a, best = j;
    }
    used[best] = true;
    order.push_back(best);
  }
  // 2-opt on an open path whose first pose stays first: reverse order[i..j] when it shortens it.
  const auto d = [&](std::size_t a, std::size_t b) {
    return angle_rad(poses[order[a]].up_B, poses[order[b]].up_B);
  };
  for (bool improved = true; improved;) {
    improved = false;
    for (std::size_t i = 1; i + 1 < order.size(); ++i)
      for (std::size_t j = i + 1; j < order.size(); ++j) {
        const double before = d(i - 1, i) + (j + 1 < order.size() ? d(j, j + 1) : 0.0);
        const double after = d(i - 1, j) + (j + 1 < order.size() ? d(i, j + 1) : 0.0);
        if (after < before - 1e-12) {
          std::reverse(order.begin() + static_cast<std::ptrdiff_t>(i),
                       order.begin() + static_cast<std::ptrdiff_t>(j) + 1);
          improved = true;
        }
      }
  }
  std::vector<Pose> out;
  for (std::size_t k : order) out.push_back(poses[k]);
  return out;
}

std::vector<Vec3> tetrahedron() {
  const double s = 1.0 / std::sqrt(3.0);
  return {Vec3(s, s, s), Vec3(s, -s, -s), Vec3(-s, s, -s), Vec3(-s, -s, s)};
}

}  // namespace accelbench::study::design_detail
