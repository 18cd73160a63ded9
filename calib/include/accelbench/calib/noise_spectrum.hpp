#pragma once
// Bias instability B and random walk K of one axis by spectral (Whittle) maximum likelihood on
// the first differences of the initial rest.
//
// The sensor model (model/src/accelerometer.cpp, stage 2) makes, at the sample interval Δt:
// white e_t of sd σ_w = N √f_s; Gauss–Markov b_t = φ b_{t−1} + B √(1 − φ²) w_t, φ = exp(−Δt/τ_c),
// started stationary; random walk r_{t+1} = r_t + K √Δt w_t. The differences x_t = y_t − y_{t−1}
// are stationary (the constant specific force and bias drop out; a slow drift becomes a
// near-constant, which only the left-out ω = 0 sees), with autocovariance
//   γ(0) = 2σ_w² + 2B²(1 − φ) + K²Δt,   γ(1) = −σ_w² − B²(1 − φ)²,
//   γ(h) = −B² φ^{h−1} (1 − φ)²  (h ≥ 2),
// and spectral density, ω ∈ (0, π),
//   S(ω) = 2(1 − cos ω) [σ_w² + B²(1 − φ²)/(1 + φ² − 2φ cos ω)] + K² Δt.
// The periodogram of m differences, I(ω_k) = |Σ_t x_t e^{−iω_k t}|² / m at ω_k = 2πk/m, has the
// expectation S̄(ω_k) = Σ_{|h|<m} (1 − |h|/m) γ(h) e^{−iω_k h} (S convolved with the Fejér
// kernel), which is used in place of S: the white part's leakage, 2σ_w² cos ω / m, is several
// per cent of the Gauss–Markov plateau at low frequency and would bias B (S̄ → S as m → ∞).
// In closed form, with a = φ e^{−iω}, G(a) = Σ_{h<m} (1 − h/m) a^h = [m(1 − a) − a(1 − φ^m)] /
// (m (1 − a)²):
//   S̄(ω) = σ_w² [2 − 2(1 − 1/m) cos ω] + 2B² [(1 − φ) − (1 − φ)²/φ · Re(G − 1)] + K² Δt.
//
// Whittle log-likelihood over the Fourier frequencies 0 < ω_k < π (ω = 0 carries the drift, the
// Nyquist bin of an even m is left out too):
//   ℓ(θ) = −Σ_k [log S̄_k + I_k / S̄_k],
// in θ = (log σ_w², log B², log τ_c, log K²) (the terms present). I_k/S̄_k is asymptotically
// Exp(1) and independent across k, so the score is Σ_k (I_k/S̄_k − 1) ∇log S̄_k and the Fisher
// information F = Σ_k ∇log S̄_k ∇log S̄_kᵀ (factor 1: the half-range sum over 0 < ω_k < π is the
// whole Gaussian likelihood; each complex bin carries two real degrees of freedom). This is the
// asymptotic Cramér–Rao bound of the Gaussian likelihood of the differences (Whittle 1953); F⁻¹
// at the truth is the bound the study compares with, at the estimate the reported covariance,
// taken to B = √B² and K = √K² by the delta method (dB/dlog B² = B/2); with a random walk F is
// taken with S in place of S̄ (Levels, below).
//
// Levels. The differences' periodogram carries in every bin the same boundary term
// e^{−iω_k}(y_m − y_0) (the periodic extension's jump); its white and Gauss–Markov parts,
// 2σ_w²/m and 2B²/m a bin, are correlated across all bins, which S̄ cannot express: at a 600 s
// rest they are some per cent of the Gauss–Markov plateau below its corner, where τ_c is read,
// and B̂ then scatters well beyond the bound. Without a random walk the record is stationary in
// levels, y_t − y_0, and its periodogram has no such term: there
//   S̄(ω) = σ_w² + B² (2 Re G(a) − 1),   (γ(h) = B² φ^|h|; the constant drops out at ω_k ≠ 0),
// and a model without K is fitted, and its information taken, in levels (whittle_in_levels).
// With a random walk the differences remain for the model choice (its increments are white, no
// boundary term), but the white part's 2σ_w²/m stays, about 8 % of K²Δt at 600 s and one random
// variable shared by every low bin that holds K: K̂ scattered 1.6–1.8× the bound. So the final
// fit of a model with a walk is the maximum of the exact Gaussian likelihood
// (noise_state_space.hpp, a Kalman filter on the levels), started at the Whittle estimate. Its
// information is that of the spectral density S itself over the same bins
// (spectral_information: S̄'s leakage is the periodogram's, which the exact likelihood does not
// have); with S̄ the sd of K came out 6–7 % above the exact Fisher information, E[score scoreᵀ]
// of the exact likelihood over seeded records (with B beside K: B 9 %, K 14 %), with S within
// 0.5–3 %. rest_bk_bound takes S's information for a model with a walk, S̄'s otherwise.
//
// Fit: Fisher scoring with step halving from a start (the Allan reading or the periodogram),
// then likelihood-ratio tests at the 0.1 % level drop a term the data do not show. On the
// differences the full model is set against each term alone: B is needed beside K when 2 log LR
// exceeds χ²₂'s point (13.8; approximate, τ_c being unidentified under the null), K beside B when
// it exceeds χ²₁'s (10.8). When neither is needed beside the other (a Gauss–Markov term of long
// τ_c and a walk differ only in the lowest bins), the one that explains the record better alone
// (Akaike) is kept and tested against white noise alone: B in levels, K on the differences. τ_c
// is held to what the rest resolves, [2 Δt, T/30] (T the rest's length); a fit at either end
// drops B.
#include <Eigen/Dense>
#include <cstddef>
#include <string>
#include <vector>

namespace accelbench::calib {

/// One axis's noise processes of the rest, per-sample and SI.
struct RestNoiseParams {
  double white_var_mps2sq = 0.0;      ///< σ_w² = N² f_s
  double gm_var_mps2sq = 0.0;         ///< B²
  double gm_tau_s = 1.0;              ///< τ_c
  double rw_var_mps3sq_per_hz = 0.0;  ///< K², (m/s³/√Hz)²
};

/// Which coloured terms the model holds (white noise always).
struct RestTerms {
  bool gauss_markov = true;
  bool random_walk = true;
  int size() const { return 1 + (gauss_markov ? 2 : 0) + (random_walk ? 1 : 0); }
};

/// The periodogram of the first differences of one axis of the rest at 0 < ω_k < π.
struct RestSpectrum {
  double dt_s = 0.0;                      ///< sample interval
  std::size_t m = 0;                      ///< differences used (a length of prime factors ≤ 7)
  std::vector<double> periodogram;        ///< I(ω_k) of the differences, k = 1 .. whittle_bins(m)
  std::vector<double> level_periodogram;  ///< I(ω_k) of the levels y_t − y_0, t < m, same bins
  /// The samples themselves, y_t − y_0 for t ≤ m (the exact likelihood's input,
  /// noise_state_space.hpp): 8 bytes a sample, 1.4 MB for three axes of a 600 s rest at 100 Hz.
  std::vector<double> levels;
};

/// A model without random walk is fitted in levels (stationary there, no boundary term).
inline bool whittle_in_levels(const RestTerms& t) { return !t.random_walk; }

/// The largest length ≤ n whose prime factors are 2, 3, 5, 7 (a fast FFT), 0 for n = 0.
std::size_t smooth_length(std::size_t n);
/// Differences of a rest of n samples that the spectrum uses: smooth_length(n − 1).
std::size_t whittle_length(std::size_t rest_samples);
/// Bins 0 < ω_k < π of m differences: ⌊(m − 1)/2⌋.
std::size_t whittle_bins(std::size_t m);

/// The periodogram of the first differences of the first whittle_length(n) + 1 samples y.
/// Throws Error for fewer than 8 samples or Δt ≤ 0.
RestSpectrum rest_spectrum(const double* y, std::size_t n, double dt_s);

/// θ: the log parameters of the terms present, (log σ_w², [log B², log τ_c], [log K²]).
Eigen::VectorXd rest_log_params(const RestNoiseParams& p, const RestTerms& terms);
/// The parameters at θ: absent terms' variances 0, anything else from base.
RestNoiseParams rest_params_at(const Eigen::VectorXd& theta, const RestTerms& terms,
                               const RestNoiseParams& base);
/// The bounds [log(2 Δt), log(T/30)] of log τ_c for m differences (T = m Δt).
struct LogTauBounds {
  double lo = 0.0, hi = 0.0;
};
LogTauBounds rest_log_tau_bounds(std::size_t m, double dt_s);

/// S̄(ω_k) (the expected periodogram above) at bin k of m differences.
double expected_periodogram(const RestNoiseParams& p, std::size_t k, std::size_t m, double dt_s,
                            bool levels = false);

/// Fisher information F over the log parameters of the terms present, in the order
/// (log σ_w², [log B², log τ_c], [log K²]).
Eigen::MatrixXd whittle_information(const RestNoiseParams& p, const RestTerms& terms, std::size_t m,
                                    double dt_s, bool levels = false);

/// Σ_k ∇log S ∇log Sᵀ over the same bins of the differences with the spectral density S(ω)
/// itself (no leakage): the asymptotic exact Fisher information of the differences, and the
/// information of the exact likelihood's maximum (noise_state_space.hpp). Same order as above.
Eigen::MatrixXd spectral_information(const RestNoiseParams& p, const RestTerms& terms, std::size_t m,
                                     double dt_s);

/// Covariance of (B and τ_c if the Gauss–Markov term is present, K if the walk is) from an
/// information over the log parameters, by the delta method (dB/dlog B² = B/2, dτ/dlog τ = τ).
/// Empty when neither is present.
Eigen::MatrixXd rest_bk_covariance(const RestNoiseParams& p, const RestTerms& terms,
                                   const Eigen::MatrixXd& information);

/// The information of the final fit: spectral_information with a random walk (the exact
/// likelihood's maximum), else whittle_information in levels where whittle_in_levels.
Eigen::MatrixXd rest_information(const RestNoiseParams& p, const RestTerms& terms, std::size_t m,
                                 double dt_s);

/// The bound (or the reported covariance at an estimate): rest_bk_covariance of
/// rest_information at p. One function for the estimator and the study's truth.
Eigen::MatrixXd rest_bk_bound(const RestNoiseParams& p, const RestTerms& terms, std::size_t m, double dt_s);

struct WhittleFit {
  RestNoiseParams params;
  RestTerms terms;
  double loglik = 0.0;  ///< ℓ at params
  int iterations = 0;
  bool converged = false;
};

/// Fisher scoring from start, the terms given, on the differences or (no random walk) the levels.
WhittleFit whittle_fit(const RestSpectrum& s, const RestTerms& terms, const RestNoiseParams& start,
                       bool levels = false);

/// A start from the periodogram alone: σ_w² from the upper half band, K² from the lowest bins,
/// B² and τ_c from the given guesses (Allan) or a small value when none.
RestNoiseParams whittle_start(const RestSpectrum& s, const double* gm_sd_mps2, const double* gm_tau_s,
                              const double* rw_mps3_rthz);

/// The model the data show and its fit, with why a term was dropped.
struct RestNoiseEstimate {
  WhittleFit fit;
  double lr_gauss_markov = 0.0;  ///< 2 log LR of the term (0: not fitted)
  double lr_random_walk = 0.0;
  std::string why_no_gauss_markov;  ///< empty when present
  std::string why_no_random_walk;
  Eigen::MatrixXd covariance;  ///< of (B, τ_c, K) present, rest_bk_bound at the estimate
  /// With a random walk the final fit is by the exact likelihood (noise_state_space.hpp), from
  /// the Whittle fit; then fit.params is that maximum and fit.loglik stays Whittle's.
  bool exact = false;
  double exact_loglik = 0.0;
  int exact_iterations = 0;
};

inline constexpr double kWhittleLrGaussMarkov = 13.816;  ///< χ²₂ at 1 − 0.001
inline constexpr double kWhittleLrRandomWalk = 10.828;   ///< χ²₁ at 1 − 0.001
inline constexpr double kWhittleTauMinSamples = 2.0;     ///< τ_c ≥ 2 Δt
inline constexpr double kWhittleTauMaxFraction = 30.0;   ///< τ_c ≤ T/30 (longer: a walk)

RestNoiseEstimate rest_noise_estimate(const RestSpectrum& s, const RestNoiseParams& start);

}  // namespace accelbench::calib
