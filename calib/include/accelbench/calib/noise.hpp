#pragma once
// The method "noise": each axis's noise coefficients as estimands, from the readings.
//
// White noise density N_i (m/s²/√Hz), from every static interval. Within interval k (n_k
// samples y_j at times t_j) the reading is f + drift + e_j with e_j white of sd σ_i; the
// slow processes (bias instability, random walk, temperature) move within a few seconds by
// far less than σ and are, over one interval, a line. So each interval is fitted with its own
// line (mean and slope, p = 2) and the residual sums are pooled:
//
//   s_i² = Σ_k RSS_ik / Σ_k (n_k − 2),   E[s_i²] = σ_i² exactly under a line + white noise,
//   var(s_i²) = 2σ_i⁴ / Σ_k (n_k − 2)   (Gaussian), N̂_i = s_i / √f_s,
//   var(N̂_i) = N_i² / (2 Σ_k (n_k − 2))  (delta method: dN/d(s²) = 1/(2 N f_s)).
//
// Why residuals about a line: the plain pooled variance (p = 1) is biased by any drift within
// an interval; half the variance of first differences is unbiased under drift too, but its
// variance is 1.5× that of the line residuals (neighbouring differences are correlated), which
// misses an efficiency of 1.10. The line costs one degree of freedom per interval.
//
// Bias instability B_i (Gauss–Markov σ) and random walk K_i, from the initial rest: the first
// detected interval when it starts within NoiseOptions::rest_start_s of the record and lasts
// min_rest_s. Spectral (Whittle) maximum likelihood on the first differences of the rest, per
// axis (noise_spectrum.hpp: the spectral density, the Fisher information, the fit and its
// likelihood-ratio tests), started from the Allan reading (model/allan.hpp fit_noise); a term
// the data do not show, or a τ_c outside what the rest resolves, is dropped and listed as
// undetermined with the reason. Covariance of (B_i, K_i): the inverse Fisher information at the
// estimate, by the delta method; the study's bound is the same function at the truth.
//
// Under a known anti-alias filter (NoiseOptions::antialias) the samples are correlated with a
// known shape: each interval is whitened (noise_whitening.hpp) and its line fitted by GLS, and
// RSS_ik is the whitened residual sum in f_s-equivalent units (σ_i² = N_i² f_s): the pooled
// s_i², its variance and N̂_i above hold unchanged. Without a filter given, the pooled lag-1
// autocorrelation of the line residuals ρ₁ = Σ r_j r_{j+1} / Σ r_j² is tested: beyond
// 4/√D the notes say the samples are correlated and N is the per-sample variance's density.
// Where the rest shows B or K, N of that axis also reads the rest (noise_beside.hpp).
#include <array>
#include <optional>
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/calib/intervals.hpp"
#include "accelbench/calib/noise_spectrum.hpp"
#include "accelbench/calib/noise_whitening.hpp"
#include "accelbench/model/allan.hpp"
#include "accelbench/model/antialias.hpp"
#include "accelbench/model/readings.hpp"

namespace accelbench::calib {

/// One interval's residuals about its own line, per axis.
struct IntervalResiduals {
  double samples = 0;                ///< n_k
  Vec3 rss_mps2sq = Vec3::Zero();    ///< Σ_j (y_j − a − b t_j)², least-squares line per axis
                                     ///< (whitened and GLS under a known filter)
  Vec3 lag1_mps2sq = Vec3::Zero();   ///< Σ_j r_j r_{j+1} of the (unwhitened) line residuals
  static constexpr int kFitted = 2;  ///< mean and slope
};

/// The per-axis residual sum of squares of samples [s.begin, s.end) about their least-squares
/// line in time (two-pass, centred). Intervals with fewer than 3 samples give rss 0, samples 0.
IntervalResiduals interval_residuals(const model::Readings& readings, const StaticInterval& s);

/// The same under a known filter: whitened samples and regressors (1, t), GLS line, whitened
/// residual sum (the samples are taken as equally spaced: a dropped sample breaks the shape).
IntervalResiduals whitened_interval_residuals(const model::Readings& readings, const StaticInterval& s,
                                              const Whitener& whitener);

struct NoiseOptions {
  double rest_start_s = 1.0;  ///< the first interval is the initial rest if it starts this early
  /// Shorter rests are not read for B and K: below a minute the spectrum has too few
  /// low-frequency bins for the likelihood-ratio tests' asymptotics (on 12 s of white noise a
  /// random walk was reported in 5–10 % of records against the nominal 0.1 %).
  double min_rest_s = 60.0;
  double max_rel_error = 0.25;  ///< Allan points beyond this are not trusted (fit_noise)
  /// The sensor's anti-alias filter (order 0: none known). A study fills it from the scenario
  /// (study::noise_options), calibrate from --antialias.
  model::AntialiasFilter antialias;
};

/// What the noise method needs of the readings, computed once from them and the intervals.
struct NoiseStatistics {
  double sample_rate_hz = 0.0;
  std::vector<IntervalResiduals> intervals;                    ///< one per detected interval
  double rest_s = 0.0;                                         ///< length of the initial rest (0: none)
  std::optional<std::array<model::AllanCurve, 3>> rest_allan;  ///< when rest_s ≥ min_rest_s
  std::optional<std::array<RestSpectrum, 3>> rest_spectrum;    ///< the same rest's periodograms
  std::size_t whitening_order = 0;                             ///< p of the whitener (0 with no filter)
  NoiseOptions options;
  /// The intervals' sums are whitened (the options name a filter).
  bool whitened() const { return options.antialias.order > 0; }
};

/// Is first (the first detected interval) the initial rest B and K are read from?
bool is_initial_rest(const model::Readings& readings, const StaticInterval& first,
                     const NoiseOptions& options);

NoiseStatistics noise_statistics(const model::Readings& readings,
                                 const std::vector<StaticInterval>& intervals,
                                 const NoiseOptions& options = {});

/// The estimate: names N_x, N_y, N_z (m/s²/√Hz), then B_x.. (m/s²) and K_x.. (m/s³/√Hz) where
/// determined; covariance block-diagonal (the axes are independent; B_i, K_i of one axis are
/// correlated). Throws Error when
/// the intervals leave no residual freedom.
Estimate noise_estimate(const NoiseStatistics& stats);

/// The pooled residual freedom Σ_k (n_k − 2) of the statistics.
double noise_dof(const NoiseStatistics& stats);

}  // namespace accelbench::calib
