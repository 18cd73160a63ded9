#pragma once
// A rest of one axis as the sensor model's stage 2 makes it, for the noise-spectrum and
// exact-likelihood tests.
#include <cmath>
#include <cstdint>
#include <vector>

#include "accelbench/calib/noise_spectrum.hpp"
#include "accelbench/model/rng.hpp"

namespace accelbench::calib::test {

inline RestNoiseParams rest_params(double s2, double B2, double tau, double K2) {
  RestNoiseParams p;
  p.white_var_mps2sq = s2;
  p.gm_var_mps2sq = B2;
  p.gm_tau_s = tau;
  p.rw_var_mps3sq_per_hz = K2;
  return p;
}

/// y_t (white, stationary Gauss–Markov, random walk from 0) about 9.8 m/s², stream (seed, trial).
inline std::vector<double> simulate_rest(std::uint64_t seed, std::uint64_t trial, std::size_t n, double dt_s,
                                         const RestNoiseParams& p) {
  model::RandomStream rng(seed, trial, "rest");
  const double sw = std::sqrt(p.white_var_mps2sq), B = std::sqrt(p.gm_var_mps2sq);
  const double phi = std::exp(-dt_s / p.gm_tau_s), drive = B * std::sqrt(1 - phi * phi);
  const double K = std::sqrt(p.rw_var_mps3sq_per_hz);
  std::vector<double> y(n);
  double b = B * rng.normal(), r = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    if (t > 0) b = phi * b + drive * rng.normal();
    y[t] = 9.8 + sw * rng.normal() + b + r;
    r += K * std::sqrt(dt_s) * rng.normal();
  }
  return y;
}

}  // namespace accelbench::calib::test
