// The interval means under the sensor's whole noise model and the bounds that use it (crlb.hpp).
//
// Per axis the noise of the output samples is the sum of independent zero-mean processes, so
// the covariance of two interval means is the sum of each process's double sum over the two
// intervals' samples. Each sum has a closed form (white, Gauss–Markov, random walk) or a short
// lag sum (the anti-alias filter's correlation, which decays within a few output samples).
#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <numeric>

#include "accelbench/model/antialias.hpp"
#include "accelbench/model/text.hpp"
#include "accelbench/study/engine/crlb.hpp"
#include "crlb_jacobian.hpp"

namespace accelbench::study {

namespace {

/// ρ(h) = γ(h)/f_s of unit-σ white noise (σ the unfiltered per-sample sd at f_s), h = 0..L, L
/// where the filter's correlation has fallen below 1e-13 of ρ(0). The last filter is kept per
/// thread: a design search evaluates the bound thousands of times for one sensor.
const std::vector<double>& filter_correlation(const model::Acquisition& acq, double physics_rate_hz) {
  struct Cached {
    int order = -1;
    double bandwidth_hz = 0, physics_rate_hz = 0, sample_rate_hz = 0;
    std::vector<double> rho;
  };
  thread_local Cached c;
  if (c.order == acq.antialias_order && c.bandwidth_hz == acq.antialias_bandwidth_hz &&
      c.physics_rate_hz == physics_rate_hz && c.sample_rate_hz == acq.sample_rate_hz)
    return c.rho;
  std::vector<double> gamma;
  for (std::size_t L = 16;; L *= 2) {
    gamma = model::antialias_autocovariance(acq, physics_rate_hz, L);
    if (std::abs(gamma[L]) <= 1e-13 * gamma[0] || L >= 65536) break;
  }
  std::size_t last = gamma.size() - 1;
  while (last > 0 && std::abs(gamma[last]) <= 1e-13 * gamma[0]) --last;
  c.rho.assign(gamma.begin(), gamma.begin() + static_cast<std::ptrdiff_t>(last) + 1);
  for (double& r : c.rho) r /= acq.sample_rate_hz;
  c.order = acq.antialias_order;
  c.bandwidth_hz = acq.antialias_bandwidth_hz;
  c.physics_rate_hz = physics_rate_hz;
  c.sample_rate_hz = acq.sample_rate_hz;
  return c.rho;
}

/// Σ_{j∈[a, a+n), j'∈[c, c+m)} ρ(|j' − j|) for the lags ρ covers (0 beyond them).
double lag_sum(const std::vector<double>& rho, long long a, long long n, long long c, long long m) {
  const auto L = static_cast<long long>(rho.size()) - 1;
  const long long h_lo = std::max(c - (a + n - 1), -L), h_hi = std::min(c + m - 1 - a, L);
  double s = 0.0;
  for (long long h = h_lo; h <= h_hi; ++h) {
    // Pairs with j' − j = h: j ∈ [max(a, c − h), min(a + n, c + m − h)).
    const long long count = std::min(a + n, c + m - h) - std::max(a, c - h);
    if (count > 0) s += static_cast<double>(count) * rho[static_cast<std::size_t>(std::llabs(h))];
  }
  return s;
}

struct Span {
  long long a = 0;  ///< first output sample index from the record start
  long long n = 0;  ///< samples
};

}  // namespace

std::array<Eigen::MatrixXd, 3> interval_mean_covariance(const model::SensorParams& sensor,
                                                        const std::vector<CrlbInterval>& intervals,
                                                        double physics_rate_hz) {
  const auto K = static_cast<Eigen::Index>(intervals.size());
  const double fs = sensor.acq.sample_rate_hz;
  if (!(fs > 0.0))
    throw Error("interval_mean_covariance: sample_rate_hz " + model::num(fs) + ": expected > 0");
  const bool filtered = sensor.acq.antialias_order > 0;
  if (filtered && !(physics_rate_hz > 0.0))
    throw Error("interval_mean_covariance: the anti-alias filter (order " +
                std::to_string(sensor.acq.antialias_order) + ") needs the physics rate it runs at");
  const std::vector<double> no_filter{1.0};
  const std::vector<double>& rho = filtered ? filter_correlation(sensor.acq, physics_rate_hz) : no_filter;

  std::vector<Span> span(intervals.size());
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    span[k].a = std::llround(intervals[k].start_s * fs);
    span[k].n = std::llround(intervals[k].samples);
    if (span[k].n < 1)
      throw Error("interval_mean_covariance: interval " + std::to_string(k) + " has " +
                  model::num(intervals[k].samples) + " samples: expected at least 1");
  }
  const Vec3 B = sensor.noise.bias_instability_mps2, tau = sensor.noise.bias_instability_tau_s;
  const Vec3 Kr = sensor.noise.random_walk_mps3_rthz;
  const bool couples = filtered || (B.array() > 0.0).any() || (Kr.array() > 0.0).any();
  if (couples) {
    // The coupled terms need the intervals' places in the record; overlapping ones mean the
    // times were not given.
    std::vector<std::size_t> order(span.size());
    std::iota(order.begin(), order.end(), std::size_t{0});
    std::sort(order.begin(), order.end(),
              [&](std::size_t x, std::size_t y) { return span[x].a < span[y].a; });
    for (std::size_t q = 1; q < order.size(); ++q) {
      const Span &p = span[order[q - 1]], &c = span[order[q]];
      if (c.a < p.a + p.n)
        throw Error("interval_mean_covariance: intervals " + std::to_string(order[q - 1]) + " and " +
                    std::to_string(order[q]) + " overlap (samples " + std::to_string(p.a) + ".." +
                    std::to_string(p.a + p.n - 1) + " and from " + std::to_string(c.a) +
                    "): the noise couples them, so each needs its start_s");
    }
  }
  const double q_var = sensor.acq.resolution_mps2 * sensor.acq.resolution_mps2 / 12.0;

  std::array<Eigen::MatrixXd, 3> S;
  for (int i = 0; i < 3; ++i) {
    Eigen::MatrixXd& C = S[static_cast<std::size_t>(i)];
    C = Eigen::MatrixXd::Zero(K, K);
    // Gauss–Markov at the output rate: the model's AR(1) at rate r decimated to f_s is the
    // AR(1) with φ = exp(−1/(f_s τ_c)); 1 − φ^m through expm1 keeps precision for f_s τ_c ≫ 1.
    const bool gm = B[i] > 0.0;
    const double eps = gm ? 1.0 / (fs * tau[i]) : 0.0;
    const double one_m_phi = -std::expm1(-eps);
    const auto one_m_phi_pow = [&](long long m) { return -std::expm1(-static_cast<double>(m) * eps); };
    for (Eigen::Index k = 0; k < K; ++k) {
      const auto& ik = intervals[static_cast<std::size_t>(k)];
      const Span sk = span[static_cast<std::size_t>(k)];
      const double nk = static_cast<double>(sk.n);
      for (Eigen::Index l = k; l < K; ++l) {
        const auto& il = intervals[static_cast<std::size_t>(l)];
        const Span sl = span[static_cast<std::size_t>(l)];
        const double nl = static_cast<double>(sl.n);
        double c = 0.0;
        if (k == l) {
          // White: ρ(0) n + 2 Σ_h (n − h) ρ(h), i.e. σ²/n without a filter.
          c += ik.sigma_mps2[i] * ik.sigma_mps2[i] * lag_sum(rho, sk.a, sk.n, sk.a, sk.n) / (nk * nk);
          if (gm) {
            // Σ_{j,j'} φ^|j−j'| = [n (1 − φ²) − 2φ (1 − φⁿ)] / (1 − φ)².
            const double phi = 1.0 - one_m_phi;
            const double s =
                (nk * -std::expm1(-2.0 * eps) - 2.0 * phi * one_m_phi_pow(sk.n)) / (one_m_phi * one_m_phi);
            c += B[i] * B[i] * s / (nk * nk);
          }
          // Random walk: Var r_j = K² j / f_s; Σ_{j,j'} min = n² a + n (n−1)(2n−1)/6.
          if (Kr[i] > 0.0)
            c +=
                Kr[i] * Kr[i] / fs * (static_cast<double>(sk.a) + (nk - 1.0) * (2.0 * nk - 1.0) / (6.0 * nk));
          c += q_var / nk;
        } else if (couples) {
          const bool k_first = sk.a < sl.a;
          const Span& e = k_first ? sk : sl;  // the earlier interval
          const Span& f = k_first ? sl : sk;
          if (filtered)
            c += ik.sigma_mps2[i] * il.sigma_mps2[i] * lag_sum(rho, sk.a, sk.n, sl.a, sl.n) / (nk * nl);
          if (gm) {
            // Σ φ^{j'−j} = φ^{gap} (1 − φ^{n_e})(1 − φ^{n_f}) / (1 − φ)², gap = f.a − (e.a + n_e − 1).
            const auto gap = static_cast<double>(f.a - (e.a + e.n - 1));
            c += B[i] * B[i] * std::exp(-gap * eps) * one_m_phi_pow(e.n) * one_m_phi_pow(f.n) /
                 (one_m_phi * one_m_phi * nk * nl);
          }
          // Random walk, e before f: min(j, j') = j, so K² times the mean time of e.
          if (Kr[i] > 0.0)
            c += Kr[i] * Kr[i] / fs * (static_cast<double>(e.a) + (static_cast<double>(e.n) - 1.0) / 2.0);
        }
        C(k, l) = C(l, k) = c;
      }
    }
  }
  return S;
}

std::optional<Eigen::MatrixXd> crlb_known_pose_noise(const model::SensorParams& sensor,
                                                     const std::vector<CrlbInterval>& intervals,
                                                     double physics_rate_hz) {
  const std::array<Eigen::MatrixXd, 3> S = interval_mean_covariance(sensor, intervals, physics_rate_hz);
  const auto K = static_cast<Eigen::Index>(intervals.size());
  Eigen::MatrixXd H(K, 4);
  for (Eigen::Index k = 0; k < K; ++k)
    H.row(k) << intervals[static_cast<std::size_t>(k)].f_B_mps2.transpose(), 1.0;
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(12, 12);
  for (int i = 0; i < 3; ++i) {
    const Eigen::LLT<Eigen::MatrixXd> llt(S[static_cast<std::size_t>(i)]);
    if (llt.info() != Eigen::Success) return std::nullopt;  // noise-free: no finite bound
    const Eigen::MatrixXd W = llt.matrixL().solve(H);       // Σ^{-1/2} H
    const Eigen::Matrix4d Ii = W.transpose() * W;
    const int idx[4] = {3 * i, 3 * i + 1, 3 * i + 2, 9 + i};
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) info(idx[r], idx[c]) = Ii(r, c);
  }
  return invert_information(info);
}

std::optional<Eigen::MatrixXd> crlb_orientation_free_noise(const model::LinearCalibration& truth,
                                                           const model::SensorParams& sensor,
                                                           const std::vector<CrlbInterval>& intervals,
                                                           double physics_rate_hz) {
  const std::array<Eigen::MatrixXd, 3> S = interval_mean_covariance(sensor, intervals, physics_rate_hz);
  const detail::OrientationFreeJacobian jac(truth);
  const auto K = static_cast<Eigen::Index>(intervals.size());
  const Eigen::Index P = 9 + 2 * K;  // the intrinsic 9, then two direction nuisances per interval
  std::array<Eigen::MatrixXd, 3> J;
  for (auto& Ji : J) Ji = Eigen::MatrixXd::Zero(K, P);
  for (Eigen::Index k = 0; k < K; ++k) {
    Eigen::Matrix<double, 3, 11> Jk;
    if (!jac.of(intervals[static_cast<std::size_t>(k)].f_B_mps2, &Jk)) return std::nullopt;
    for (int i = 0; i < 3; ++i) {
      J[static_cast<std::size_t>(i)].block(k, 0, 1, 9) = Jk.block<1, 9>(i, 0);
      J[static_cast<std::size_t>(i)].block(k, 9 + 2 * k, 1, 2) = Jk.block<1, 2>(i, 9);
    }
  }
  Eigen::MatrixXd info = Eigen::MatrixXd::Zero(P, P);
  for (int i = 0; i < 3; ++i) {
    const Eigen::LLT<Eigen::MatrixXd> llt(S[static_cast<std::size_t>(i)]);
    if (llt.info() != Eigen::Success) return std::nullopt;
    const Eigen::MatrixXd W = llt.matrixL().solve(J[static_cast<std::size_t>(i)]);
    info.selfadjointView<Eigen::Lower>().rankUpdate(W.transpose());
  }
  info = Eigen::MatrixXd(info.selfadjointView<Eigen::Lower>());
  // Σ couples the intervals, so the nuisance block is 2K × 2K: one Schur complement over all.
  const Eigen::LLT<Eigen::MatrixXd> vv(info.bottomRightCorner(2 * K, 2 * K));
  if (vv.info() != Eigen::Success) return std::nullopt;
  const Eigen::MatrixXd Ivt = info.bottomLeftCorner(2 * K, 9);
  Eigen::MatrixXd eff = info.topLeftCorner(9, 9) - Ivt.transpose() * vv.solve(Ivt);
  eff = 0.5 * (eff + eff.transpose()).eval();
  return invert_information(eff);
}

}  // namespace accelbench::study
