#include "accelbench/calib/noise_whitening.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "accelbench/model/text.hpp"
#include "accelbench/model/types.hpp"

namespace accelbench::calib {

Whitener whitener_from(const std::vector<double>& rho) {
  if (rho.empty() || !(rho[0] > 0.0)) throw Error("whitening: the autocovariance at lag 0 must be > 0");
  const std::size_t L = rho.size() - 1;
  Whitener w;
  w.phi.push_back({});
  w.v.push_back(rho[0]);
  std::vector<std::vector<double>> phi{{}};
  std::vector<double> v{rho[0]};
  std::size_t p = 0;
  for (std::size_t t = 1; t <= L; ++t) {
    const std::vector<double>& prev = phi[t - 1];
    double num = rho[t];
    for (std::size_t k = 1; k < t; ++k) num -= prev[k - 1] * rho[t - k];
    const double alpha = num / v[t - 1];
    std::vector<double> cur(t);
    for (std::size_t k = 1; k < t; ++k) cur[k - 1] = prev[k - 1] - alpha * prev[t - k - 1];
    cur[t - 1] = alpha;
    const double vt = v[t - 1] * (1.0 - alpha * alpha);
    if (!(vt > 0.0) || !std::isfinite(vt))
      throw Error("whitening: the autocovariance is not positive definite at lag " + std::to_string(t) +
                  " (partial autocorrelation " + model::num(alpha) + ")");
    w.pacf.push_back(alpha);
    phi.push_back(std::move(cur));
    v.push_back(vt);
    if (std::abs(alpha) > kWhiteningPacfTolerance) p = t;
  }
  w.phi.assign(phi.begin(), phi.begin() + static_cast<std::ptrdiff_t>(p + 1));
  w.v.assign(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(p + 1));
  return w;
}

void Whitener::apply(const double* x, std::size_t n, double* out) const {
  const std::size_t p = order();
  for (std::size_t t = 0; t < n; ++t) {
    const std::size_t r = t < p ? t : p;
    const std::vector<double>& c = phi[r];
    double e = x[t];
    for (std::size_t k = 1; k <= r; ++k) e -= c[k - 1] * x[t - k];
    out[t] = e / std::sqrt(v[r]);
  }
}

double Whitener::white_gain(std::size_t n) const {
  if (n == 0) return 1.0;
  const std::size_t p = order();
  double s = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    const std::size_t r = t < p ? t : p;
    if (t > p) {  // every later row is the AR(p) row
      double row = 1.0;
      for (double c : phi[p]) row += c * c;
      s += static_cast<double>(n - t) * row / v[p];
      break;
    }
    double row = 1.0;
    for (double c : phi[r]) row += c * c;
    s += row / v[r];
  }
  return s / static_cast<double>(n);
}

Whitener antialias_whitener(const model::AntialiasFilter& f, double fs_hz) {
  model::validate(f, fs_hz);
  model::Acquisition acq;
  acq.sample_rate_hz = fs_hz;
  acq.antialias_order = f.order;
  acq.antialias_bandwidth_hz = f.bandwidth_hz;
  if (f.order == 0) return whitener_from({1.0});
  // Lags in doubling blocks until the partial autocorrelations have died out well inside them
  // (a dozen lags for the shipped parts: the long sums of 256 lags are rarely needed).
  for (std::size_t L = 32;; L *= 2) {
    L = std::min(L, kWhiteningMaxOrder);
    std::vector<double> rho = model::antialias_autocovariance(acq, f.physics_rate_hz, L);
    for (double& r : rho) r /= fs_hz;
    Whitener w = whitener_from(rho);
    if (w.order() + 8 <= L || L == kWhiteningMaxOrder) return w;
  }
}

}  // namespace accelbench::calib
