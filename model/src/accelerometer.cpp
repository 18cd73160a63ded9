#include "accelbench/model/accelerometer.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "accelbench/model/antialias.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/rng.hpp"

namespace accelbench::model {
namespace {

bool any(const Vec3& v) { return (v.array() != 0.0).any(); }

// std::round (half away from zero) without the libm call: trunc via the integer cast is
// exact for |x| < 2⁶³, and x − trunc(x) is exact, so the comparison with ½ is too.
inline double round_half_away(double x) {
  if (!(std::abs(x) < 9.0e15)) return std::round(x);  // huge or non-finite: already integral/NaN
  const double t = static_cast<double>(static_cast<std::int64_t>(x));
  const double f = x - t;
  // Branch-free: the half-way decisions are data-dependent coin flips for noisy readings.
  return t + static_cast<double>(f >= 0.5) - static_cast<double>(f <= -0.5);
}

void filter_in_place(const Biquad& q, std::vector<Vec3>& y) {
  if (y.empty()) return;
  for (int i = 0; i < 3; ++i) {
    // Steady state for a constant input equal to the first sample: no start-up transient.
    const double x0 = y[0](i);
    double z2 = (q.b2 - q.a2) * x0;
    double z1 = (q.b1 - q.a1) * x0 + z2;
    for (auto& v : y) {
      const double x = v(i);
      const double out = q.b0 * x + z1;
      z1 = q.b1 * x - q.a1 * out + z2;
      z2 = q.b2 * x - q.a2 * out;
      v(i) = out;
    }
  }
}

}  // namespace

DeterministicModel::DeterministicModel(const Deterministic& d) {
  const Mat3 M_S = Mat3::Identity() + d.M_dev;
  const Mat3 C_SB = rotation_from_rotvec(d.C_SB_rotvec_rad);
  M_ = M_S * C_SB;
  for (int i = 0; i < 3; ++i) K1_(i) = M_S.row(i).norm();
  TC_ = K1_.cwiseInverse().asDiagonal() * M_;
  K0_ = d.K0_mps2;
  dK1_ = d.dK1_asym;
  K2_ = d.K2_per_mps2;
  K3_ = d.K3_per_mps2sq;
  Kip_ = d.Kip_per_mps2;
  Kio_ = d.Kio_per_mps2;
  TB_ = d.TB_mps2_per_K;
  TSF_ = d.TSF_per_K;
  r_B_ = d.size_effect_r_B_m;
  theta0_c_ = d.theta0_c;
  size_effect_ = any(r_B_[0]) || any(r_B_[1]) || any(r_B_[2]);
  nonlinear_ = any(K2_) || any(K3_) || any(Kip_) || any(Kio_);
  asym_ = any(dK1_);
  thermal_ = any(TB_) || any(TSF_);
  linear_ = !size_effect_ && !nonlinear_ && !asym_ && !thermal_;
}

double temperature_at(const TemperatureProfile& tp, double t_s) {
  switch (tp.kind) {
    case TemperatureProfile::Kind::constant:
      return tp.start_c;
    case TemperatureProfile::Kind::ramp:
      return tp.start_c + tp.ramp_c_per_s * t_s;
    case TemperatureProfile::Kind::table: {
      const auto& t = tp.table_t_s;
      const auto& c = tp.table_c;
      if (t.empty()) return tp.start_c;
      if (t_s <= t.front()) return c.front();
      if (t_s >= t.back()) return c.back();
      const auto it = std::upper_bound(t.begin(), t.end(), t_s);
      const std::size_t k = static_cast<std::size_t>(it - t.begin());
      const double w = (t_s - t[k - 1]) / (t[k] - t[k - 1]);
      return c[k - 1] + w * (c[k] - c[k - 1]);
    }
    case TemperatureProfile::Kind::steps: {
      // Each step starts from where the previous settle had got to at its time.
      double theta = tp.start_c;
      for (std::size_t j = 0; j < tp.table_t_s.size() && tp.table_t_s[j] <= t_s; ++j) {
        const bool last = j + 1 == tp.table_t_s.size() || tp.table_t_s[j + 1] > t_s;
        const double until = last ? t_s : tp.table_t_s[j + 1];
        const double dt = until - tp.table_t_s[j];
        const double keep = tp.settle_tau_s > 0.0 ? std::exp(-dt / tp.settle_tau_s) : 0.0;
        theta = tp.table_c[j] + (theta - tp.table_c[j]) * keep;
      }
      return theta;
    }
  }
  return tp.start_c;
}

Vec3 turn_on_bias(const SensorParams& p, TrialKey key) {
  Vec3 b = Vec3::Zero();
  for (int i = 0; i < 3; ++i) {
    const double sd = p.noise.turn_on_bias_sd_mps2(i);
    if (sd > 0.0) b(i) = sd * RandomStream(key.seed, key.trial, "turn_on", i).normal();
  }
  return b;
}

MotionSeries decimate_for(const SensorParams& p, const MotionSeries& m) {
  if (m.dt_ns <= 0) throw Error("motion dt_ns = " + std::to_string(m.dt_ns) + ": expected a step > 0 ns");
  p.validate(m.rate_hz());
  if (p.acq.antialias_order > 0) return m;  // the filter needs every physics sample
  const std::size_t R = static_cast<std::size_t>(std::llround(m.rate_hz() / p.acq.sample_rate_hz));
  if (R == 1) return m;
  MotionSeries d;
  d.t0_ns = m.t0_ns;
  d.dt_ns = m.dt_ns * static_cast<std::int64_t>(R);
  const auto take = [R](const auto& v) {
    std::remove_cvref_t<decltype(v)> out;
    if (v.empty()) return out;
    out.reserve((v.size() - 1) / R + 1);
    for (std::size_t k = 0; k < v.size(); k += R) out.push_back(v[k]);
    return out;
  };
  d.f_B_mps2 = take(m.f_B_mps2);
  d.omega_B_radps = take(m.omega_B_radps);
  d.alpha_B_radps2 = take(m.alpha_B_radps2);
  d.temperature_c = take(m.temperature_c);
  return d;
}

LinearCalibration linear_truth(const SensorParams& p, TrialKey key, double temperature_c) {
  const double dtheta = temperature_c - p.det.theta0_c;
  LinearCalibration c = linear_part(p.det);
  c.M = (Vec3::Ones() + p.det.TSF_per_K * dtheta).asDiagonal() * c.M;
  c.b_mps2 += turn_on_bias(p, key) + p.det.TB_mps2_per_K * dtheta;
  return c;
}

void clip_to_range(Readings& r, double range_mps2) {
  r.saturated.assign(r.size(), 0);
  for (std::size_t k = 0; k < r.size(); ++k) {
    unsigned flags = 0;
    for (int i = 0; i < 3; ++i) {
      const double v = r.y_mps2[k](i);
      const double c = std::min(std::max(v, -range_mps2), range_mps2);
      flags |= static_cast<unsigned>(c != v) << i;
      r.y_mps2[k](i) = c;
    }
    r.saturated[k] = static_cast<std::uint8_t>(flags);
  }
}

Readings simulate_readings(const SensorParams& p, const MotionSeries& m, TrialKey key) {
  if (m.dt_ns <= 0) throw Error("motion dt_ns = " + std::to_string(m.dt_ns) + ": expected a step > 0 ns");
  const double phys_hz = m.rate_hz();
  p.validate(phys_hz);
  const std::size_t n_phys = m.size();
  const bool has_omega = !m.omega_B_radps.empty(), has_alpha = !m.alpha_B_radps2.empty();
  if (has_omega && m.omega_B_radps.size() != n_phys)
    throw Error("motion omega_B_radps has " + std::to_string(m.omega_B_radps.size()) + " samples: expected " +
                std::to_string(n_phys) + " (as f_B_mps2) or none");
  if (has_alpha && m.alpha_B_radps2.size() != n_phys)
    throw Error("motion alpha_B_radps2 has " + std::to_string(m.alpha_B_radps2.size()) +
                " samples: expected " + std::to_string(n_phys) + " (as f_B_mps2) or none");
  if (!m.temperature_c.empty() && m.temperature_c.size() != n_phys)
    throw Error("motion temperature_c has " + std::to_string(m.temperature_c.size()) + " samples: expected " +
                std::to_string(n_phys) + " (as f_B_mps2) or none");
  const DeterministicModel det(p.det);
  if (det.has_size_effect() && (!has_omega || !has_alpha))
    throw Error("det.size_effect_r_B_m is set but the motion carries no omega_B_radps/alpha_B_radps2");

  const std::int64_t R = std::llround(phys_hz / p.acq.sample_rate_hz);  // validate() checked it is integral
  const bool aa = p.acq.antialias_order > 0;
  const std::int64_t stride = aa ? 1 : R;  // physics samples between analog evaluations
  const std::size_t n_an = n_phys == 0 ? 0 : (n_phys - 1) / static_cast<std::size_t>(stride) + 1;
  const double rate_an_hz = phys_hz / static_cast<double>(stride);
  const double dt_an_s = 1.0 / rate_an_hz;
  const auto phys_index = [&](std::size_t j) { return j * static_cast<std::size_t>(stride); };

  // Temperature at the analog instants (needed by the thermal terms, the noise scaling and
  // the output).
  const Stochastic& ns = p.noise;
  const bool noise_scaled = any(ns.noise_orientation_coeff) || any(ns.noise_temperature_coeff_per_K);
  std::vector<double> theta(n_an);
  const auto t_s = [&](std::size_t j) {
    return units::ns_to_s(static_cast<std::int64_t>(phys_index(j)) * m.dt_ns);
  };
  if (!m.temperature_c.empty()) {
    for (std::size_t j = 0; j < n_an; ++j) theta[j] = m.temperature_c[phys_index(j)];
  } else if (p.temperature.kind == TemperatureProfile::Kind::constant) {
    std::fill(theta.begin(), theta.end(), p.temperature.start_c);
  } else if (p.temperature.kind == TemperatureProfile::Kind::ramp) {
    for (std::size_t j = 0; j < n_an; ++j)
      theta[j] = p.temperature.start_c + p.temperature.ramp_c_per_s * t_s(j);
  } else {
    for (std::size_t j = 0; j < n_an; ++j) theta[j] = temperature_at(p.temperature, t_s(j));
  }

  // Stage 1: deterministic part.
  std::vector<Vec3> y(n_an);
  std::vector<Vec3> u(noise_scaled ? n_an : 0);
  if (det.is_linear() && !noise_scaled) {
    const Mat3 M = det.M();
    const Vec3 b = det.K0();
    // Strided reads of the physics-rate input (one cache line per output sample): prefetch.
    constexpr std::size_t kAhead = 16;
    for (std::size_t j = 0; j < n_an; ++j) {
      if (j + kAhead < n_an) __builtin_prefetch(m.f_B_mps2[phys_index(j + kAhead)].data());
      y[j].noalias() = M * m.f_B_mps2[phys_index(j)] + b;
    }
  } else {
    const Vec3 zero = Vec3::Zero();
    for (std::size_t j = 0; j < n_an; ++j) {
      const std::size_t k = phys_index(j);
      y[j] = det.output<double>(m.f_B_mps2[k], has_omega ? m.omega_B_radps[k] : zero,
                                has_alpha ? m.alpha_B_radps2[k] : zero, theta[j],
                                noise_scaled ? &u[j] : nullptr);
    }
  }

  // Stage 2: noise, axis by axis, each process its own stream, drawn in blocks into a
  // contiguous per-axis sum that is added to y once (disabled processes draw nothing).
  const Vec3 b_on = turn_on_bias(p, key);
  // acc: the axis's noise sum; w: one process's draws (uninitialised: each is drawn before use).
  std::vector<double> acc;
  const std::unique_ptr<double[]> w_buffer(n_an > 0 ? new double[n_an] : nullptr);
  double* const w = w_buffer.get();
  for (int i = 0; i < 3; ++i) {
    const double N = ns.noise_density_mps2_rthz(i), B = ns.bias_instability_mps2(i);
    const double K = ns.random_walk_mps3_rthz(i);
    if (n_an == 0 || (N <= 0.0 && B <= 0.0 && K <= 0.0)) {
      if (b_on(i) != 0.0)
        for (auto& v : y) v(i) += b_on(i);
      continue;
    }
    acc.resize(n_an);
    if (N > 0.0) {
      RandomStream(key.seed, key.trial, "white", i).fill_normal(w, n_an, N * std::sqrt(rate_an_hz));
      // acc = b_on + white, in one pass (the sum a filled acc plus the draws would give); white
      // noise alone goes straight into y, the same sum without the pass through acc.
      const bool alone = B <= 0.0 && K <= 0.0;
      if (noise_scaled) {
        const double cu = ns.noise_orientation_coeff(i) / units::kStandardGravity_mps2;
        const double ct = ns.noise_temperature_coeff_per_K(i);
        for (std::size_t j = 0; j < n_an; ++j)
          acc[j] = b_on(i) + w[j] * (1.0 + cu * std::abs(u[j](i)) + ct * (theta[j] - p.det.theta0_c));
      } else if (alone) {
        for (std::size_t j = 0; j < n_an; ++j) y[j](i) += b_on(i) + w[j];
        continue;
      } else {
        for (std::size_t j = 0; j < n_an; ++j) acc[j] = b_on(i) + w[j];
      }
    } else {
      std::fill(acc.begin(), acc.end(), b_on(i));
    }
    if (B > 0.0) {
      const double tau = ns.bias_instability_tau_s(i);
      const double phi = std::exp(-dt_an_s / tau);
      // Exact discretisation of the first-order Gauss–Markov process, started stationary:
      // drive sd B √(1 − φ²), written with expm1 to keep precision for Δt ≪ τ_c.
      const double drive = B * std::sqrt(-std::expm1(-2.0 * dt_an_s / tau));
      RandomStream(key.seed, key.trial, "instability", i).fill_normal(w, n_an);
      double b = B * w[0];
      acc[0] += b;
      for (std::size_t j = 1; j < n_an; ++j) {
        b = phi * b + drive * w[j];
        acc[j] += b;
      }
    }
    if (K > 0.0) {
      RandomStream(key.seed, key.trial, "random_walk", i).fill_normal(w, n_an, K * std::sqrt(dt_an_s));
      double r = 0.0;
      for (std::size_t j = 0; j < n_an; ++j) {
        acc[j] += r;
        r += w[j];
      }
    }
    for (std::size_t j = 0; j < n_an; ++j) y[j](i) += acc[j];
  }

  // Stage 3: anti-alias filter at the physics rate, then decimation.
  std::vector<double> theta_out;
  if (aa) {
    filter_in_place(butterworth(p.acq.antialias_order, p.acq.antialias_bandwidth_hz, phys_hz), y);
    const std::size_t n_out = n_phys == 0 ? 0 : (n_phys - 1) / static_cast<std::size_t>(R) + 1;
    for (std::size_t k = 0; k < n_out; ++k) {
      y[k] = y[k * static_cast<std::size_t>(R)];
      theta[k] = theta[k * static_cast<std::size_t>(R)];
    }
    y.resize(n_out);
    theta.resize(n_out);
  }
  const std::size_t n_out = y.size();

  // Stage 4: spikes, Poisson arrivals on the output sample grid.
  if (ns.spike_rate_hz > 0.0 && ns.spike_size_mps2 > 0.0) {
    const double mean_gap_samples = p.acq.sample_rate_hz / ns.spike_rate_hz;
    for (int i = 0; i < 3; ++i) {
      RandomStream s(key.seed, key.trial, "spikes", i);
      double pos = 0.0;
      for (;;) {
        pos += -std::log1p(-s.uniform()) * mean_gap_samples;  // exponential gap
        if (!(pos < static_cast<double>(n_out))) break;
        const double sign = s.uniform() < 0.5 ? -1.0 : 1.0;
        y[static_cast<std::size_t>(pos)](i) += sign * ns.spike_size_mps2;
      }
    }
  }

  Readings out;
  out.sample_rate_hz = p.acq.sample_rate_hz;
  out.y_mps2 = std::move(y);

  // Stage 5: range, stage 6: quantization.
  const double range = p.acq.range_mps2, lsb = p.acq.resolution_mps2;
  if (std::isfinite(range) || lsb > 0.0) {
    clip_to_range(out, range);
    if (lsb > 0.0) {
      // v / lsb, not v · (1/lsb): the latter can differ by one ulp and flip a half-way case.
      for (auto& v : out.y_mps2)
        for (int i = 0; i < 3; ++i) v(i) = lsb * round_half_away(v(i) / lsb);
    }
  } else {
    out.saturated.assign(n_out, 0);
  }

  // Stage 7: timestamps, jitter, drops.
  const std::int64_t period_ns = R * m.dt_ns;
  std::vector<std::int64_t> t(n_out);
  for (std::size_t k = 0; k < n_out; ++k) t[k] = m.t0_ns + static_cast<std::int64_t>(k) * period_ns;
  if (p.acq.timestamp_jitter_s > 0.0) {
    RandomStream s(key.seed, key.trial, "jitter", 0);
    const double sd_ns = p.acq.timestamp_jitter_s * 1e9, bound_ns = 0.45 * static_cast<double>(period_ns);
    for (auto& tk : t) {
      double j;
      do j = sd_ns * s.normal();
      while (std::abs(j) > bound_ns);
      tk += std::llround(j);
    }
  }
  out.t_ns = std::move(t);
  out.temperature_c = std::move(theta);
  if (p.acq.drop_probability > 0.0) {
    RandomStream s(key.seed, key.trial, "drops", 0);
    std::size_t kept = 0;
    for (std::size_t k = 0; k < n_out; ++k) {
      if (s.uniform() < p.acq.drop_probability) continue;
      out.t_ns[kept] = out.t_ns[k];
      out.y_mps2[kept] = out.y_mps2[k];
      out.temperature_c[kept] = out.temperature_c[k];
      out.saturated[kept] = out.saturated[k];
      ++kept;
    }
    out.t_ns.resize(kept);
    out.y_mps2.resize(kept);
    out.temperature_c.resize(kept);
    out.saturated.resize(kept);
  }
  return out;
}

}  // namespace accelbench::model
