#include "accelbench/study/scale/paired.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "accelbench/calib/stats.hpp"

namespace accelbench::study {

namespace {
double mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return v.empty() ? 0.0 : s / static_cast<double>(v.size());
}
double sd(const std::vector<double>& v) {
  if (v.size() < 2) return 0.0;
  const double m = mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}
double correlation(const std::vector<double>& a, const std::vector<double>& b) {
  double same = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) same += (a[i] - b[i]) * (a[i] - b[i]);
  if (same == 0.0) return 1.0;  // identical errors (an unchanged build): paired by definition
  const double ma = mean(a), mb = mean(b);
  double sab = 0.0, saa = 0.0, sbb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sab += (a[i] - ma) * (b[i] - mb);
    saa += (a[i] - ma) * (a[i] - ma);
    sbb += (b[i] - mb) * (b[i] - mb);
  }
  return saa > 0.0 && sbb > 0.0 ? sab / std::sqrt(saa * sbb) : 0.0;
}
}  // namespace

PairedMethod compare_paired(const std::vector<std::string>& names,
                            const std::vector<std::vector<double>>& base,
                            const std::vector<std::vector<double>>& current) {
  PairedMethod m;
  if (names.size() != base.size() || names.size() != current.size())
    throw std::invalid_argument("compare_paired: as many names as rows");
  const std::size_t trials = base.empty() ? 0 : base[0].size();
  for (std::size_t p = 0; p < names.size(); ++p)
    if (base[p].size() != trials || current[p].size() != trials)
      throw std::invalid_argument("compare_paired: rows of different lengths");
  // A trial pairs when both studies have every compared parameter of it.
  std::vector<std::size_t> rows;  // parameters with a truth in some trial of both
  for (std::size_t p = 0; p < names.size(); ++p) {
    bool any = false;
    for (std::size_t t = 0; t < trials && !any; ++t)
      any = std::isfinite(base[p][t]) && std::isfinite(current[p][t]);
    if (any) rows.push_back(p);
  }
  std::vector<std::size_t> paired;
  for (std::size_t t = 0; t < trials; ++t) {
    bool ok = !rows.empty();
    for (std::size_t p : rows) ok = ok && std::isfinite(base[p][t]) && std::isfinite(current[p][t]);
    if (ok) paired.push_back(t);
  }
  m.n = paired.size();
  if (m.n == 0) return m;
  const double n = static_cast<double>(m.n);
  std::vector<double> u_mean(m.n, 0.0), corr;
  for (std::size_t p : rows) {
    std::vector<double> e0, e1, d;
    for (std::size_t t : paired) {
      e0.push_back(base[p][t]);
      e1.push_back(current[p][t]);
      d.push_back(current[p][t] - base[p][t]);
    }
    double mse0 = 0.0, mse1 = 0.0;
    for (std::size_t i = 0; i < m.n; ++i) {
      mse0 += e0[i] * e0[i];
      mse1 += e1[i] * e1[i];
    }
    mse0 /= n;
    mse1 /= n;
    PairedParameter pp;
    pp.name = names[p];
    pp.correlation = correlation(e0, e1);
    pp.bias_change = std::abs(mean(e1)) - std::abs(mean(e0));
    pp.se_bias_change = sd(d) / std::sqrt(n);
    if (mse0 > 0.0 && mse1 > 0.0) {  // zero errors (noise-free): no ratio to test
      std::vector<double> u(m.n);
      for (std::size_t i = 0; i < m.n; ++i) {
        u[i] = e1[i] * e1[i] / mse1 - e0[i] * e0[i] / mse0;
        u_mean[i] += u[i];
      }
      pp.log_mse_ratio = std::log(mse1 / mse0);
      pp.se_log_mse_ratio = sd(u) / std::sqrt(n);
      m.log_mse_ratio += pp.log_mse_ratio;
    }
    corr.push_back(pp.correlation);
    m.parameters.push_back(pp);
  }
  const double P = static_cast<double>(m.parameters.size());
  m.log_mse_ratio /= P;
  for (double& u : u_mean) u /= P;
  m.se_log_mse_ratio = sd(u_mean) / std::sqrt(n);
  std::sort(corr.begin(), corr.end());
  const std::size_t k = corr.size();
  m.median_correlation = k % 2 ? corr[k / 2] : 0.5 * (corr[k / 2 - 1] + corr[k / 2]);
  return m;
}

PairedThresholds paired_thresholds(double alpha, std::size_t methods, std::size_t parameters) {
  if (!(alpha > 0.0 && alpha < 1.0)) throw std::invalid_argument("paired_thresholds: alpha outside (0, 1)");
  PairedThresholds z;
  const double M = static_cast<double>(std::max<std::size_t>(methods, 1));
  // Per method: P one-sided RMSE tests, P two-sided |bias| tests (two tails), one failure test.
  const double k = 3.0 * static_cast<double>(parameters) + M;
  z.z_combined = calib::stats::normal_upper_quantile(0.5 * alpha / M);
  z.z_parameter = calib::stats::normal_upper_quantile(0.5 * alpha / k);
  return z;
}

bool paired_rmse_worse(double d, double se, double z, double min_change) {
  return d > z * se && std::exp(0.5 * d) - 1.0 > min_change;
}

bool paired_bias_worse(double db, double se, double z, double min_change, double rmse0) {
  return db > z * se && db > min_change * rmse0;
}

}  // namespace accelbench::study
