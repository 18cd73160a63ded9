#include "accelbench/calib/noise.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "accelbench/calib/noise_beside.hpp"
#include "accelbench/model/text.hpp"
#include "common.hpp"

namespace accelbench::calib {

IntervalResiduals interval_residuals(const model::Readings& r, const StaticInterval& s) {
  IntervalResiduals out;
  if (s.end > r.size() || s.begin >= s.end)
    throw Error("noise: interval [" + std::to_string(s.begin) + ", " + std::to_string(s.end) +
                ") outside the readings (" + std::to_string(r.size()) + " samples)");
  const std::size_t n = s.end - s.begin;
  if (n < 3) return out;
  // Times from the timestamps (a dropped sample leaves a gap the line must see), centred.
  double t_mean = 0.0;
  Vec3 y_mean = Vec3::Zero();
  const std::int64_t t0 = r.t_ns[s.begin];
  for (std::size_t j = s.begin; j < s.end; ++j) {
    t_mean += static_cast<double>(r.t_ns[j] - t0) * 1e-9;
    y_mean += r.y_mps2[j];
  }
  t_mean /= static_cast<double>(n);
  y_mean /= static_cast<double>(n);
  double stt = 0.0;
  Vec3 sty = Vec3::Zero(), syy = Vec3::Zero();
  for (std::size_t j = s.begin; j < s.end; ++j) {
    const double dt = static_cast<double>(r.t_ns[j] - t0) * 1e-9 - t_mean;
    const Vec3 dy = r.y_mps2[j] - y_mean;
    stt += dt * dt;
    sty += dt * dy;
    syy += dy.cwiseProduct(dy);
  }
  out.samples = static_cast<double>(n);
  for (int i = 0; i < 3; ++i)
    out.rss_mps2sq[i] = std::max(0.0, syy[i] - (stt > 0.0 ? sty[i] * sty[i] / stt : 0.0));
  // Lag-1 products of the residuals, for the test of correlated samples.
  const Vec3 slope = stt > 0.0 ? Vec3(sty / stt) : Vec3::Zero();
  // Summed in a local, not in `out`: through memory each step would wait on the last one's store.
  Vec3 prev = Vec3::Zero(), lag1 = out.lag1_mps2sq;
  for (std::size_t j = s.begin; j < s.end; ++j) {
    const double dt = static_cast<double>(r.t_ns[j] - t0) * 1e-9 - t_mean;
    const Vec3 res = r.y_mps2[j] - y_mean - slope * dt;
    if (j > s.begin) lag1 += res.cwiseProduct(prev);
    prev = res;
  }
  out.lag1_mps2sq = lag1;
  return out;
}

IntervalResiduals whitened_interval_residuals(const model::Readings& r, const StaticInterval& s,
                                              const Whitener& w) {
  IntervalResiduals out = interval_residuals(r, s);  // checks the range; keeps the lag-1 sums
  if (out.samples == 0) return out;
  const std::size_t n = s.end - s.begin;
  // Centred data and regressors (the centring is in the line's span: the GLS residual is the
  // same, the whitened numbers smaller).
  const std::int64_t t0 = r.t_ns[s.begin];
  std::vector<double> x(n), ones(n, 1.0), u1(n), u2(n), yw(n);
  double t_mean = 0.0;
  for (std::size_t j = 0; j < n; ++j) t_mean += static_cast<double>(r.t_ns[s.begin + j] - t0) * 1e-9;
  t_mean /= static_cast<double>(n);
  for (std::size_t j = 0; j < n; ++j) x[j] = static_cast<double>(r.t_ns[s.begin + j] - t0) * 1e-9 - t_mean;
  w.apply(ones.data(), n, u1.data());
  w.apply(x.data(), n, u2.data());
  Eigen::Matrix2d ZtZ = Eigen::Matrix2d::Zero();
  for (std::size_t j = 0; j < n; ++j) {
    ZtZ(0, 0) += u1[j] * u1[j];
    ZtZ(0, 1) += u1[j] * u2[j];
    ZtZ(1, 1) += u2[j] * u2[j];
  }
  ZtZ(1, 0) = ZtZ(0, 1);
  const Eigen::LDLT<Eigen::Matrix2d> ldlt(ZtZ);
  for (int i = 0; i < 3; ++i) {
    double mean = 0.0;
    for (std::size_t j = 0; j < n; ++j) mean += r.y_mps2[s.begin + j][i];
    mean /= static_cast<double>(n);
    for (std::size_t j = 0; j < n; ++j) x[j] = r.y_mps2[s.begin + j][i] - mean;
    w.apply(x.data(), n, yw.data());
    Eigen::Vector2d Zty = Eigen::Vector2d::Zero();
    for (std::size_t j = 0; j < n; ++j) Zty += Eigen::Vector2d(u1[j], u2[j]) * yw[j];
    const Eigen::Vector2d beta = ldlt.solve(Zty);
    double rss = 0.0;
    for (std::size_t j = 0; j < n; ++j) {
      const double e = yw[j] - beta[0] * u1[j] - beta[1] * u2[j];
      rss += e * e;
    }
    out.rss_mps2sq[i] = rss;
  }
  return out;
}

bool is_initial_rest(const model::Readings& r, const StaticInterval& first, const NoiseOptions& options) {
  if (r.t_ns.empty()) return false;
  return static_cast<double>(first.start_ns - r.t_ns.front()) * 1e-9 <= options.rest_start_s;
}

NoiseStatistics noise_statistics(const model::Readings& r, const std::vector<StaticInterval>& intervals,
                                 const NoiseOptions& options) {
  NoiseStatistics st;
  st.sample_rate_hz = r.sample_rate_hz;
  st.options = options;
  st.intervals.reserve(intervals.size());
  if (options.antialias.order > 0) {
    const Whitener w = antialias_whitener(options.antialias, r.sample_rate_hz);
    st.whitening_order = w.order();
    for (const auto& s : intervals) st.intervals.push_back(whitened_interval_residuals(r, s, w));
  } else {
    for (const auto& s : intervals) st.intervals.push_back(interval_residuals(r, s));
  }
  if (!intervals.empty() && is_initial_rest(r, intervals.front(), options)) {
    const StaticInterval& first = intervals.front();
    st.rest_s = static_cast<double>(first.end_ns - first.start_ns) * 1e-9;
    if (st.rest_s >= options.min_rest_s && first.samples >= 8 && r.sample_rate_hz > 0.0) {
      std::array<model::AllanCurve, 3> c;
      std::array<RestSpectrum, 3> spec;
      std::vector<double> y(first.samples);
      for (int i = 0; i < 3; ++i) {
        for (std::size_t j = 0; j < first.samples; ++j) y[j] = r.y_mps2[first.begin + j][i];
        c[static_cast<std::size_t>(i)] = model::allan_deviation(y, r.sample_rate_hz);
        spec[static_cast<std::size_t>(i)] = rest_spectrum(y.data(), y.size(), 1.0 / r.sample_rate_hz);
      }
      st.rest_allan = c;
      st.rest_spectrum = spec;
    }
  }
  return st;
}

double noise_dof(const NoiseStatistics& st) {
  double dof = 0.0;
  for (const auto& iv : st.intervals)
    if (iv.samples > IntervalResiduals::kFitted) dof += iv.samples - IntervalResiduals::kFitted;
  return dof;
}

Estimate noise_estimate(const NoiseStatistics& st) {
  const double dof = noise_dof(st);
  if (!(dof > 0.0))
    throw Error("noise: the static intervals leave no residual freedom (" +
                std::to_string(st.intervals.size()) +
                " intervals, each needs at least 3 samples for its line)");
  if (!(st.sample_rate_hz > 0.0) || !std::isfinite(st.sample_rate_hz))
    throw Error("noise: the readings' sample rate " + detail::fmt(st.sample_rate_hz) + " Hz: expected > 0");
  Estimate e;
  e.method = "noise";
  // B and K from the initial rest's spectrum, where the likelihood shows them.
  std::array<std::optional<RestNoiseEstimate>, 3> rest;
  if (st.rest_spectrum) {
    for (int i = 0; i < 3; ++i) {
      const auto ai = static_cast<std::size_t>(i);
      // Start from the Allan reading where it shows a term.
      const model::NoiseFit f = model::fit_noise((*st.rest_allan)[ai], st.options.max_rel_error);
      const double* gm_sd = f.gauss_markov_sd ? &*f.gauss_markov_sd : nullptr;
      const double* gm_tau = f.gauss_markov_tau_s ? &*f.gauss_markov_tau_s : nullptr;
      const double* rw = f.random_walk ? &*f.random_walk : nullptr;
      const RestSpectrum& spec = (*st.rest_spectrum)[ai];
      rest[ai] = rest_noise_estimate(spec, whittle_start(spec, gm_sd, gm_tau, rw));
    }
  }
  std::vector<double> values, variances;
  Vec3 rss = Vec3::Zero(), lag1 = Vec3::Zero();
  for (const auto& iv : st.intervals) rss += iv.rss_mps2sq, lag1 += iv.lag1_mps2sq;
  std::vector<std::string> beside, rho_axes;
  for (int i = 0; i < 3; ++i) {
    const auto ai = static_cast<std::size_t>(i);
    const bool coloured = rest[ai] && (rest[ai]->fit.terms.gauss_markov || rest[ai]->fit.terms.random_walk);
    std::optional<NoiseBeside> c;
    if (coloured && !st.whitened()) c = noise_beside_coloured(st, i, *rest[ai]);
    e.names.push_back(std::string("N_") + detail::kAxis[i]);
    if (c) {
      const double N = std::sqrt(c->s2 / st.sample_rate_hz);
      values.push_back(N);
      variances.push_back(c->var_s2 / (4.0 * c->s2 * st.sample_rate_hz));  // dN/d(s²) = 1/(2 N f_s)
      beside.push_back(std::string("N_") + detail::kAxis[i] + " (rest weight " +
                       model::num(c->rest_weight, 3) + ")");
      continue;
    }
    const double s2 = rss[i] / dof;
    const double N = std::sqrt(s2 / st.sample_rate_hz);
    values.push_back(N);
    variances.push_back(N * N / (2.0 * dof));
    if (!st.whitened() && rss[i] > 0.0 && std::abs(lag1[i] / rss[i]) > 4.0 / std::sqrt(dof))
      rho_axes.push_back(std::string(detail::kAxis[i]) + " " + model::num(lag1[i] / rss[i], 3));
  }
  std::vector<std::string> undetermined;
  std::string why;
  std::vector<Eigen::MatrixXd> blocks;  // one per axis over its (B, K) present
  if (!st.rest_spectrum) {
    why = st.rest_s > 0.0 ? "the initial rest (" + detail::fmt(st.rest_s) + " s) is shorter than " +
                                detail::fmt(st.options.min_rest_s) + " s"
                          : "no initial rest (the first static interval starts after " +
                                detail::fmt(st.options.rest_start_s) + " s)";
    for (const char* p : {"B_", "tau_", "K_"})
      for (const char* a : detail::kAxis) undetermined.push_back(std::string(p) + a);
  } else {
    std::vector<std::string> reasons;
    for (int i = 0; i < 3; ++i) {
      const RestNoiseEstimate& r = *rest[static_cast<std::size_t>(i)];
      if (r.fit.terms.gauss_markov) {
        e.names.push_back(std::string("B_") + detail::kAxis[i]);
        values.push_back(std::sqrt(r.fit.params.gm_var_mps2sq));
        e.names.push_back(std::string("tau_") + detail::kAxis[i]);
        values.push_back(r.fit.params.gm_tau_s);
      } else {
        undetermined.push_back(std::string("B_") + detail::kAxis[i]);
        undetermined.push_back(std::string("tau_") + detail::kAxis[i]);
        reasons.push_back(std::string("B_") + detail::kAxis[i] + " and tau_" + detail::kAxis[i] + ": " +
                          r.why_no_gauss_markov);
      }
      if (r.fit.terms.random_walk) {
        e.names.push_back(std::string("K_") + detail::kAxis[i]);
        values.push_back(std::sqrt(r.fit.params.rw_var_mps3sq_per_hz));
      } else {
        undetermined.push_back(std::string("K_") + detail::kAxis[i]);
        reasons.push_back(std::string("K_") + detail::kAxis[i] + ": " + r.why_no_random_walk);
      }
      if (r.covariance.size() > 0) blocks.push_back(r.covariance);
    }
    why = detail::join(reasons);
    if (!undetermined.empty())
      why = "the spectrum of the " + detail::fmt(st.rest_s) + " s initial rest does not show them (" + why +
            ")";
  }
  e.values = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  const auto n = static_cast<Eigen::Index>(values.size());
  e.covariance = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index k = 0; k < 3; ++k) e.covariance(k, k) = variances[static_cast<std::size_t>(k)];
  Eigen::Index at = 3;
  for (const auto& b : blocks) e.covariance.block(at, at, b.rows(), b.cols()) = b, at += b.rows();
  e.dof = static_cast<int>(dof);
  e.observability.ok = true;
  e.observability.undetermined = undetermined;
  e.observability.reason = why;
  const std::string whitening = st.whitened()
                                    ? ", whitened for the anti-alias filter (Butterworth order " +
                                          std::to_string(st.options.antialias.order) + ", " +
                                          detail::fmt(st.options.antialias.bandwidth_hz) + " Hz at " +
                                          detail::fmt(st.options.antialias.physics_rate_hz) + " Hz; AR(" +
                                          std::to_string(st.whitening_order) + ") innovations)"
                                    : "";
  e.notes.push_back(std::string("N from the residuals about a ") + (st.whitened() ? "GLS " : "") +
                    "line per static interval" + whitening + ", pooled over " +
                    std::to_string(st.intervals.size()) + " intervals (" + detail::fmt(dof) +
                    " degrees of freedom); units m/s^2/rtHz");
  if (!beside.empty())
    e.notes.push_back(
        "N beside bias instability or random walk: " + detail::join(beside) +
        " from the initial rest's white level (Whittle) and the other intervals' residuals less "
        "the fitted terms' expected share");
  if (!rho_axes.empty())
    e.notes.push_back("the samples are correlated (lag-1 autocorrelation of the residuals " +
                      detail::join(rho_axes) + ", beyond 4/sqrt(D) = " + model::num(4.0 / std::sqrt(dof), 3) +
                      "): N is the density of the per-sample variance; give the anti-alias filter "
                      "(calibrate --antialias ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ) to whiten it");
  if (st.rest_spectrum)
    e.notes.push_back(
        "B and K by spectral (Whittle) maximum likelihood on " + std::to_string((*st.rest_spectrum)[0].m) +
        " first differences of the " + detail::fmt(st.rest_s) +
        " s initial rest, with a random walk the final fit by the exact Gaussian likelihood (Kalman "
        "filter); covariance from the Fisher information");
  if (!undetermined.empty()) e.notes.push_back("not determined: " + detail::join(undetermined) + ": " + why);
  return e;
}

}  // namespace accelbench::calib
