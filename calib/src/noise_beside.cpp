#include "accelbench/calib/noise_beside.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <vector>

#include "accelbench/calib/noise.hpp"

namespace accelbench::calib {

double coloured_line_rss(const RestNoiseParams& p, const RestTerms& terms, std::size_t n, double dt_s) {
  if (n < 3) return 0.0;
  const double nd = static_cast<double>(n), mid = 0.5 * (nd - 1.0);
  std::vector<double> c(n);
  double cc = 0.0;
  for (std::size_t j = 0; j < n; ++j) c[j] = static_cast<double>(j) - mid, cc += c[j] * c[j];
  double out = 0.0;
  if (terms.gauss_markov && p.gm_var_mps2sq > 0.0 && p.gm_tau_s > 0.0) {
    const double phi = std::exp(-dt_s / p.gm_tau_s);
    // xᵀ Σ x / B² with Σ_jl = φ^|j−l|: u = forward + backward geometric sums − x.
    const auto quad = [&](const std::vector<double>& x) {
      std::vector<double> f(n);
      double acc = 0.0;
      for (std::size_t j = 0; j < n; ++j) f[j] = acc = x[j] + phi * acc;
      double q = 0.0;
      acc = 0.0;
      for (std::size_t j = n; j-- > 0;) {
        acc = x[j] + phi * acc;
        q += x[j] * (f[j] + acc - x[j]);
      }
      return q;
    };
    const std::vector<double> ones(n, 1.0);
    out += p.gm_var_mps2sq * (nd - quad(ones) / nd - quad(c) / cc);
  }
  if (terms.random_walk && p.rw_var_mps3sq_per_hz > 0.0) {
    // xᵀ Σ x / (K² Δt) with Σ_jl = min(j, l): Σ_l min(j, l) x_l = Σ_{l≤j} l x_l + j Σ_{l>j} x_l.
    const auto quad = [&](const std::vector<double>& x) {
      double total = 0.0;
      for (double v : x) total += v;
      double below = 0.0, upto = 0.0, q = 0.0;
      for (std::size_t j = 0; j < n; ++j) {
        const double jd = static_cast<double>(j);
        below += jd * x[j];
        upto += x[j];
        q += x[j] * (below + jd * (total - upto));
      }
      return q;
    };
    const std::vector<double> ones(n, 1.0);
    const double trace = nd * (nd - 1.0) / 2.0;
    out += p.rw_var_mps3sq_per_hz * dt_s * (trace - quad(ones) / nd - quad(c) / cc);
  }
  return out;
}

double rest_white_rel_variance(const RestNoiseParams& p, const RestTerms& terms, std::size_t m, double dt_s) {
  const Eigen::MatrixXd F = whittle_information(p, terms, m, dt_s, whittle_in_levels(terms));
  if (F.rows() < 1 || !F.allFinite()) return std::numeric_limits<double>::quiet_NaN();
  Eigen::FullPivLU<Eigen::MatrixXd> lu(F);
  if (!lu.isInvertible()) return std::numeric_limits<double>::quiet_NaN();
  const double v = lu.inverse()(0, 0);
  return v > 0.0 && std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN();
}

std::optional<NoiseBeside> noise_beside_coloured(const NoiseStatistics& st, int axis,
                                                 const RestNoiseEstimate& rest) {
  if (!st.rest_spectrum || st.intervals.empty()) return std::nullopt;
  const RestSpectrum& spec = (*st.rest_spectrum)[static_cast<std::size_t>(axis)];
  const RestNoiseParams& p = rest.fit.params;
  const double f_r = rest_white_rel_variance(p, rest.fit.terms, spec.m, spec.dt_s);
  if (!std::isfinite(f_r) || !(p.white_var_mps2sq > 0.0)) return std::nullopt;
  // The other intervals (the rest is the first), less the fitted terms' expected share.
  double rss = 0.0, dof = 0.0;
  for (std::size_t k = 1; k < st.intervals.size(); ++k) {
    const IntervalResiduals& iv = st.intervals[k];
    if (!(iv.samples > IntervalResiduals::kFitted)) continue;
    rss += iv.rss_mps2sq[axis] -
           coloured_line_rss(p, rest.fit.terms, static_cast<std::size_t>(iv.samples), spec.dt_s);
    dof += iv.samples - IntervalResiduals::kFitted;
  }
  const double w_r = 1.0 / f_r, w_i = dof > 0.0 && rss > 0.0 ? dof / 2.0 : 0.0;
  NoiseBeside out;
  out.s2 = (w_r * p.white_var_mps2sq + (w_i > 0.0 ? w_i * rss / dof : 0.0)) / (w_r + w_i);
  out.var_s2 = out.s2 * out.s2 / (w_r + w_i);
  out.rest_weight = w_r / (w_r + w_i);
  return out;
}

}  // namespace accelbench::calib
