#pragma once
// The white-noise density N beside coloured terms: when the initial rest's spectrum shows bias
// instability B or random walk K on an axis (noise_spectrum.hpp), the intervals' residuals about
// their lines carry part of those processes and the pooled s² of noise.hpp is biased (a
// Gauss–Markov term of τ_c ~ the dwell adds up to B² to every residual). N of such an axis is
//
//   σ̂² = (w_r σ̂_r² + w_i σ̂_i²) / (w_r + w_i),   var(σ̂²) = σ̂⁴ / (w_r + w_i),
//
//   σ̂_r²  the rest's white level, the first parameter of its Whittle fit, with
//          var(σ̂_r²) = σ⁴ [F⁻¹]_00 (F over log σ_w², … at the estimate): w_r = 1 / [F⁻¹]_00;
//   σ̂_i²  Σ_k (RSS_k − c_k) / D' over the other intervals (D' = Σ_k (n_k − 2)), c_k the
//          expected residual sum of the fitted B and K about a line over n_k samples (below):
//          unbiased to first order in the fitted terms' error; w_i = D'/2 (its information
//          D'/(2σ⁴) were its residuals white).
//
// Why this and not the intervals corrected alone: a 600 s rest holds several times the samples of
// the dwells and its Whittle fit separates σ_w² from B and K directly; the corrected intervals
// add their share without double counting (the rest is left out of them). The correction is
// O(n) a dwell and small where τ_c ≫ the dwell (then c_k ≈ 0 and the intervals count fully).
//
// Bound (study/engine/src/truth_noise.cpp): 1 / (I_rest + I_intervals), I_rest = 1/(σ⁴ [F⁻¹]_00)
// at the true parameters, I_intervals = D'/(2σ⁴). The intervals' coloured residuals carry less
// information than white ones would, so I_intervals is an upper bound of their information and
// the sum's inverse a valid lower bound on the variance (not necessarily attained).
//
// Expected residual sum of a zero-mean process of covariance Σ about the least-squares line
// (regressors 1 and the centred index c) over n samples: tr(Σ) − 1ᵀΣ1/n − cᵀΣc/cᵀc, with
//   Gauss–Markov Σ_jl = B² φ^|j−l|, φ = exp(−Δt/τ_c)   (Σx by a forward and a backward recursion),
//   random walk  Σ_jl = K² Δt min(j, l)                 (its start is absorbed by the intercept;
//                                                       Σx by prefix sums),
// both O(n). Not used under an anti-alias filter: the rest's Whittle model takes its white part
// as white at the output rate, which the filter makes false (the whitened intervals stand alone).
#include <cstddef>
#include <optional>

#include "accelbench/calib/noise_spectrum.hpp"

namespace accelbench::calib {

struct NoiseStatistics;  // noise.hpp

/// c(n): the expected residual sum of squares that B and K (the terms present) of p add about
/// a least-squares line over n uniformly spaced samples dt_s apart; 0 for n < 3.
double coloured_line_rss(const RestNoiseParams& p, const RestTerms& terms, std::size_t n, double dt_s);

/// [F⁻¹]_00 of the rest's Whittle information at p (levels where whittle_in_levels): the
/// relative variance var(σ̂_w²)/σ_w⁴ of its white level. NaN when the information is singular.
double rest_white_rel_variance(const RestNoiseParams& p, const RestTerms& terms, std::size_t m, double dt_s);

/// σ̂² of one axis combined from the rest and the other intervals, as above.
struct NoiseBeside {
  double s2 = 0.0;           ///< σ̂² (m/s²)²
  double var_s2 = 0.0;       ///< σ̂⁴ / (w_r + w_i)
  double rest_weight = 1.0;  ///< w_r / (w_r + w_i)
};

/// The combination for axis (0..2) from the rest's estimate; nullopt when the rest's white level
/// has no finite variance (the intervals' pooled s² then stands).
std::optional<NoiseBeside> noise_beside_coloured(const NoiseStatistics& st, int axis,
                                                 const RestNoiseEstimate& rest);

}  // namespace accelbench::calib
