#include "accelbench/calib/intervals.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "accelbench/calib/stats.hpp"

namespace accelbench::calib {
namespace {

std::string fmt_vec(const Vec3& v) {
  std::ostringstream os;
  os.precision(4);
  os << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return os.str();
}

double nominal_rate_hz(const model::Readings& r) {
  if (r.sample_rate_hz > 0.0 && std::isfinite(r.sample_rate_hz)) return r.sample_rate_hz;
  if (r.t_ns.size() >= 2 && r.t_ns.back() > r.t_ns.front())
    return 1e9 * static_cast<double>(r.t_ns.size() - 1) / static_cast<double>(r.t_ns.back() - r.t_ns.front());
  throw Error("detect_static: readings have no sample_rate_hz and no usable timestamps");
}

double median_of(std::vector<double>& v) { return stats::kth_smallest(v, v.size() / 2); }

/// The χ² quantiles the detector needs for one window length; the quantile functions bisect,
/// so they are computed once per thread for the last (dof, false_alarm) asked for.
struct ChiSquareConstants {
  double dof = -1.0, false_alarm = -1.0;
  double q05 = 0.0, q50 = 0.0, threshold = 0.0;  // χ²(dof) at 0.05 and 0.5; χ²(3 dof) at 1 − false_alarm
};

const ChiSquareConstants& chi_square_constants(double dof, double false_alarm) {
  thread_local ChiSquareConstants c;
  if (c.dof != dof || c.false_alarm != false_alarm) {
    c.q05 = stats::chi2_quantile(0.05, dof);
    c.q50 = stats::chi2_quantile(0.5, dof);
    c.threshold = stats::chi2_quantile(1.0 - false_alarm, 3.0 * dof);
    c.dof = dof;
    c.false_alarm = false_alarm;
  }
  return c;
}

double quantile_of(std::vector<double>& v, double q) {
  return stats::kth_smallest(v, static_cast<std::size_t>(std::floor(q * static_cast<double>(v.size() - 1))));
}

/// Smallest non-zero change of axis i over the first n packed samples (∞ if none).
double quantization_step(const double* y, std::size_t n, int i) {
  double q = std::numeric_limits<double>::infinity();
  for (std::size_t j = 1; j < n; ++j) {
    const double d =
        std::abs(y[3 * j + static_cast<std::size_t>(i)] - y[3 * (j - 1) + static_cast<std::size_t>(i)]);
    if (d > 0.0) q = std::min(q, d);
  }
  return q;
}

/// Cuts the ends of a run [*begin, *end) of static windows where the mean has begun to move.
/// The variance test is blind to a slow onset: a window passes while its last few samples are
/// already several σ off, so the union of static windows reaches into the move, and samples far
/// below σ still bias a mean of hundreds. At each end the tail of m samples is compared with the
/// mean of the run's central half (n_c samples, disjoint from the tail, its own noise σ²/n_c):
/// T_m = m Σ_i (d̄_i/σ_i)² / (1 + m/n_c) ~ χ²(3) while still. Its maximum over
/// m is the likeliest change point; when that maximum exceeds the χ²(3) quantile at 1 − 10⁻⁶ the
/// end moves in by that m, and the test repeats on what is left (a few rounds), never cutting
/// more than min(w, length/4) in all. It runs before trim_s, on the union's raw ends, where the
/// onset is strong enough to be seen; the trim then adds its margin.
void refine_edges(const double* y, const Vec3& sigma2, std::size_t w, std::size_t* begin, std::size_t* end) {
  const std::size_t len = *end - *begin;
  if (len < 8) return;
  constexpr double kCritical = 30.66;  // χ²(3) at 1 − 10⁻⁶: a still tail is almost never cut
  constexpr int kRounds = 4;
  const std::size_t reach = std::min(w, len / 4);
  const auto sample = [&](std::size_t j) { return Vec3(y[3 * j], y[3 * j + 1], y[3 * j + 2]); };
  Vec3 mu = Vec3::Zero();
  for (std::size_t j = *begin + len / 4; j < *end - len / 4; ++j) mu += sample(j);
  const double n_centre = static_cast<double>(len - 2 * (len / 4));
  mu /= n_centre;
  const Vec3 inv_var = sigma2.cwiseInverse();
  // Total cut at one end; sample_at(k) is the k-th sample inwards from that end.
  const auto cut_from = [&](auto sample_at) {
    std::size_t cut = 0;
    for (int round = 0; round < kRounds && cut < reach; ++round) {
      Vec3 sum = Vec3::Zero();
      double best = 0.0;
      std::size_t best_m = 0;
      for (std::size_t m = 1; cut + m <= reach; ++m) {
        sum += sample_at(cut + m - 1) - mu;
        // var(Σ d) = σ² (m + m²/n_c): the tail's noise and the centre's, m times over.
        const double md = static_cast<double>(m);
        const double t = sum.cwiseAbs2().cwiseProduct(inv_var).sum() / (md + md * md / n_centre);
        if (t > best) {
          best = t;
          best_m = m;
        }
      }
      if (!(best > kCritical)) break;
      cut += best_m;
    }
    return cut;
  };
  const std::size_t cut_end = cut_from([&](std::size_t k) { return sample(*end - 1 - k); });
  const std::size_t cut_begin = cut_from([&](std::size_t k) { return sample(*begin + k); });
  *end -= cut_end;
  *begin += cut_begin;
}

/// The per-axis variance of every window of w samples, k = 0 .. nw − 1, by sliding sums in
/// double re-referenced every block of kBlock windows: within a block the data are centred on the
/// block's first sample, so in a static stretch the sums stay at the noise level and the
/// cancellation in S2 − S1²/w stays far below any noise floor; each block starts from an exact
/// sum. The floor (scale, quantization) covers noise-free records. for_each(f) calls f(k, var)
/// in order of k with var[i] of axis i; the same k always gets the same bits (the blocks are
/// fixed), so a second pass repeats the first without storing 3 doubles a window.
class WindowVariances {
 public:
  WindowVariances(const double* y, std::size_t w, std::size_t nw) : y_(y), w_(w), nw_(nw) {}

  template <class F>
  void for_each(F&& f) const {
    const double* y = y_;
    const std::size_t w = w_;
    const double wd = static_cast<double>(w), inv_w = 1.0 / wd, inv_w1 = 1.0 / (wd - 1.0);
    for (std::size_t k0 = 0; k0 < nw_; k0 += kBlock) {
      double c[3], s1[3] = {0.0, 0.0, 0.0}, s2[3] = {0.0, 0.0, 0.0};
      for (int i = 0; i < 3; ++i) c[i] = y[3 * k0 + i];
      for (std::size_t j = k0; j < k0 + w; ++j)
        for (int i = 0; i < 3; ++i) {
          const double d = y[3 * j + i] - c[i];
          s1[i] += d;
          s2[i] += d * d;
        }
      const std::size_t k1 = std::min(nw_, k0 + kBlock);
      for (std::size_t k = k0; k < k1; ++k) {
        double var[3];
        for (int i = 0; i < 3; ++i) {
          if (k > k0) {
            const double din = y[3 * (k + w - 1) + i] - c[i], dout = y[3 * (k - 1) + i] - c[i];
            s1[i] += din - dout;
            s2[i] += din * din - dout * dout;
          }
          var[i] = std::max(0.0, (s2[i] - s1[i] * s1[i] * inv_w) * inv_w1);
        }
        f(k, static_cast<const double*>(var));
      }
    }
  }

 private:
  static constexpr std::size_t kBlock = 64;
  const double* y_;
  std::size_t w_, nw_;
};

/// The sub-sampled window variances and what the noise-floor iteration needs of them.
struct FloorInput {
  const std::array<std::vector<double>, 3>& var;            // per axis, every stride-th window
  const std::vector<std::uint8_t>& gap;                     // window spans a timestamp gap
  const std::array<std::vector<std::uint8_t>, 3>& clipped;  // per axis (empty: never clipped)
  double dof;                                               // w − 1
  double threshold;                                         // on the statistic S
  double q05_corr, q50_corr;                                // dof / χ²(dof) quantile at 0.05, 0.5
};

/// Per-axis noise variance: χ²-corrected 5 % quantile as the first guess, then the median of
/// the windows classified static (corrected by the χ² median), iterated to a fixed point; never
/// below floor2. *below_watch is set when an estimate before flooring falls below watch (the
/// caller's bound on where a different floor could have changed the result).
Vec3 noise_floor(const FloorInput& in, const Vec3& floor2, const Vec3& watch, bool* below_watch) {
  const std::size_t ns = in.gap.size();
  const auto floored = [&](int i, double raw) {
    if (raw < watch(i)) *below_watch = true;
    return std::max(floor2(i), raw);
  };
  *below_watch = false;
  std::vector<double> v;
  // v = axis i's variances of the windows where keep(q), in order; written without a branch on
  // the data (each window is written, and counted when kept), which on fresh noise is a coin flip.
  const auto gather = [&](int i, auto keep) {
    v.resize(ns);
    std::size_t m = 0;
    const double* var = in.var[i].data();
    const std::uint8_t* clipped = in.clipped[i].empty() ? nullptr : in.clipped[i].data();
    for (std::size_t q = 0; q < ns; ++q) {
      v[m] = var[q];
      m += keep(q) && !(clipped && clipped[q]) ? 1 : 0;
    }
    v.resize(m);
  };
  Vec3 sigma2;
  for (int i = 0; i < 3; ++i) {
    gather(i, [](std::size_t) { return true; });
    sigma2(i) = floored(i, quantile_of(v, 0.05) * in.q05_corr);
  }
  std::vector<std::uint8_t> is_static(ns, 0);
  for (int iter = 0; iter < 12; ++iter) {
    const Vec3 inv = sigma2.cwiseInverse() * in.dof;
    std::size_t count = 0;
    for (std::size_t q = 0; q < ns; ++q) {
      const double st = in.var[0][q] * inv(0) + in.var[1][q] * inv(1) + in.var[2][q] * inv(2);
      is_static[q] = !in.gap[q] && st < in.threshold;
      count += is_static[q];
    }
    if (count == 0) break;
    Vec3 next = sigma2;
    for (int i = 0; i < 3; ++i) {
      gather(i, [&](std::size_t q) { return is_static[q] != 0; });
      if (!v.empty()) next(i) = floored(i, median_of(v) * in.q50_corr);
    }
    const bool settled = ((next - sigma2).array().abs() <= 1e-3 * sigma2.array()).all();
    sigma2 = next;
    if (settled) break;
  }
  return sigma2;
}

}  // namespace

StaticInterval summarize(const model::Readings& readings, std::size_t begin, std::size_t end) {
  if (begin >= end || end > readings.size()) {
    std::ostringstream os;
    os << "summarize: span [" << begin << ", " << end << ") is empty or beyond the " << readings.size()
       << " samples";
    throw Error(os.str());
  }
  StaticInterval s;
  s.begin = begin;
  s.end = end;
  s.samples = end - begin;
  if (readings.t_ns.size() == readings.size()) {
    s.start_ns = readings.t_ns[begin];
    s.end_ns = readings.t_ns[end - 1];
  }
  Vec3 sum = Vec3::Zero();
  for (std::size_t j = begin; j < end; ++j) sum += readings.y_mps2[j];
  s.mean_mps2 = sum / static_cast<double>(s.samples);
  Vec3 ss = Vec3::Zero();
  for (std::size_t j = begin; j < end; ++j) ss += (readings.y_mps2[j] - s.mean_mps2).cwiseAbs2();
  s.sd_mps2 = (ss / static_cast<double>(s.samples)).cwiseSqrt();
  if (readings.temperature_c.size() == readings.size()) {
    double tsum = 0.0;
    for (std::size_t j = begin; j < end; ++j) tsum += readings.temperature_c[j];
    s.temperature_c = tsum / static_cast<double>(s.samples);
  }
  return s;
}

DetectionReport detect_static_report(const model::Readings& readings, const DetectorConfig& config) {
  auto bad = [](const std::string& key, double v, const std::string& want) {
    std::ostringstream os;
    os << "detect_static: " << key << " = " << v << ", expected " << want;
    throw Error(os.str());
  };
  if (!(config.window_s > 0.0)) bad("window_s", config.window_s, "> 0");
  if (!(config.min_interval_s >= 0.0)) bad("min_interval_s", config.min_interval_s, ">= 0");
  if (!(config.trim_s >= 0.0)) bad("trim_s", config.trim_s, ">= 0");
  if (!(config.threshold_factor >= 0.0))
    bad("threshold_factor", config.threshold_factor, ">= 0 (0 = automatic)");
  if (!(config.false_alarm > 0.0 && config.false_alarm < 0.5))
    bad("false_alarm", config.false_alarm, "in (0, 0.5)");

  const std::size_t n = readings.size();
  if (!readings.t_ns.empty() && readings.t_ns.size() != n) {
    std::ostringstream os;
    os << "detect_static: " << readings.t_ns.size() << " timestamps for " << n << " samples";
    throw Error(os.str());
  }
  if (n < 3) {
    std::ostringstream os;
    os << "detect_static: the record has " << n << " samples, shorter than one window (at least 3 samples)";
    throw Error(os.str());
  }
  const double fs = nominal_rate_hz(readings);
  const std::size_t w = std::max<std::size_t>(3, static_cast<std::size_t>(std::lround(config.window_s * fs)));
  if (n < w) {
    std::ostringstream os;
    os << "detect_static: the record has " << n << " samples, shorter than one window of " << w << " ("
       << config.window_s << " s at " << fs << " Hz)";
    throw Error(os.str());
  }
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "readings are packed x, y, z triples");
  const double* y = readings.y_mps2.front().data();  // y[3 j + i]: sample j, axis i
  // One pass for both the finiteness and the record's scale: |v| ≤ DBL_MAX is false for NaN and
  // ±∞, and four running maxima keep the loop free of a dependency chain and of early exits.
  double scale = 1e-3;
  {
    double top[4] = {0.0, 0.0, 0.0, 0.0};
    bool finite[4] = {true, true, true, true};
    const auto see = [&](int a, double x) {
      const double v = std::abs(x);
      finite[a] &= v <= std::numeric_limits<double>::max();
      top[a] = v > top[a] ? v : top[a];
    };
    const std::size_t m = 3 * n;
    std::size_t j = 0;
    for (; j + 4 <= m; j += 4)
      for (int a = 0; a < 4; ++a) see(a, y[j + a]);
    for (; j < m; ++j) see(0, y[j]);
    for (int a = 0; a < 4; ++a) scale = std::max(scale, top[a]);
    if (!(finite[0] && finite[1] && finite[2] && finite[3]))
      for (std::size_t j = 0; j < n; ++j)
        if (!readings.y_mps2[j].allFinite()) {
          std::ostringstream os;
          os << "detect_static: sample " << j << " is not finite " << fmt_vec(readings.y_mps2[j]);
          throw Error(os.str());
        }
  }
  // Dead axis: constant over the whole record.
  for (int i = 0; i < 3; ++i) {
    const Eigen::Map<const Eigen::ArrayXd, 0, Eigen::InnerStride<3>> axis(y + i,
                                                                          static_cast<Eigen::Index>(n));
    if (!(axis != axis[0]).any() && !config.allow_constant_axis) {
      std::ostringstream os;
      os << "detect_static: axis " << i << " reads the constant " << y[i] << " m/s^2 over all " << n
         << " samples (a dead axis): static intervals cannot be told from motion";
      throw Error(os.str());
    }
  }
  // The noise floor is bounded from below by the record's scale (1e-7 of it) and by each axis's
  // quantization step q (smallest non-zero change, q²/12): noise-free records. The exact q takes
  // a pass over the record; the smallest change among the first samples bounds it from above, and
  // when the floor estimate stays above that bound q cannot matter (see noise_floor).
  const auto floor_with = [&](const Vec3& q) {
    Vec3 f;
    for (int i = 0; i < 3; ++i)
      f(i) = std::max(std::pow(1e-7 * scale, 2), std::isfinite(q(i)) ? q(i) * q(i) / 12.0 : 0.0);
    return f;
  };
  Vec3 q_upper;
  for (int i = 0; i < 3; ++i) q_upper(i) = quantization_step(y, std::min<std::size_t>(n, 257), i);

  // Window variances (WindowVariances): computed once and kept for the classification up to
  // config.max_stored_windows (a study's trials reuse the thread's buffer); a longer record
  // computes them again, block by block, for the second pass.
  const std::size_t nw = n - w + 1;
  const WindowVariances variances(y, w, nw);
  thread_local std::vector<double> stored;
  if (nw <= config.max_stored_windows) stored.resize(3 * nw);
  // The kept variances (null: computed again); the thread-local looked up once, not per window.
  double* const store = nw <= config.max_stored_windows ? stored.data() : nullptr;

  // A window spanning a timestamp gap is never static. The largest sample step bounds every
  // window's span, so a record without gaps (the common case) skips the per-window test.
  const bool timed = readings.t_ns.size() == n;
  double dt_max_ns = 0.0;
  if (timed) {
    std::int64_t step = 0;
    for (std::size_t j = 1; j < n; ++j) step = std::max(step, readings.t_ns[j] - readings.t_ns[j - 1]);
    dt_max_ns = static_cast<double>(step);
  }
  const double max_span_ns = 1.5 * static_cast<double>(w - 1) * 1e9 / fs + 1e9 / fs;
  const bool gap_test = timed && static_cast<double>(w - 1) * dt_max_ns > max_span_ns;
  const auto gap = [&](std::size_t k) {
    return gap_test && static_cast<double>(readings.t_ns[k + w - 1] - readings.t_ns[k]) > max_span_ns;
  };

  // Noise floor: χ²-corrected 5 % quantile as the first guess, then the median of the windows
  // classified static (corrected by the χ² median), iterated to a fixed point. Overlapping
  // windows carry little new information, so the floor uses every (w/8)-th window. An axis
  // clipped at the range has no noise: its floor comes only from windows where it is not
  // clipped (a triad clipped in every pose would otherwise collapse the floor to zero and
  // find nothing static, hiding the real cause).
  const double dof1 = static_cast<double>(w - 1);
  const std::size_t stride = std::max<std::size_t>(1, w / 8);
  std::array<std::vector<double>, 3> sub;
  std::vector<std::uint8_t> sub_gap;
  for (int i = 0; i < 3; ++i) sub[i].reserve(nw / stride + 1);
  sub_gap.reserve(nw / stride + 1);
  std::size_t next_sub = 0;  // the next multiple of stride (a division per window costs more than the window)
  variances.for_each([&](std::size_t k, const double var[3]) {
    if (store) {  // element by element: a 16-byte copy of var would wait on its 8-byte stores
      store[3 * k] = var[0];
      store[3 * k + 1] = var[1];
      store[3 * k + 2] = var[2];
    }
    if (k != next_sub) return;
    next_sub += stride;
    for (int i = 0; i < 3; ++i) sub[i].push_back(var[i]);
    sub_gap.push_back(gap(k));
  });
  const std::size_t ns = sub_gap.size();
  // clipped[i][s]: sub-window s holds a sample clipped on axis i (empty: no axis ever clipped).
  std::array<std::vector<std::uint8_t>, 3> clipped;
  if (readings.saturated.size() == n && std::any_of(readings.saturated.begin(), readings.saturated.end(),
                                                    [](std::uint8_t f) { return f != 0; })) {
    for (int i = 0; i < 3; ++i) {
      std::vector<std::uint32_t> count(n + 1, 0);  // count[j]: clipped samples of axis i before j
      for (std::size_t j = 0; j < n; ++j) count[j + 1] = count[j] + ((readings.saturated[j] >> i) & 1u);
      clipped[i].resize(ns);
      for (std::size_t q = 0; q < ns; ++q) clipped[i][q] = count[q * stride + w] > count[q * stride];
      if (std::all_of(clipped[i].begin(), clipped[i].end(), [](std::uint8_t c) { return c != 0; }))
        clipped[i].clear();  // clipped everywhere: nothing better than its flat windows
    }
  }
  const ChiSquareConstants& quantiles = chi_square_constants(dof1, config.false_alarm);
  double thr = quantiles.threshold;
  if (config.threshold_factor > 0.0) thr = config.threshold_factor * 3.0 * dof1;
  const FloorInput floor_in{sub, sub_gap, clipped, dof1, thr, dof1 / quantiles.q05, dof1 / quantiles.q50};
  // With an upper bound of each floor (q_upper): exact unless some estimate went below it.
  const Vec3 floor_upper = floor_with(q_upper);
  bool below_upper = false;
  Vec3 sigma2 = noise_floor(floor_in, floor_with(Vec3::Constant(0.0)), floor_upper, &below_upper);
  if (below_upper) {
    Vec3 q;
    for (int i = 0; i < 3; ++i) q(i) = quantization_step(y, n, i);
    sigma2 = noise_floor(floor_in, floor_with(q), floor_upper, &below_upper);
  }
  DetectionReport report;
  report.noise_sd_mps2 = sigma2.cwiseSqrt();
  report.threshold = thr;
  report.window_samples = w;

  // Static windows → their union, as runs of static samples [run_begin, run_end) → cut at
  // timestamp gaps (the sensor may have moved while nothing was recorded) → trimmed, long
  // enough intervals.
  const std::size_t trim = static_cast<std::size_t>(std::lround(config.trim_s * fs));
  const std::size_t min_len =
      std::max<std::size_t>(2, static_cast<std::size_t>(std::lround(config.min_interval_s * fs)));
  const double split_ns = 0.5e9 * config.window_s;
  const bool may_split = timed && dt_max_ns > split_ns;
  std::size_t longest = 0;
  auto keep = [&](std::size_t begin, std::size_t end) {
    if (config.edge_test) refine_edges(y, sigma2, w, &begin, &end);
    const std::size_t a = begin + trim;
    const std::size_t b = end >= trim ? end - trim : 0;
    if (b > a) {
      longest = std::max(longest, b - a);
      if (b - a >= min_len) report.intervals.push_back(summarize(readings, a, b));
    }
  };
  auto close_run = [&](std::size_t begin, std::size_t end) {
    if (may_split)
      for (std::size_t j = begin + 1; j < end; ++j)
        if (static_cast<double>(readings.t_ns[j] - readings.t_ns[j - 1]) > split_ns) {
          keep(begin, j);
          begin = j;
        }
    keep(begin, end);
  };
  std::size_t n_static = 0, run_begin = 0, run_end = 0;  // run_end == 0: no run open
  const Vec3 inv = sigma2.cwiseInverse() * dof1;
  const auto classify = [&](std::size_t k, const double var[3]) {
    const double st = var[0] * inv(0) + var[1] * inv(1) + var[2] * inv(2);
    if (!(st < thr) || gap(k)) return;
    ++n_static;
    // Windows that share no sample do not join: every window across the boundary between them
    // is moving (a step in the readings, e.g. a knock or two poses with nothing between).
    if (run_end == 0 || k >= run_end) {
      if (run_end != 0) close_run(run_begin, run_end);
      run_begin = k;
    }
    run_end = k + w;
  };
  if (store)
    for (std::size_t k = 0; k < nw; ++k) classify(k, store + 3 * k);
  else
    variances.for_each(classify);
  if (run_end != 0) close_run(run_begin, run_end);
  report.static_fraction = static_cast<double>(n_static) / static_cast<double>(nw);

  // One static interval over (nearly) the whole record is either a sensor that never moved or
  // motion hidden in the noise. Two tests tell the latter: the quarters' means differ beyond
  // their noise, or the noise floor is so high that no change of orientation could have been
  // seen. A step Δ in mid-window raises the statistic by about (w/4) Σ Δ_i²/σ_i², so the
  // smallest visible step, along the quietest axis, is 2 σ_min √((thr − 3(w−1)) / w); turning a
  // triad moves its reading by at most twice the reading's magnitude (gravity).
  if (report.intervals.size() == 1 && report.intervals[0].samples * 10 >= n * 9 &&
      report.intervals[0].samples >= 8) {
    const StaticInterval& whole = report.intervals[0];
    double chi2 = 0.0;
    const std::size_t q = whole.samples / 4;
    for (std::size_t part = 0; part < 4; ++part) {
      const StaticInterval s = summarize(readings, whole.begin + part * q, whole.begin + (part + 1) * q);
      chi2 += static_cast<double>(q) *
              ((s.mean_mps2 - whole.mean_mps2).cwiseAbs2().array() / sigma2.array()).sum();
    }
    const double smallest_step = 2.0 * std::sqrt(sigma2.minCoeff()) *
                                 std::sqrt(std::max(0.0, thr - 3.0 * dof1) / static_cast<double>(w));
    const double largest_turn = 2.0 * whole.mean_mps2.norm();
    if (chi2 > stats::chi2_quantile(1.0 - 1e-9, 9.0)) {
      std::ostringstream os;
      os << "detect_static: no static interval can be found: at the estimated noise floor sd "
         << fmt_vec(report.noise_sd_mps2)
         << " m/s^2 the whole record looks static, yet its mean moves between "
         << "its quarters (chi2 = " << chi2 << " on 9 dof): the motion is hidden in the noise";
      throw Error(os.str());
    }
    if (smallest_step > largest_turn) {
      std::ostringstream os;
      os << "detect_static: no static interval can be found: the estimated noise floor sd "
         << fmt_vec(report.noise_sd_mps2) << " m/s^2 hides any change of the reading smaller than "
         << smallest_step << " m/s^2 in a " << config.window_s
         << " s window, and turning the sensor changes its reading of " << whole.mean_mps2.norm()
         << " m/s^2 by at most " << largest_turn
         << " m/s^2: the whole record looks static whether or not it moved (longer windows or less noise are "
            "needed)";
      throw Error(os.str());
    }
  }

  // Clipped samples bias a mean: an interval holding any is no observation of its pose.
  if (readings.saturated.size() == n && !report.intervals.empty()) {
    std::vector<StaticInterval> kept;
    unsigned axes = 0;
    for (const StaticInterval& iv : report.intervals) {
      unsigned flags = 0;
      for (std::size_t j = iv.begin; j < iv.end; ++j) flags |= readings.saturated[j];
      axes |= flags;
      if (flags == 0) kept.push_back(iv);
    }
    if (kept.empty()) {
      std::ostringstream os;
      os << "detect_static: all " << report.intervals.size()
         << " static intervals hold readings saturated at the sensor's range (clipped axes:";
      for (int i = 0; i < 3; ++i)
        if (axes & (1u << i)) os << ' ' << i;
      os << "): their means are not the sensor's response; a larger range is needed";
      throw Error(os.str());
    }
    report.intervals = std::move(kept);
  }

  if (report.intervals.empty()) {
    std::ostringstream os;
    os << "detect_static: no static interval found: " << n_static << " of " << nw << " windows (" << w
       << " samples) fall below the threshold at the estimated noise floor sd "
       << fmt_vec(report.noise_sd_mps2) << " m/s^2; the longest static run after trimming " << trim
       << " samples per end is " << longest
       << " samples, shorter than min_interval_s = " << config.min_interval_s << " s (" << min_len
       << " samples)";
    throw Error(os.str());
  }
  return report;
}

std::vector<StaticInterval> detect_static(const model::Readings& readings, const DetectorConfig& config) {
  return detect_static_report(readings, config).intervals;
}

}  // namespace accelbench::calib
