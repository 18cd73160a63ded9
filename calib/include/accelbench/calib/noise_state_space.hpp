#pragma once
// Exact Gaussian likelihood of one axis of the initial rest, by a Kalman filter on the levels.
//
// The sensor model (model/src/accelerometer.cpp, stage 2) at the sample interval Δt:
//   y_t = ℓ_t + g_t + e_t,
//   ℓ_{t+1} = ℓ_t + K √Δt η_t        (constant bias and specific force plus the walk; diffuse),
//   g_{t+1} = φ g_t + B √(1 − φ²) ν_t,  φ = exp(−Δt/τ_c), g stationary (var B²),
//   e_t white, var σ_w²;  η, ν standard normal, all independent.
// State s = (ℓ, g), T = diag(1, φ), Q = diag(K²Δt, B²(1 − φ²)), H = (1, 1), R = σ_w².
//
// The level is diffuse; conditioning on y_0 handles it exactly: after y_0 the state is
//   E[ℓ_0] = y_0, E[g_0] = 0,  var(ℓ_0) = B² + σ_w², cov(ℓ_0, g_0) = −B², var(g_0) = B²
// (ℓ_0 = y_0 − g_0 − e_0 with g_0, e_0 at their priors). From it, t = 1 .. n−1: predict
// a_t = T a_{t−1|t−1}, P_t = T P_{t−1|t−1} Tᵀ + Q; innovation v_t = y_t − H a_t, its variance
// S_t = H P_t Hᵀ + σ_w²; update with the gain P_t Hᵀ / S_t. The log-likelihood of y_1..y_{n−1}
// given y_0 (= that of the n − 1 first differences, which are stationary with the
// autocovariance of noise_spectrum.hpp; the 2π constant left out):
//   ℓ(θ) = −½ Σ_{t≥1} (log S_t + v_t² / S_t).
// Steady state: once P_t changes by less than 1e-12 of its size from one sample to the next
// (the walk fixes it; a few hundred to a few thousand samples), S and the gain are held and
// only the innovations recursion a_{t+1} = T (a_t + k v_t) runs (ℓ changes by < 1e-9 relative).
// A model without Gauss–Markov term drops g; without walk ℓ is a constant (Q_ℓ = 0, and P
// never settles: the full filter runs).
//
// Fit (rest_exact_fit): maximum of ℓ in the log parameters of noise_spectrum.hpp, from a start
// (the Whittle estimate), by scoring: step F⁻¹ ∇ℓ with F the Whittle information of the spectral
// density S at the start (rest_information: asymptotically the exact Fisher information, within
// a few per cent of it here, so one F serves every step) and ∇ℓ by central differences in the log
// parameters (step 1e-4: truncation ~1e-8 of the score, far below its sampling sd; 2p
// evaluations of well under a millisecond each, where analytic derivative recursions would need
// the derivatives of the Riccati recursion and of the steady-state gain), step halving, τ_c held
// in [2 Δt, T/30] as the Whittle fit holds it. Stops when the Newton decrement ∇ℓᵀ F⁻¹ ∇ℓ is
// below 1e-8 (the step a ten-thousandth of the estimate's sd).
#include <cstddef>

#include "accelbench/calib/noise_spectrum.hpp"

namespace accelbench::calib {

/// ℓ(θ) above of levels y_0 .. y_{n−1} at p over the terms given (white noise always). With
/// steady_state false the full filter runs to the end (the reference the shortcut is tested
/// against). −∞ for a non-positive innovation variance; throws Error for n < 2 or Δt ≤ 0.
double rest_exact_loglik(const double* y, std::size_t n, double dt_s, const RestNoiseParams& p,
                         const RestTerms& terms, bool steady_state = true);

struct RestExactFit {
  RestNoiseParams params;
  double loglik = 0.0;  ///< ℓ at params
  int iterations = 0;
  bool converged = false;
};

/// The maximum of ℓ over the terms given, from start; τ_c bounds from the record's length.
RestExactFit rest_exact_fit(const double* y, std::size_t n, double dt_s, const RestTerms& terms,
                            const RestNoiseParams& start);

}  // namespace accelbench::calib
