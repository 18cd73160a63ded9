#include "accelbench/calib/noise.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "common.hpp"

namespace accelbench::calib {

namespace {
const char* const kAxis[3] = {"x", "y", "z"};
}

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
  return out;
}

NoiseStatistics noise_statistics(const model::Readings& r, const std::vector<StaticInterval>& intervals,
                                 const NoiseOptions& options) {
  NoiseStatistics st;
  st.sample_rate_hz = r.sample_rate_hz;
  st.options = options;
  st.intervals.reserve(intervals.size());
  for (const auto& s : intervals) st.intervals.push_back(interval_residuals(r, s));
  if (!intervals.empty() && !r.t_ns.empty()) {
    const StaticInterval& first = intervals.front();
    const double start_s = static_cast<double>(first.start_ns - r.t_ns.front()) * 1e-9;
    if (start_s <= options.rest_start_s) {
      st.rest_s = static_cast<double>(first.end_ns - first.start_ns) * 1e-9;
      if (st.rest_s >= options.min_rest_s && first.samples >= 8 && r.sample_rate_hz > 0.0) {
        std::array<model::AllanCurve, 3> c;
        std::vector<double> y(first.samples);
        for (int i = 0; i < 3; ++i) {
          for (std::size_t j = 0; j < first.samples; ++j) y[j] = r.y_mps2[first.begin + j][i];
          c[static_cast<std::size_t>(i)] = model::allan_deviation(y, r.sample_rate_hz);
        }
        st.rest_allan = c;
      }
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

namespace {

/// rel_error of the curve's point nearest τ (in log τ).
double rel_error_near(const model::AllanCurve& c, double tau_s) {
  double best = std::numeric_limits<double>::infinity(), rel = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t k = 0; k < c.tau_s.size(); ++k) {
    const double d = std::abs(std::log(c.tau_s[k] / tau_s));
    if (d < best) best = d, rel = c.rel_error[k];
  }
  return rel;
}

}  // namespace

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
  std::vector<double> values, variances;
  Vec3 rss = Vec3::Zero();
  for (const auto& iv : st.intervals) rss += iv.rss_mps2sq;
  for (int i = 0; i < 3; ++i) {
    const double s2 = rss[i] / dof;
    const double N = std::sqrt(s2 / st.sample_rate_hz);
    e.names.push_back(std::string("N_") + kAxis[i]);
    values.push_back(N);
    variances.push_back(N * N / (2.0 * dof));
  }
  // B and K from the initial rest, where its Allan curve shows them.
  std::vector<std::string> undetermined;
  std::string why;
  if (!st.rest_allan) {
    why = st.rest_s > 0.0 ? "the initial rest (" + detail::fmt(st.rest_s) + " s) is shorter than " +
                                detail::fmt(st.options.min_rest_s) + " s"
                          : "no initial rest (the first static interval starts after " +
                                detail::fmt(st.options.rest_start_s) + " s)";
    for (const char* p : {"B_", "K_"})
      for (const char* a : kAxis) undetermined.push_back(std::string(p) + a);
  } else {
    std::vector<std::string> missing;
    for (int i = 0; i < 3; ++i) {
      const auto& c = (*st.rest_allan)[static_cast<std::size_t>(i)];
      const model::NoiseFit f = model::fit_noise(c, st.options.max_rel_error);
      if (f.gauss_markov_sd && f.gauss_markov_tau_s) {
        e.names.push_back(std::string("B_") + kAxis[i]);
        values.push_back(*f.gauss_markov_sd);
        const double rel = rel_error_near(c, model::kGaussMarkovPeakTau * *f.gauss_markov_tau_s);
        variances.push_back(std::pow(rel * *f.gauss_markov_sd, 2));
      } else {
        missing.push_back(std::string("B_") + kAxis[i]);
      }
      if (f.random_walk) {
        e.names.push_back(std::string("K_") + kAxis[i]);
        values.push_back(*f.random_walk);
        variances.push_back(std::pow(rel_error_near(c, 3.0) * *f.random_walk, 2));
      } else {
        missing.push_back(std::string("K_") + kAxis[i]);
      }
    }
    undetermined = missing;
    if (!missing.empty())
      why = "the Allan deviation of the " + detail::fmt(st.rest_s) +
            " s initial rest does not show them (a Gauss-Markov bump needs about 17 correlation times of "
            "rest, a random-walk slope about 9 tau of rest beyond the white-noise crossover)";
  }
  e.values = Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
  e.covariance =
      Eigen::VectorXd::Map(variances.data(), static_cast<Eigen::Index>(variances.size())).asDiagonal();
  e.dof = static_cast<int>(dof);
  e.observability.ok = true;
  e.observability.undetermined = undetermined;
  e.observability.reason = why;
  e.notes.push_back("N from the residuals about a line per static interval, pooled over " +
                    std::to_string(st.intervals.size()) + " intervals (" + detail::fmt(dof) +
                    " degrees of freedom); units m/s^2/rtHz");
  if (!undetermined.empty()) e.notes.push_back("not determined: " + detail::join(undetermined) + ": " + why);
  return e;
}

}  // namespace accelbench::calib
