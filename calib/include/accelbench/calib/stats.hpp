#pragma once
// Small distribution helpers for the detector, the observability checks and the fit diagnostics
// (no extra dependency).
#include <math.h>  // lgamma_r

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

namespace accelbench::calib::stats {

/// The k-th smallest of v (0-based, k < v.size(); v may be reordered), the value std::nth_element finds, by
/// radix selection on the bits of the doubles: for non-negative doubles the order of the bit patterns is the
/// order of the values. nth_element's partitions branch on every comparison, and on fresh noise each branch
/// is a coin flip (about 12 µs for 2,300 window variances, against 3 µs when the data repeat and the
/// predictor learns them); counting digits does not branch on the data. A negative value (or −0) falls back
/// to nth_element.
double kth_smallest(std::vector<double>& v, std::size_t k);

/// ln Γ(x) for x > 0, thread-safe: std::lgamma writes the sign into the global signgam, a data
/// race when studies calibrate on several threads; lgamma_r returns the same value.
inline double log_gamma(double x) {
  int sign = 0;
  return ::lgamma_r(x, &sign);
}

/// Standard normal quantile Φ⁻¹(p) by bisection on erfc (robust in the far tails; |error| < 1e-12).
inline double normal_quantile(double p) {
  double lo = -40.0, hi = 40.0;
  for (int it = 0; it < 200 && hi - lo > 1e-13; ++it) {
    const double mid = 0.5 * (lo + hi);
    // Upper tail for mid > 0 keeps precision when p is close to 1.
    const bool below = mid <= 0 ? 0.5 * std::erfc(-mid / std::sqrt(2.0)) < p
                                : 0.5 * std::erfc(mid / std::sqrt(2.0)) > 1.0 - p;
    (below ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

/// χ²(k) quantile by Wilson–Hilferty (relative error ~1e-3 for k ≥ 5, ample for thresholds).
inline double chi2_quantile(double p, double k) {
  const double z = normal_quantile(p);
  const double c = 2.0 / (9.0 * k);
  const double t = 1.0 - c + z * std::sqrt(c);
  return k * t * t * t;
}

/// z with P(Z > z) = q for a standard normal Z, from the upper tail itself so that q down to
/// 1e-300 keeps its precision (1 − q would round to 1): Acklam's rational approximation
/// (relative error 1.2e-9) and two Newton steps on 0.5 erfc(z/√2) = q.
inline double normal_upper_quantile(double q) {
  if (!(q > 0.0)) return 38.5;  // beyond the smallest double's tail
  if (q >= 1.0) return -38.5;
  static constexpr double a[6] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                                  1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static constexpr double b[5] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                                  6.680131188771972e+01, -1.328068155288572e+01};
  static constexpr double c[6] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                                  -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static constexpr double d[4] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                                  3.754408661907416e+00};
  // Lower-tail quantile x = Φ⁻¹(p) of p = min(q, 1 − q); z = −x for q < 1/2.
  const double pl = std::min(q, 1.0 - q);
  double x;
  if (pl < 0.02425) {
    const double t = std::sqrt(-2.0 * std::log(pl));
    x = (((((c[0] * t + c[1]) * t + c[2]) * t + c[3]) * t + c[4]) * t + c[5]) /
        ((((d[0] * t + d[1]) * t + d[2]) * t + d[3]) * t + 1.0);
  } else {
    const double t = pl - 0.5, r = t * t;
    x = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * t /
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
  }
  double z = q < 0.5 ? -x : x;
  for (int it = 0; it < 2; ++it) {
    const double phi = std::exp(-0.5 * z * z) / std::sqrt(2.0 * 3.14159265358979323846);
    if (!(phi > 0.0)) break;
    z += (0.5 * std::erfc(z / std::sqrt(2.0)) - q) / phi;
  }
  return z;
}

/// Regularised upper incomplete gamma Q(a, x) = Γ(a, x)/Γ(a): series below a + 1, Lentz's
/// continued fraction above (Numerical Recipes §6.2), relative error ~1e-14.
inline double gamma_q(double a, double x) {
  if (!(a > 0.0) || !(x >= 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (x == 0.0) return 1.0;
  const double log_prefactor = -x + a * std::log(x) - log_gamma(a);
  if (x < a + 1.0) {
    double sum = 1.0 / a, term = sum, ap = a;
    for (int n = 0; n < 10000; ++n) {
      ap += 1.0;
      term *= x / ap;
      sum += term;
      if (std::abs(term) < std::abs(sum) * 1e-16) break;
    }
    return 1.0 - sum * std::exp(log_prefactor);
  }
  const double tiny = 1e-300;
  double b = x + 1.0 - a, c = 1.0 / tiny, d = 1.0 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2.0;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1.0 / d;
    const double del = d * c;
    h *= del;
    if (std::abs(del - 1.0) < 1e-16) break;
  }
  return std::exp(log_prefactor) * h;
}

/// P(χ²(k) ≥ x), the p-value of a χ² statistic.
inline double chi2_sf(double x, double k) {
  if (!(k > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (!(x > 0.0)) return 1.0;
  return gamma_q(0.5 * k, 0.5 * x);
}

/// Regularised incomplete beta I_x(a, b) (continued fraction, Numerical Recipes §6.4).
inline double beta_i(double a, double b, double x) {
  if (!(x > 0.0)) return 0.0;
  if (!(x < 1.0)) return 1.0;
  const double log_front =
      log_gamma(a + b) - log_gamma(a) - log_gamma(b) + a * std::log(x) + b * std::log1p(-x);
  const auto cf = [](double aa, double bb, double xx) {
    const double tiny = 1e-300;
    double c = 1.0, d = 1.0 - (aa + bb) * xx / (aa + 1.0);
    if (std::abs(d) < tiny) d = tiny;
    d = 1.0 / d;
    double h = d;
    for (int m = 1; m < 10000; ++m) {
      const double m2 = 2.0 * m;
      double an = m * (bb - m) * xx / ((aa + m2 - 1.0) * (aa + m2));
      d = 1.0 + an * d;
      if (std::abs(d) < tiny) d = tiny;
      c = 1.0 + an / c;
      if (std::abs(c) < tiny) c = tiny;
      d = 1.0 / d;
      h *= d * c;
      an = -(aa + m) * (aa + bb + m) * xx / ((aa + m2) * (aa + m2 + 1.0));
      d = 1.0 + an * d;
      if (std::abs(d) < tiny) d = tiny;
      c = 1.0 + an / c;
      if (std::abs(c) < tiny) c = tiny;
      d = 1.0 / d;
      const double del = d * c;
      h *= del;
      if (std::abs(del - 1.0) < 1e-16) break;
    }
    return h;
  };
  // The fraction converges fast for x < (a + 1)/(a + b + 2); use the symmetry otherwise.
  if (x < (a + 1.0) / (a + b + 2.0)) return std::exp(log_front) * cf(a, b, x) / a;
  return 1.0 - std::exp(log_front) * cf(b, a, 1.0 - x) / b;
}

/// P(F(d1, d2) ≥ f), the p-value of an F statistic.
inline double f_sf(double f, double d1, double d2) {
  if (!(d1 > 0.0) || !(d2 > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  if (!(f > 0.0)) return 1.0;
  return beta_i(0.5 * d2, 0.5 * d1, d2 / (d2 + d1 * f));
}

}  // namespace accelbench::calib::stats
