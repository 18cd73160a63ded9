#include "accelbench/model/allan.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <exception>
#include <string>
#include <thread>

#include "accelbench/model/types.hpp"

namespace accelbench::model {

namespace {

// Up to four series side by side (a triad's x, y, z; the fourth lane idle) in two SSE2
// registers: each lane does the scalar arithmetic of one series, in the same order, so every
// lane's bits are the scalar ones.
typedef double Pair __attribute__((vector_size(16)));
struct Lanes {
  Pair lo, hi;  // lanes 0, 1 and 2, 3
  double operator[](int i) const { return i < 2 ? lo[i] : hi[i - 2]; }
};
inline Lanes operator+(const Lanes& a, const Lanes& b) { return {a.lo + b.lo, a.hi + b.hi}; }
inline Lanes operator-(const Lanes& a, const Lanes& b) { return {a.lo - b.lo, a.hi - b.hi}; }
inline Lanes operator*(const Lanes& a, const Lanes& b) { return {a.lo * b.lo, a.hi * b.hi}; }
inline Lanes operator*(double s, const Lanes& a) {
  const Pair p = {s, s};
  return {p * a.lo, p * a.hi};
}
inline Lanes operator/(const Lanes& a, double s) {
  const Pair p = {s, s};
  return {a.lo / p, a.hi / p};
}
constexpr Lanes kZero = {{0.0, 0.0}, {0.0, 0.0}};

void check_allan_input(std::size_t n, double rate_hz, int points_per_octave) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw Error("Allan deviation: sample rate " + std::to_string(rate_hz) + " Hz: expected > 0");
  if (n < 8) throw Error("Allan deviation: " + std::to_string(n) + " samples: expected at least 8");
  if (points_per_octave < 1)
    throw Error("Allan deviation: points_per_octave " + std::to_string(points_per_octave) +
                ": expected >= 1");
}

/// m = 2^(k/points_per_octave) rounded, distinct, 1 <= m <= n/4.
std::vector<std::size_t> cluster_sizes(std::size_t n, int points_per_octave) {
  std::vector<std::size_t> ms;
  const std::size_t m_max = n / 4;
  for (int step = 0;; ++step) {
    const std::size_t m =
        static_cast<std::size_t>(std::llround(std::exp2(static_cast<double>(step) / points_per_octave)));
    if (m > m_max) break;
    if (!ms.empty() && m == ms.back()) continue;
    ms.push_back(m);
  }
  return ms;
}

/// Σ_j (S_{j+2m} − 2 S_{j+m} + S_j)² for every m of ms, with S_j = Σ_{k<j} (y_k − ȳ) (one series
/// a lane; sample(k) gives sample k's lanes). S is never stored whole (8 bytes a sample and
/// series): it is rebuilt as it is needed by the same additions in the same order, so every S_j
/// and every sum has the bits of the whole-array form. Terms go by tiles of kTile: S over
/// [J, J + 3 kTile) serves every m <= kTile; a larger m carries S_{j+m} and S_{j+2m} along as two
/// running sums, started from S kept every kCheck samples. Two threads take alternate m on
/// long records.
class ClusterSums {
 public:
  static constexpr std::size_t kTile = 8192, kCheck = 256, kAhead = 64;

  template <class Sample>
  ClusterSums(Sample sample, std::size_t n) : n_(n) {
    Lanes sum = kZero;
    for (std::size_t k = 0; k < n; ++k) sum = sum + sample(k);
    mean_ = sum / static_cast<double>(n);
    check_.resize(n / kCheck + 1);
    Lanes s = kZero;
    for (std::size_t k = 0; k < n; ++k) {
      if (k % kCheck == 0) check_[k / kCheck] = s;
      s = s + (sample(k) - mean_);
    }
    if (n % kCheck == 0) check_[n / kCheck] = s;
  }

  template <class Sample>
  std::vector<Lanes> sums(Sample sample, const std::vector<std::size_t>& ms) const {
    std::vector<Lanes> acc(ms.size(), kZero);
    const auto work = [&](std::size_t first, std::size_t step) {
      std::vector<Lanes> region(3 * kTile);
      std::vector<Lanes> far1(ms.size()), far2(ms.size());  // S_{J+m}, S_{J+2m} of a large m
      for (std::size_t i = first; i < ms.size(); i += step)
        if (ms[i] > kTile) {
          rebuild(sample, ms[i], 1, &far1[i]);
          rebuild(sample, 2 * ms[i], 1, &far2[i]);
        }
      for (std::size_t J = 0; J + 2 * ms[first] <= n_; J += kTile) {
        rebuild(sample, J, std::min(3 * kTile, n_ + 1 - J), region.data());
        const Lanes* s0 = region.data();
        for (std::size_t i = first; i < ms.size(); i += step) {
          const std::size_t m = ms[i], terms = n_ - 2 * m + 1;
          if (J >= terms) continue;
          const std::size_t len = std::min(kTile, terms - J);
          Lanes a = acc[i];
          if (m <= kTile) {
            const Lanes *s1 = s0 + m, *s2 = s0 + 2 * m;
            for (std::size_t j = 0; j < len; ++j) {
              const Lanes d = s2[j] - 2.0 * s1[j] + s0[j];
              a = a + d * d;
            }
          } else {
            Lanes p = far1[i], q = far2[i];
            const std::size_t k1 = J + m, k2 = J + 2 * m;
            for (std::size_t j = 0;; ++j) {
              // The far stream is new to the cache at every tile, and its tile is too short for
              // the hardware prefetcher to ramp up.
              sample.prefetch(k2 + j + kAhead);
              const Lanes d = q - 2.0 * p + s0[j];
              a = a + d * d;
              if (j + 1 == len) break;
              p = p + (sample(k1 + j) - mean_);
              q = q + (sample(k2 + j) - mean_);
            }
            if (J + len < terms) {  // on to the next tile (k2 + len - 1 < n)
              p = p + (sample(k1 + len - 1) - mean_);
              q = q + (sample(k2 + len - 1) - mean_);
            }
            far1[i] = p;
            far2[i] = q;
          }
          acc[i] = a;
        }
      }
    };
    if (n_ >= kThreadSamples && ms.size() >= 2) {
      std::exception_ptr failed;
      std::thread other([&] {
        try {
          work(1, 2);
        } catch (...) {
          failed = std::current_exception();
        }
      });
      try {
        work(0, 2);
      } catch (...) {
        other.join();
        throw;
      }
      other.join();
      if (failed) std::rethrow_exception(failed);
    } else {
      work(0, 1);
    }
    return acc;
  }

 private:
  static constexpr std::size_t kThreadSamples = std::size_t{1} << 20;

  /// out[i] = S_{a+i}, i < len (a + len <= n + 1).
  template <class Sample>
  void rebuild(Sample sample, std::size_t a, std::size_t len, Lanes* out) const {
    std::size_t k = a / kCheck * kCheck;
    Lanes s = check_[a / kCheck];
    for (; k < a; ++k) s = s + (sample(k) - mean_);
    for (std::size_t i = 0; i < len; ++i) {
      out[i] = s;
      if (a + i < n_) s = s + (sample(a + i) - mean_);
    }
  }

  std::size_t n_;
  Lanes mean_;
  std::vector<Lanes> check_;
};

/// Sample k of one series in lane 0; prefetch(k) asks for it early (k past the end is ignored).
struct SeriesSamples {
  const double* y;
  std::size_t n;
  Lanes operator()(std::size_t k) const { return Lanes{{y[k], 0.0}, {0.0, 0.0}}; }
  void prefetch(std::size_t k) const {
    if (k < n) __builtin_prefetch(y + k);
  }
};
/// Sample k of a triad, x, y, z in lanes 0, 1, 2.
struct TriadSamples {
  const Vec3* y;
  std::size_t n;
  Lanes operator()(std::size_t k) const { return Lanes{{y[k](0), y[k](1)}, {y[k](2), 0.0}}; }
  void prefetch(std::size_t k) const {
    if (k < n) __builtin_prefetch(y[k].data());
  }
};

AllanCurve curve_of(const std::vector<std::size_t>& ms, const std::vector<Lanes>& acc, int lane,
                    std::size_t n, double rate_hz) {
  AllanCurve c;
  c.sample_rate_hz = rate_hz;
  c.n = n;
  for (std::size_t i = 0; i < ms.size(); ++i) {
    const double dm = static_cast<double>(ms[i]);
    const double terms = static_cast<double>(n - 2 * ms[i] + 1);
    c.m.push_back(ms[i]);
    c.tau_s.push_back(dm / rate_hz);
    c.adev.push_back(std::sqrt(acc[i][lane] / (2.0 * dm * dm * terms)));
    c.rel_error.push_back(1.0 / std::sqrt(2.0 * (static_cast<double>(n) / dm - 1.0)));
  }
  return c;
}

}  // namespace

AllanCurve allan_deviation(const double* y, std::size_t n, double rate_hz, int points_per_octave) {
  check_allan_input(n, rate_hz, points_per_octave);
  const SeriesSamples sample{y, n};
  const std::vector<std::size_t> ms = cluster_sizes(n, points_per_octave);
  return curve_of(ms, ClusterSums(sample, n).sums(sample, ms), 0, n, rate_hz);
}

AllanCurve allan_deviation(const std::vector<double>& y, double rate_hz, int points_per_octave) {
  return allan_deviation(y.data(), y.size(), rate_hz, points_per_octave);
}

std::array<AllanCurve, 3> allan_deviation(const Readings& r, int points_per_octave) {
  const std::size_t n = r.size();
  check_allan_input(n, r.sample_rate_hz, points_per_octave);
  const Vec3* y = r.y_mps2.data();
  const TriadSamples sample{y, n};
  const std::vector<std::size_t> ms = cluster_sizes(n, points_per_octave);
  const std::vector<Lanes> acc = ClusterSums(sample, n).sums(sample, ms);
  std::array<AllanCurve, 3> out;
  for (int i = 0; i < 3; ++i) out[static_cast<std::size_t>(i)] = curve_of(ms, acc, i, n, r.sample_rate_hz);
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
