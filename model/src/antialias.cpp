#include "accelbench/model/antialias.hpp"

#include <cmath>
#include <string>

#include "accelbench/model/text.hpp"
#include "accelbench/model/types.hpp"

namespace accelbench::model {

Biquad butterworth(int order, double fc_hz, double fs_hz) {
  // Bilinear transform with the cutoff prewarped so that the -3 dB point is exact.
  const double K = std::tan(units::kPi * fc_hz / fs_hz);
  Biquad q;
  if (order == 1) {
    q.b0 = q.b1 = K / (1 + K);
    q.a1 = (K - 1) / (K + 1);
  } else {
    const double norm = 1 / (1 + std::sqrt(2.0) * K + K * K);
    q.b0 = K * K * norm;
    q.b1 = 2 * q.b0;
    q.b2 = q.b0;
    q.a1 = 2 * (K * K - 1) * norm;
    q.a2 = (1 - std::sqrt(2.0) * K + K * K) * norm;
  }
  return q;
}

void validate(const AntialiasFilter& f, double fs_hz) {
  if (f.order < 0 || f.order > 2)
    throw Error("anti-alias filter order " + std::to_string(f.order) + ": expected 0 (none), 1 or 2");
  if (f.order == 0) return;
  if (!(f.physics_rate_hz > 0.0) || !std::isfinite(f.physics_rate_hz))
    throw Error("anti-alias filter physics rate " + num(f.physics_rate_hz) + " Hz: expected > 0");
  if (!(f.bandwidth_hz > 0.0) || !(f.bandwidth_hz < f.physics_rate_hz / 2))
    throw Error("anti-alias filter bandwidth " + num(f.bandwidth_hz) +
                " Hz: expected > 0 and below half the " + num(f.physics_rate_hz) + " Hz physics rate");
  if (!(fs_hz > 0.0) || !std::isfinite(fs_hz))
    throw Error("anti-alias filter: the sample rate " + num(fs_hz) + " Hz: expected > 0");
  const double R = f.physics_rate_hz / fs_hz;
  if (!(R >= 1.0 - 1e-9) || std::abs(R - std::round(R)) > 1e-9 * R)
    throw Error("anti-alias filter physics rate " + num(f.physics_rate_hz, 12) +
                " Hz is not a whole multiple of the sample rate " + num(fs_hz, 12) + " Hz");
}

std::vector<double> antialias_autocovariance(const Acquisition& acq, double physics_rate_hz,
                                             std::size_t max_lag) {
  std::vector<double> g_out(max_lag + 1, 0.0);
  if (acq.antialias_order == 0) {
    g_out[0] = acq.sample_rate_hz;
    return g_out;
  }
  validate(AntialiasFilter{acq.antialias_order, acq.antialias_bandwidth_hz, physics_rate_hz},
           acq.sample_rate_hz);
  const auto R = static_cast<std::size_t>(std::llround(physics_rate_hz / acq.sample_rate_hz));
  // Impulse response until it has decayed below double precision of its peak (the poles lie
  // inside the unit circle; a long enough quiet stretch is the convergence test).
  const Biquad q = butterworth(acq.antialias_order, acq.antialias_bandwidth_hz, physics_rate_hz);
  std::vector<double> g;
  double z1 = 0.0, z2 = 0.0, peak = 0.0;
  std::size_t quiet = 0;
  // 4 Mi physics samples (32 MB): far beyond any real part's filter (a 40 Hz order-2 filter at
  // 1 kHz decays within 300), a clear refusal for a cutoff far below the physics rate.
  constexpr std::size_t kMaxLength = std::size_t{1} << 22;
  const std::size_t needed = max_lag * R + 1;
  if (needed > kMaxLength)
    throw Error("anti-alias filter: " + std::to_string(max_lag) + " output lags at decimation " +
                std::to_string(R) + " need more than " + std::to_string(kMaxLength) + " physics samples");
  for (std::size_t j = 0;; ++j) {
    const double x = j == 0 ? 1.0 : 0.0;
    const double y = q.b0 * x + z1;
    z1 = q.b1 * x - q.a1 * y + z2;
    z2 = q.b2 * x - q.a2 * y;
    g.push_back(y);
    peak = std::max(peak, std::abs(y));
    quiet = std::abs(y) < 1e-18 * peak ? quiet + 1 : 0;
    if (quiet >= 8 && g.size() >= needed) break;
    if (g.size() > kMaxLength)
      throw Error("anti-alias filter (bandwidth " + num(acq.antialias_bandwidth_hz) + " Hz at " +
                  num(physics_rate_hz) + " Hz): the impulse response does not decay within " +
                  std::to_string(kMaxLength) + " physics samples (the bandwidth is too far below the rate)");
  }
  for (std::size_t h = 0; h <= max_lag; ++h) {
    const std::size_t lag = h * R;
    long double s = 0.0L;
    for (std::size_t m = 0; m + lag < g.size(); ++m) s += static_cast<long double>(g[m]) * g[m + lag];
    g_out[h] = physics_rate_hz * static_cast<double>(s);
  }
  return g_out;
}

}  // namespace accelbench::model
