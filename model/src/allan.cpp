#include "accelbench/model/allan.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <string>

#include "accelbench/model/types.hpp"

namespace accelbench::model {

AllanCurve allan_deviation(const double* y, std::size_t n, double rate_hz, int points_per_octave) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw Error("Allan deviation: sample rate " + std::to_string(rate_hz) + " Hz: expected > 0");
  if (n < 8) throw Error("Allan deviation: " + std::to_string(n) + " samples: expected at least 8");
  if (points_per_octave < 1)
    throw Error("Allan deviation: points_per_octave " + std::to_string(points_per_octave) +
                ": expected >= 1");
  // Cumulative sums of the mean-removed series: the mean cancels in the second difference,
  // removing it keeps S small and the differences exact to rounding.
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) mean += y[k];
  mean /= static_cast<double>(n);
  std::vector<double> S(n + 1);
  S[0] = 0.0;
  for (std::size_t k = 0; k < n; ++k) S[k + 1] = S[k] + (y[k] - mean);

  AllanCurve c;
  c.sample_rate_hz = rate_hz;
  c.n = n;
  const std::size_t m_max = n / 4;
  std::size_t last = 0;
  for (int step = 0;; ++step) {
    const std::size_t m =
        static_cast<std::size_t>(std::llround(std::exp2(static_cast<double>(step) / points_per_octave)));
    if (m > m_max) break;
    if (m == last) continue;
    last = m;
    const std::size_t terms = n - 2 * m + 1;
    double acc = 0.0;
    const double* s0 = S.data();
    const double* s1 = S.data() + m;
    const double* s2 = S.data() + 2 * m;
    for (std::size_t j = 0; j < terms; ++j) {
      const double d = s2[j] - 2.0 * s1[j] + s0[j];
      acc += d * d;
    }
    const double dm = static_cast<double>(m);
    c.m.push_back(m);
    c.tau_s.push_back(dm / rate_hz);
    c.adev.push_back(std::sqrt(acc / (2.0 * dm * dm * static_cast<double>(terms))));
    c.rel_error.push_back(1.0 / std::sqrt(2.0 * (static_cast<double>(n) / dm - 1.0)));
  }
  return c;
}

AllanCurve allan_deviation(const std::vector<double>& y, double rate_hz, int points_per_octave) {
  return allan_deviation(y.data(), y.size(), rate_hz, points_per_octave);
}

std::array<AllanCurve, 3> allan_deviation(const Readings& r, int points_per_octave) {
  std::array<AllanCurve, 3> out;
  std::vector<double> axis(r.size());
  for (int i = 0; i < 3; ++i) {
    for (std::size_t k = 0; k < r.size(); ++k) axis[k] = r.y_mps2[k](i);
    out[static_cast<std::size_t>(i)] = allan_deviation(axis, r.sample_rate_hz, points_per_octave);
  }
  return out;
}

namespace {

// Vertex of the parabola through three points (x, y) (log τ, log σ); false if the vertex
// falls outside them or the points are collinear.
bool parabola_vertex(const double x[3], const double y[3], double& xv, double& yv) {
  const double d1 = (y[1] - y[0]) / (x[1] - x[0]);
  const double d2 = (y[2] - y[1]) / (x[2] - x[1]);
  const double a = (d2 - d1) / (x[2] - x[0]);
  if (a == 0.0) return false;
  const double b = d1 - a * (x[0] + x[1]);
  const double x_v = -b / (2 * a);
  if (x_v < x[0] || x_v > x[2]) return false;
  xv = x_v;
  yv = y[0] + (xv - x[0]) * (d1 + a * (xv - x[1]));
  return true;
}

// Allan variance of a first-order Gauss–Markov process of unit variance, correlation time 1:
// 2/t² (t − 3/2 + 2 e^{−t} − e^{−2t}/2), t = τ/τ_c (series near 0 to avoid cancellation).
double gm_avar(double t) {
  if (t < 1e-3) return t * (2.0 / 3.0) * (1.0 - t * 0.5);  // ≈ 2t/3 − t²/3
  return 2.0 / (t * t) * (t - 1.5 + 2.0 * std::exp(-t) - 0.5 * std::exp(-2.0 * t));
}

struct Point {
  double tau, var, lt, ls, rel, w;
  std::size_t m;
};

// Weighted least squares of var_k ≈ Σ_j c_j basis_j(τ_k) with relative weights (the sd of an
// Allan variance estimate is ≈ 2 rel σ²), coefficients kept ≥ 0 by dropping negative ones.
// Returns the weighted residual sum of squares.
double fit_basis(const std::vector<Point>& pts, std::vector<std::vector<double>>& basis,
                 std::vector<double>& coef) {
  const std::size_t J = basis.size();
  std::vector<bool> active(J, true);
  for (int pass = 0; pass < static_cast<int>(J) + 1; ++pass) {
    Eigen::MatrixXd A(pts.size(), J);
    Eigen::VectorXd b(pts.size());
    for (std::size_t k = 0; k < pts.size(); ++k) {
      const double sd = 2.0 * pts[k].rel * pts[k].var;
      for (std::size_t j = 0; j < J; ++j) A(k, j) = active[j] ? basis[j][k] / sd : 0.0;
      b(k) = pts[k].var / sd;
    }
    Eigen::VectorXd x = A.colPivHouseholderQr().solve(b);
    bool negative = false;
    for (std::size_t j = 0; j < J; ++j)
      if (active[j] && x(j) < 0) {
        active[j] = false;
        negative = true;
      }
    if (!negative) {
      coef.assign(J, 0.0);
      for (std::size_t j = 0; j < J; ++j) coef[j] = active[j] ? x(j) : 0.0;
      return (A * x - b).squaredNorm();
    }
  }
  coef.assign(J, 0.0);
  return INFINITY;
}

}  // namespace

NoiseFit fit_noise(const AllanCurve& c, double max_rel_error) {
  NoiseFit fit;
  std::vector<Point> p;
  for (std::size_t k = 0; k < c.adev.size(); ++k) {
    if (c.rel_error[k] > max_rel_error || !(c.adev[k] > 0.0)) continue;
    p.push_back({c.tau_s[k], c.adev[k] * c.adev[k], std::log(c.tau_s[k]), std::log(c.adev[k]), c.rel_error[k],
                 1.0 / (c.rel_error[k] * c.rel_error[k]), c.m[k]});
  }
  const std::size_t P = p.size();
  if (P < 3) return fit;
  std::vector<double> slope(P - 1);  // slope[k]: between points k and k+1
  for (std::size_t k = 0; k + 1 < P; ++k) slope[k] = (p[k + 1].ls - p[k].ls) / (p[k + 1].lt - p[k].lt);

  // --- Regions -------------------------------------------------------------------------
  // White: from the small-τ end, skip steeper points (anti-alias filter, quantization:
  // slope ≈ −1), then the run of slopes −1/2 ± 0.1; points w_begin..w_end inclusive.
  std::size_t k = 0;
  while (k < P - 1 && slope[k] < -0.6) ++k;
  const std::size_t w_begin = k;
  while (k < P - 1 && slope[k] >= -0.6 && slope[k] <= -0.4) ++k;
  const bool white = k > w_begin;
  const std::size_t w_end = k;  // last point of the run (or w_begin if none)

  // A significant bump (Gauss–Markov): a local maximum that stands above the lowest point on
  // each side by more than 3 sd (sd of ln σ ≈ rel_error).
  std::optional<std::size_t> bump;
  for (std::size_t q = std::max<std::size_t>(w_end, 1); q + 1 < P; ++q) {
    if (!(slope[q - 1] > 0 && slope[q] < 0)) continue;
    double left = p[q].ls, right = p[q].ls;
    for (std::size_t r = w_end; r < q; ++r) left = std::min(left, p[r].ls);
    for (std::size_t r = q + 1; r < P; ++r) right = std::min(right, p[r].ls + 3 * p[r].rel);
    if (p[q].ls - left > 3 * p[q].rel && p[q].ls > right && (!bump || p[q].ls > p[*bump].ls)) bump = q;
  }

  // Random walk: the first run (≥ 2 slopes in +1/2 ± 0.2, m ≥ 8 so the discrete-time
  // correction 1 + 1/(2m²) is below 1 %) after the white run and any bump, that the curve
  // does not fall below afterwards by more than 3 sd (which would make it the rise of a bump).
  std::optional<std::pair<std::size_t, std::size_t>> rw;
  for (std::size_t q = bump ? *bump : w_end; q + 1 < P && !rw; ++q) {
    if (p[q].m < 8 || slope[q] < 0.3 || slope[q] > 0.7) continue;
    std::size_t e = q;
    while (e + 1 < P && slope[e] >= 0.3 && slope[e] <= 0.7) ++e;
    bool falls = false;
    for (std::size_t r = e + 1; r < P; ++r) falls = falls || p[r].ls < p[e].ls - 3 * p[r].rel;
    if (e - q >= 2 && !falls) rw = std::make_pair(q, e);
    q = e;
  }

  // Floor (no bump): the lowest local minimum between the white and random-walk runs.
  std::optional<std::size_t> floor_k;
  if (!bump) {
    const std::size_t hi = rw ? rw->first : P - 1;
    for (std::size_t q = std::max<std::size_t>(w_end, 1); q < hi && q + 1 < P; ++q)
      if (slope[q - 1] < 0 && slope[q] >= 0 && (!floor_k || p[q].ls < p[*floor_k].ls)) floor_k = q;
  }

  // --- Coefficients ----------------------------------------------------------------------
  const auto wlogmean = [&](std::size_t a, std::size_t b, auto value) {
    double sw = 0, sx = 0;
    for (std::size_t r = a; r <= b; ++r) {
      const double v = value(p[r]);
      if (!(v > 0)) continue;
      sw += p[r].w;
      sx += p[r].w * std::log(v);
    }
    return sw > 0 ? std::exp(sx / sw) : 0.0;
  };
  double N2 = 0, K2 = 0, F = 0, floor_tau = 0, floor_var = 0, floor_rel = 1;
  if (floor_k) {
    double xv = p[*floor_k].lt, yv = p[*floor_k].ls;
    double xs[3] = {p[*floor_k - 1].lt, p[*floor_k].lt, p[*floor_k + 1].lt};
    double ys[3] = {p[*floor_k - 1].ls, p[*floor_k].ls, p[*floor_k + 1].ls};
    parabola_vertex(xs, ys, xv, yv);
    floor_tau = std::exp(xv);
    floor_var = std::exp(2 * yv);
    floor_rel = p[*floor_k].rel;
  }
  // Each coefficient from its own region with the others' contributions removed; three
  // rounds converge (the cross terms are small inside each region).
  for (int round = 0; round < 3; ++round) {
    if (white)
      N2 = wlogmean(w_begin, w_end, [&](const Point& q) { return (q.var - F - K2 * q.tau / 3) * q.tau; });
    if (rw)
      K2 = wlogmean(rw->first, rw->second,
                    [&](const Point& q) { return (q.var - N2 / q.tau - F) * 3 / q.tau; });
    if (floor_k) F = std::max(0.0, floor_var - N2 / floor_tau - K2 * floor_tau / 3);
  }

  if (bump) {
    // Gauss–Markov: joint weighted fit of var ≈ N²/τ + σ_GM² g(τ/τ_c) + K² τ/3 over all
    // trusted points, τ_c by golden-section search on ln τ_c around τ_peak / 1.893.
    const auto rss = [&](double ln_tau_c, std::vector<double>& coef) {
      std::vector<std::vector<double>> basis;
      std::vector<double> gm(P);
      for (std::size_t r = 0; r < P; ++r) gm[r] = gm_avar(p[r].tau / std::exp(ln_tau_c));
      basis.push_back(gm);
      if (white) {
        std::vector<double> b(P);
        for (std::size_t r = 0; r < P; ++r) b[r] = 1.0 / p[r].tau;
        basis.push_back(b);
      }
      if (rw) {
        std::vector<double> b(P);
        for (std::size_t r = 0; r < P; ++r) b[r] = p[r].tau / 3.0;
        basis.push_back(b);
      }
      return fit_basis(p, basis, coef);
    };
    const double centre = p[*bump].lt - std::log(kGaussMarkovPeakTau);
    double a = centre - 1.5, b = centre + 1.5;
    const double g = (std::sqrt(5.0) - 1) / 2;
    std::vector<double> coef;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = rss(x1, coef), f2 = rss(x2, coef);
    for (int it = 0; it < 60; ++it) {
      if (f1 < f2) {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - g * (b - a);
        f1 = rss(x1, coef);
      } else {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + g * (b - a);
        f2 = rss(x2, coef);
      }
    }
    const double ln_tau_c = 0.5 * (a + b);
    rss(ln_tau_c, coef);
    if (coef[0] > 0) {
      fit.gauss_markov_sd = std::sqrt(coef[0]);
      fit.gauss_markov_tau_s = std::exp(ln_tau_c);
    }
    std::size_t j = 1;
    if (white) N2 = coef[j++];
    if (rw) K2 = coef[j++];
  }

  if (white && N2 > 0) fit.white_noise_density = std::sqrt(N2);
  if (rw && K2 > 0) fit.random_walk = std::sqrt(K2);
  // A floor is seen only if it stands out of the white/random-walk crossover by more than
  // 3 sd of the variance estimate (relative sd of σ² ≈ 2 rel_error).
  if (floor_k && F > 3.0 * 2.0 * floor_rel * floor_var) {
    fit.bias_instability = std::sqrt(F) / kFlickerFloorFactor;
    fit.floor_tau_s = floor_tau;
  }
  return fit;
}

}  // namespace accelbench::model
