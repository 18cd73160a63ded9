// The family "noise": truth and bound of the noise method's estimands (calib/noise.hpp).
//
// Truth of N_i is what the pooled residual variance estimates: the per-sample white-noise
// variance of each detected interval (orientation and temperature terms included, as the
// sensor model makes them), averaged with the estimator's own weights n_k − 2, plus the
// quantization's LSB²/12 (uniform rounding error, independent of the noise when σ ≫ LSB), as a
// density: N_i = √(Σ_k (n_k − 2) σ_ik² / D / f_s), D = Σ_k (n_k − 2).
// Bound: var(s_i²) = 2 Σ_k (n_k − 2) σ_ik⁴ / D² (Gaussian residuals about each interval's line;
// = 2σ⁴/D, the Cramér–Rao bound of σ² with the lines as nuisance, unbiased, when σ is the same
// in every interval), through the delta method var(N̂_i) = var(s_i²) / (4 N_i² f_s²).
// The anti-alias filter (correlated samples) is not modelled: the caveats say so.
// B_i, K_i: truth from the sensor's Gauss–Markov σ and random-walk coefficient; no bound (an
// Allan reading is no efficient estimator).
#include <cmath>
#include <limits>

#include "accelbench/calib/noise.hpp"
#include "truth_families.hpp"

namespace accelbench::study {

namespace {

bool is_noise_name(const std::string& n) {
  return n.size() == 3 && n[1] == '_' && (n[0] == 'N' || n[0] == 'B' || n[0] == 'K') &&
         (n[2] == 'x' || n[2] == 'y' || n[2] == 'z');
}

int axis_of(const std::string& n) { return n[2] - 'x'; }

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
  f.evaluate = [](const std::string&, const calib::Estimate& e, bool, const TruthContext& ctx) {
    const model::SensorParams& p = ctx.truth.params;
    const double fs = p.acq.sample_rate_hz;
    const double q2 =
        p.acq.resolution_mps2 > 0.0 ? p.acq.resolution_mps2 * p.acq.resolution_mps2 / 12.0 : 0.0;
    // Pooled over the detected intervals with the estimator's weights.
    Vec3 s2 = Vec3::Zero(), s4 = Vec3::Zero();
    double dof = 0.0;
    for (const auto& iv : ctx.intervals) {
      const double w = iv.samples - calib::IntervalResiduals::kFitted;
      if (!(w > 0.0)) continue;
      dof += w;
      for (int i = 0; i < 3; ++i) {
        const double v = iv.sigma_mps2[i] * iv.sigma_mps2[i] + q2;
        s2[i] += w * v;
        s4[i] += w * v * v;
      }
    }
    const auto n = static_cast<Eigen::Index>(e.names.size());
    TruthAndBound out;
    out.truth = Eigen::VectorXd::Constant(n, kNaN);
    Eigen::MatrixXd bound = Eigen::MatrixXd::Constant(n, n, kNaN);
    bool any_bound = false;
    for (Eigen::Index k = 0; k < n; ++k) {
      const std::string& name = e.names[static_cast<std::size_t>(k)];
      const int i = axis_of(name);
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
        }
      } else if (name[0] == 'B') {
        out.truth[k] = p.noise.bias_instability_mps2[i];
      } else {
        out.truth[k] = p.noise.random_walk_mps3_rthz[i];
      }
    }
    // Rows of parameters without a bound stay NaN; the N block is diagonal (independent axes).
    for (Eigen::Index k = 0; k < n; ++k)
      if (e.names[static_cast<std::size_t>(k)][0] != 'N')
        for (Eigen::Index j = 0; j < n; ++j) bound(k, j) = bound(j, k) = kNaN;
    if (any_bound) out.bound = bound;
    return out;
  };
  return f;
}

}  // namespace accelbench::study
