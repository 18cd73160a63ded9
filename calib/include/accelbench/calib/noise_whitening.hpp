#pragma once
// Whitening the static intervals' noise for a known anti-alias filter (model/antialias.hpp).
//
// The filter makes the output noise a stationary Gaussian series of known shape: autocovariance
// σ² ρ(h), with ρ(h) = γ(h)/f_s (γ of unit density, antialias_autocovariance) and σ² = N² f_s,
// the variance the samples would have without the filter ("f_s-equivalent"; ρ = δ_h without one).
// Durbin–Levinson on ρ gives, for t = 0, 1, …, the best linear predictor of x_t from the t
// samples before it, with coefficients φ_{t,1..t}, innovation variance v_t and partial
// autocorrelation α_t = φ_{t,t}:
//   e_t = (x_t − Σ_{k=1}^{min(t,p)} φ_{min(t,p),k} x_{t−k}) / √v_{min(t,p)},
// exact innovations for t ≤ p, the AR(p) filter after. p is the last lag whose |α| exceeds
// kWhiteningPacfTolerance (the process is ARMA, α decays geometrically; beyond it the neglected
// terms change E[e_t²] by O(α²) < 1e-12). So e = W x has covariance σ² I (to that precision),
// costs O(n p), and a line fitted to the whitened data and whitened regressors (1, t) is the
// GLS line: its whitened residual sum of squares is σ² χ²(n − 2), pooled over intervals
//   s² = Σ_k RSS_w,k / Σ_k (n_k − 2),  E[s²] = σ²,  var(s²) = 2σ⁴ / Σ_k (n_k − 2),
// the Cramér–Rao bound of a Gaussian scale with known shape (the lines as nuisance).
//
// Quantization (LSB²/12) and other noise white at the output rate pass the whitening with gain
// white_gain: E[RSS_w] gains q · white_gain · (n − 2) (its mean over the rows of W of Σ W², the
// hat matrix's share of O(1/n) left out), where the filtered noise gains exactly σ²(n − 2).
#include <cstddef>
#include <vector>

#include "accelbench/model/antialias.hpp"

namespace accelbench::calib {

inline constexpr double kWhiteningPacfTolerance = 1e-7;
inline constexpr std::size_t kWhiteningMaxOrder = 256;

struct Whitener {
  /// phi[t] = (φ_{t,1}, …, φ_{t,t}) for t = 0..p (phi[0] empty); v[t] the innovation variance
  /// in units of σ².
  std::vector<std::vector<double>> phi;
  std::vector<double> v;
  std::vector<double>
      pacf;  ///< α_1.. as far as computed (lags in doubling blocks, at most kWhiteningMaxOrder)
  std::size_t order() const { return v.empty() ? 0 : v.size() - 1; }
  /// Whitened x[0..n) into out[0..n) (may not alias x).
  void apply(const double* x, std::size_t n, double* out) const;
  /// Mean over the first n rows of Σ_k W_tk²: what unit white noise at the output rate gives a
  /// whitened sample, on average.
  double white_gain(std::size_t n) const;
};

/// Durbin–Levinson on rho (rho[0] = 1 for σ² = 1; rho.size() − 1 lags). Throws Error when
/// rho is not positive definite (an innovation variance ≤ 0).
Whitener whitener_from(const std::vector<double>& rho);

/// The whitener of the filter at sample_rate_hz (ρ = γ/f_s of model::antialias_autocovariance).
/// Validates the filter (model::validate). Order 0: the identity.
Whitener antialias_whitener(const model::AntialiasFilter& filter, double sample_rate_hz);

}  // namespace accelbench::calib
