#pragma once
// The sensor's anti-alias filter (stage 3 of accelerometer.hpp) and the exact covariance it
// gives the white noise at the output rate.
//
// Filter: Butterworth of order 1 or 2 at the physics rate f_p, bilinear transform with the
// cutoff prewarped (K = tan(π f_c / f_p)), one second-order section
//   y_j = b0 x_j + b1 x_{j−1} + b2 x_{j−2} − a1 y_{j−1} − a2 y_{j−2},
// unity gain at DC. Decimation keeps every R-th sample, R = f_p / f_s.
//
// White noise of density N at the physics rate (sd N √f_p a sample) through the filter, impulse
// response g_m, then decimated, has at output lag h the autocovariance
//   γ(h) = N² f_p Σ_{m≥0} g_m g_{m+hR}
// (the sum runs until the impulse response has decayed below double precision). Without a filter
// the noise is drawn at f_s and γ(0) = N² f_s, γ(h ≠ 0) = 0 exactly. Quantization is not part of
// it: its rounding error is white at the output rate (after the filter).
#include <cstddef>
#include <vector>

#include "accelbench/model/params.hpp"

namespace accelbench::model {

/// One second-order section: y = b0 x + z1; z1 = b1 x − a1 y + z2; z2 = b2 x − a2 y.
struct Biquad {
  double b0 = 1, b1 = 0, b2 = 0, a1 = 0, a2 = 0;
};

/// The prewarped bilinear Butterworth of order 1 or 2 with −3 dB at fc_hz, run at fs_hz.
Biquad butterworth(int order, double fc_hz, double fs_hz);

/// A sensor's anti-alias filter as the estimators are told it (a scenario's sensor.antialias
/// and the rig's physics rate, or calibrate --antialias).
struct AntialiasFilter {
  int order = 0;                 ///< 0 = none, 1 or 2
  double bandwidth_hz = 0.0;     ///< −3 dB frequency
  double physics_rate_hz = 0.0;  ///< the rate the filter runs at
};

/// Throws Error naming the field for an order outside 0..2, a bandwidth not in (0, f_p/2), or a
/// physics rate that is not a whole multiple (within 1e-9 relative) of sample_rate_hz.
void validate(const AntialiasFilter& f, double sample_rate_hz);

/// γ(h), h = 0..max_lag, of unit-density white noise (1 m/s²/√Hz) after the filter of acq
/// (order, bandwidth) at physics_rate_hz and decimation to acq.sample_rate_hz, in (m/s²)² per
/// (m/s²/√Hz)², i.e. Hz. Order 0: γ(0) = f_s, the rest 0. Throws Error for invalid settings.
std::vector<double> antialias_autocovariance(const Acquisition& acq, double physics_rate_hz,
                                             std::size_t max_lag);

}  // namespace accelbench::model
