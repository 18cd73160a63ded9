// The family "noise": truth and bound of the noise method's estimands (calib/noise.hpp).
//
// Truth of N_i is the injected density as the pooled residual variance estimates it: the
// per-sample white-noise variance of each detected interval (orientation and temperature terms
// included, as the sensor model makes them; f_s-equivalent, σ = N √f_s, under an anti-alias
// filter too, which the estimator whitens for), averaged with the estimator's own weights n_k − 2,
// plus the quantization's LSB²/12 (uniform rounding error, independent of the noise when σ ≫ LSB;
// white at the output rate, so through the whitening it counts white_gain(n_k) times,
// calib/noise_whitening.hpp), as a density: N_i = √(Σ_k (n_k − 2) σ_ik² / D / f_s), D = Σ_k (n_k − 2).
// Bound: var(s_i²) = 2 Σ_k (n_k − 2) σ_ik⁴ / D² (Gaussian residuals about each interval's line,
// white or whitened; = 2σ⁴/D, the Cramér–Rao bound of σ² with the lines as nuisance, unbiased,
// when σ is the same in every interval), through the delta method var(N̂_i) = var(s_i²) / (4 N_i² f_s²).
// Where the estimate reports B_i or K_i (the initial rest shows them) and no filter is known, N_i
// reads the rest too (calib/noise_beside.hpp): var(s_i²) = σ⁴ / (1/[F⁻¹]_00 + D'/2), the rest's
// Whittle information at the true parameters (the terms reported) plus the other intervals'
// D'/(2σ⁴) (an upper bound of their information: a valid lower bound on the variance).
// With the orientation or temperature terms (Nu_i, Nt_i), N_i and those are truth_noise_scaling.cpp's.
// B_i, tau_i, K_i: truth from the sensor's Gauss–Markov σ and correlation time τ_c and its
// random-walk coefficient (tau_i is reported with B_i, always). Bound: the
// inverse Whittle information of the initial rest (first differences with the spectral density
// itself where a walk is reported, whose fit is the exact likelihood's; levels without a walk) at the true
// parameters (σ_w² of the rest interval plus LSB²/12, B², τ_c, K²), for the rest's length and rate, over the
// terms the estimate reports for that axis (calib/noise_spectrum.hpp rest_bk_bound, the function
// the estimator's covariance comes from): the asymptotic Cramér–Rao bound of the Gaussian
// likelihood, σ_w² as a nuisance parameter. A reported term whose truth is 0 has none.
#include <cmath>
#include <limits>
#include <vector>

#include "accelbench/calib/noise.hpp"
#include "accelbench/calib/noise_beside.hpp"
#include "accelbench/calib/noise_spectrum.hpp"
#include "truth_families.hpp"
#include "truth_noise_scaling.hpp"

namespace accelbench::study {

namespace {

bool is_noise_name(const std::string& n) {
  const bool axis = !n.empty() && (n.back() == 'x' || n.back() == 'y' || n.back() == 'z');
  if (n.size() == 5) return axis && n.compare(0, 4, "tau_") == 0;
  if (n.size() == 4) return axis && n[0] == 'N' && (n[1] == 'u' || n[1] == 't') && n[2] == '_';
  return n.size() == 3 && axis && n[1] == '_' && (n[0] == 'N' || n[0] == 'B' || n[0] == 'K');
}

int axis_of(const std::string& n) { return n.back() - 'x'; }

}  // namespace

TruthFamily noise_family() {
  TruthFamily f;
  f.name = "noise";
  f.claims = [](const std::string& method, const calib::Estimate& e) {
    if (method != "noise" && e.method != "noise") return false;
    for (const auto& n : e.names)
      if (!is_noise_name(n)) return false;
    return true;
  };
  // Residuals about each interval's line: the deterministic terms (nonlinear, asymmetric,
  // temperature) are constant or a line within an interval and drop out.
  f.models = [](const std::string& method, const Scenario&) -> std::optional<unsigned> {
    if (method != "noise") return std::nullopt;
    // The anti-alias filter is whitened for (the scenario tells the estimator).
    return static_cast<unsigned>(kCrlbNonlinear | kCrlbAsymmetry | kCrlbTemperature | kCrlbAntialias);
  };
  f.evaluate = [](const std::string&, const calib::Estimate& e, bool, const TruthContext& ctx) {
    const model::SensorParams& p = ctx.truth.params;
    const double fs = p.acq.sample_rate_hz;
    const QuantizationShare quantization = quantization_share(ctx);
    const double q2 = quantization.lsb_var_mps2sq;  // the rest is read unwhitened
    const bool filtered = quantization.whitener.has_value();
    // Pooled over the detected intervals with the estimator's weights.
    Vec3 s2 = Vec3::Zero(), s4 = Vec3::Zero();
    double dof = 0.0;
    for (const auto& iv : ctx.intervals) {
      const double w = iv.samples - calib::IntervalResiduals::kFitted;
      if (!(w > 0.0)) continue;
      dof += w;
      const double q2_k = quantization.of(iv.samples);
      for (int i = 0; i < 3; ++i) {
        const double v = iv.sigma_mps2[i] * iv.sigma_mps2[i] + q2_k;
        s2[i] += w * v;
        s4[i] += w * v * v;
      }
    }
    const auto n = static_cast<Eigen::Index>(e.names.size());
    TruthAndBound out;
    out.truth = Eigen::VectorXd::Constant(n, kNaN);
    Eigen::MatrixXd bound = Eigen::MatrixXd::Constant(n, n, kNaN);
    bool any_bound = false;
    std::vector<bool> has_bound(static_cast<std::size_t>(n), false);
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::string& name = e.names[static_cast<std::size_t>(k)];
      const int i = axis_of(name);
      if (name.size() == 4) continue;  // Nu_, Nt_: noise_scaling_truth below
      if (name.size() == 5) {          // tau_: the Gauss–Markov correlation time
        out.truth[k] = p.noise.bias_instability_tau_s[i];
        continue;
      }
      if (name[0] == 'N') {
        if (!(dof > 0.0) || !(fs > 0.0)) continue;
        const double var = s2[i] / dof;  // σ̄² the estimator targets
        const double N = std::sqrt(var / fs);
        out.truth[k] = N;
        if (var > 0.0) {
          const double var_s2 = 2.0 * s4[i] / (dof * dof);
          for (Eigen::Index j = 0; j < n; ++j) bound(k, j) = bound(j, k) = 0.0;
          bound(k, k) = var_s2 / (4.0 * N * N * fs * fs);
          any_bound = true;
          has_bound[static_cast<std::size_t>(k)] = true;
        }
      } else if (name[0] == 'B') {
        out.truth[k] = p.noise.bias_instability_mps2[i];
      } else {
        out.truth[k] = p.noise.random_walk_mps3_rthz[i];
      }
    }
    // B, K: per axis over the terms it reports, from the initial rest.
    const calib::StaticInterval* rest = ctx.intervals.empty() ? nullptr : ctx.intervals.front().detected;
    if (rest && fs > 0.0 && calib::is_initial_rest(ctx.readings, *rest, calib::NoiseOptions{})) {
      const double dt_s = 1.0 / fs;
      const std::size_t m = calib::whittle_length(rest->samples);
      for (int i = 0; i < 3; ++i) {
        const char axis[2] = {"xyz"[i], '\0'};
        const Eigen::Index kb = e.index(std::string("B_") + axis), kk = e.index(std::string("K_") + axis);
        const Eigen::Index kt = e.index(std::string("tau_") + axis);
        calib::RestNoiseParams tp;
        tp.white_var_mps2sq = std::pow(ctx.intervals.front().sigma_mps2[i], 2) + q2;
        tp.gm_var_mps2sq = std::pow(p.noise.bias_instability_mps2[i], 2);
        tp.gm_tau_s = p.noise.bias_instability_tau_s[i];
        tp.rw_var_mps3sq_per_hz = std::pow(p.noise.random_walk_mps3_rthz[i], 2);
        const calib::RestTerms terms{kb >= 0 && kt >= 0 && tp.gm_var_mps2sq > 0.0 && tp.gm_tau_s > 0.0,
                                     kk >= 0 && tp.rw_var_mps3sq_per_hz > 0.0};
        // N beside the reported terms: the rest's white level and the other intervals.
        const Eigen::Index kn = e.index(std::string("N_") + axis);
        const double rest_dof = ctx.intervals.front().samples - calib::IntervalResiduals::kFitted;
        if (!filtered && (kb >= 0 || kk >= 0) && kn >= 0 && has_bound[static_cast<std::size_t>(kn)] &&
            tp.white_var_mps2sq > 0.0) {
          const double f_r = calib::rest_white_rel_variance(tp, terms, m, dt_s);
          const double other = std::max(0.0, dof - std::max(0.0, rest_dof));
          const double sigma2 = tp.white_var_mps2sq, N = out.truth[kn];
          if (std::isfinite(f_r) && N > 0.0)
            bound(kn, kn) = sigma2 * sigma2 / (1.0 / f_r + other / 2.0) / (4.0 * N * N * fs * fs);
        }
        if (!(tp.white_var_mps2sq > 0.0) || (!terms.gauss_markov && !terms.random_walk)) continue;
        const Eigen::MatrixXd c = calib::rest_bk_bound(tp, terms, m, dt_s);
        std::vector<Eigen::Index> rows;
        if (terms.gauss_markov) rows.push_back(kb), rows.push_back(kt);
        if (terms.random_walk) rows.push_back(kk);
        if (!c.allFinite()) continue;
        for (const Eigen::Index r : rows)
          for (Eigen::Index j = 0; j < n; ++j) bound(r, j) = bound(j, r) = 0.0;
        for (std::size_t a = 0; a < rows.size(); ++a) {
          for (std::size_t b = 0; b < rows.size(); ++b)
            bound(rows[a], rows[b]) = c(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(b));
          has_bound[static_cast<std::size_t>(rows[a])] = true;
        }
        any_bound = true;
      }
    }
    // Rows of parameters without a bound stay NaN; the axes are independent (zeros between them).
    for (Eigen::Index k = 0; k < n; ++k)
      if (!has_bound[static_cast<std::size_t>(k)])
        for (Eigen::Index j = 0; j < n; ++j) bound(k, j) = bound(j, k) = kNaN;
    if (has_noise_scaling(e)) {
      out.bound = bound;
      noise_scaling_truth(e, ctx, out);
    } else if (any_bound) {
      out.bound = bound;
    }
    return out;
  };
  return f;
}

}  // namespace accelbench::study
