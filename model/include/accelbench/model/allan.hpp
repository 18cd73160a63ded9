#pragma once
// Overlapping Allan deviation and the noise coefficients read from it (IEEE Std 952 / 1293
// slope method, as allan_variance_ros, imu_utils and MATLAB's allanvar examples do).
//
// For samples y_k at rate f_s (τ0 = 1/f_s), cumulative sums S_j = Σ_{k<j} (y_k − ȳ), and
// cluster size m (τ = m τ0):
//   σ²(τ) = 1 / (2 m² (n − 2m + 1)) · Σ_{j=0}^{n−2m} (S_{j+2m} − 2 S_{j+m} + S_j)²
// O(n) per τ, τ octave-spaced (points_per_octave > 1 for a finer grid): O(n log n) in all.
// rel_error ≈ 1/√(2 (n/m − 1)) is the usual 1-sd relative uncertainty of σ(τ).
//
// Reading the curve (NoiseFit):
//   white noise N     slope −1/2 region (after any steeper start: anti-alias filter,
//                     quantization), line σ = N/√τ with the slope fixed: N = σ(τ) √τ, i.e. σ
//                     read at τ = 1 s; (units of y)/√Hz
//   random walk K     slope +1/2 region (m ≥ 8), line σ = K √(τ/3): K = σ(τ) √(3/τ), i.e. σ
//                     read at τ = 3 s; (units of y)·√Hz
//   bias instability  flat floor (a local minimum between the two, no bump):
//                     B = √(σ_min² − N²/τ − K²τ/3) / 0.664 at the minimum: the flicker-floor
//                     convention of allan_variance_ros / imu_utils (B = σ_min / 0.664) with the
//                     white and random-walk parts at that τ removed (the same when the floor
//                     dominates; a bare white/random-walk crossover reads "not seen" instead
//                     of a spurious B). Seen only if that excess exceeds 3 sd.
//   Gauss–Markov      a significant local maximum (bump): the model's bias instability is a
//                     first-order Gauss–Markov process of sd σ_GM and correlation time τ_c,
//                     whose Allan variance is σ_GM² g(τ/τ_c), g(t) = 2/t² (t − 3/2 + 2e^{−t}
//                     − e^{−2t}/2), peaking at 0.6174 σ_GM at τ = 1.893 τ_c. σ_GM and τ_c come
//                     from a weighted least-squares fit of N²/τ + σ_GM² g(τ/τ_c) + K²τ/3 to the
//                     whole curve (τ_c by golden-section search). Read with the 0.664
//                     convention such a bump would give 0.930 σ_GM.
// In each region the other coefficients' contributions are subtracted (three rounds), so
// neighbouring processes do not bias a reading.
// A coefficient whose region the record does not show (too short, or masked by another
// process) is left empty ("not seen") rather than guessed.
#include <array>
#include <cmath>
#include <cstddef>
#include <optional>
#include <vector>

#include "accelbench/model/readings.hpp"

namespace accelbench::model {

struct AllanCurve {
  double sample_rate_hz = 0.0;
  std::size_t n = 0;              ///< samples used
  std::vector<std::size_t> m;     ///< cluster sizes
  std::vector<double> tau_s;      ///< τ = m / f_s
  std::vector<double> adev;       ///< Allan deviation σ(τ), units of y
  std::vector<double> rel_error;  ///< ≈ 1/√(2 (n/m − 1))
};

/// Overlapping Allan deviation of n samples at sample_rate_hz, m = 2^(k/points_per_octave)
/// rounded (distinct), 1 ≤ m ≤ n/4. Throws Error for n < 8 or a rate <= 0.
AllanCurve allan_deviation(const double* y, std::size_t n, double sample_rate_hz, int points_per_octave = 1);
AllanCurve allan_deviation(const std::vector<double>& y, double sample_rate_hz, int points_per_octave = 1);
/// Per axis of a record (samples taken as equally spaced at its nominal rate).
std::array<AllanCurve, 3> allan_deviation(const Readings& r, int points_per_octave = 1);

struct NoiseFit {
  std::optional<double> white_noise_density;  ///< N, (units of y)/√Hz
  std::optional<double> bias_instability;     ///< B = σ_floor / 0.664, units of y
  std::optional<double> floor_tau_s;          ///< τ of that floor
  std::optional<double> gauss_markov_sd;      ///< σ_GM of a Gauss–Markov bump, units of y
  std::optional<double> gauss_markov_tau_s;   ///< its correlation time τ_c
  std::optional<double> random_walk;          ///< K, (units of y)·√Hz (m/s³/√Hz for m/s²)
};

/// Reads N, B, the Gauss–Markov bump and K off a curve (points with rel_error above
/// max_rel_error are not trusted).
NoiseFit fit_noise(const AllanCurve& c, double max_rel_error = 0.25);

inline constexpr double kFlickerFloorFactor = 0.664;      ///< σ_floor = 0.664 B (flicker)
inline constexpr double kGaussMarkovPeakFactor = 0.6174;  ///< σ_peak = 0.6174 σ_GM
inline constexpr double kGaussMarkovPeakTau = 1.893;      ///< τ_peak = 1.893 τ_c

/// The lines of the reading above, σ(τ) of each fitted term alone (to draw over the curve).
inline double white_noise_adev(double N, double tau_s) { return N / std::sqrt(tau_s); }
inline double flicker_floor_adev(double B) { return kFlickerFloorFactor * B; }
inline double random_walk_adev(double K, double tau_s) { return K * std::sqrt(tau_s / 3.0); }

}  // namespace accelbench::model
