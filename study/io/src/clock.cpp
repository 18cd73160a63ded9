#include "accelbench/study/io/clock.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "accelbench/model/types.hpp"

namespace accelbench::study {
namespace {

// Steps as unsigned differences: the stamps' span may exceed the int64 range (-9e18 to 9e18).
std::uint64_t step_of(std::int64_t a, std::int64_t b) {
  return static_cast<std::uint64_t>(b) - static_cast<std::uint64_t>(a);
}

/// Median and median absolute deviation of the increasing steps, in a buffer of type T (uint32
/// when every step fits: half the memory of a 10-million-sample record's steps).
template <class T>
void median_and_mad(const std::vector<std::int64_t>& t, std::size_t increasing, double& median, double& mad) {
  std::vector<T> d;
  d.reserve(increasing);
  for (std::size_t i = 1; i < t.size(); ++i)
    if (t[i] > t[i - 1]) d.push_back(static_cast<T>(step_of(t[i - 1], t[i])));
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  const T m = *mid;
  median = static_cast<double>(m);
  for (T& x : d) x = x > m ? x - m : m - x;
  std::nth_element(d.begin(), mid, d.end());
  mad = static_cast<double>(*mid);
}

std::string percent(double share) { return fmt::format("{:.3g} %", 100.0 * share); }

}  // namespace

ClockStats clock_stats(const std::vector<std::int64_t>& t) {
  ClockStats s;
  s.stamps = t.size();
  if (t.size() < 2) return s;
  const std::size_t steps = t.size() - 1;
  std::size_t increasing = 0;
  std::uint64_t longest = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] > t[i - 1]) {
      ++increasing;
      longest = std::max(longest, step_of(t[i - 1], t[i]));
    } else if (t[i] == t[i - 1]) {
      ++s.duplicates;
    } else {
      ++s.backwards;
    }
  }
  const double span_ns = t.back() >= t.front() ? static_cast<double>(step_of(t.front(), t.back()))
                                               : -static_cast<double>(step_of(t.back(), t.front()));
  s.span_s = span_ns * 1e-9;
  if (span_ns > 0) s.mean_rate_hz = static_cast<double>(steps) / s.span_s;
  if (increasing == 0) return s;

  double median_ns = 0, mad_ns = 0;
  if (longest <= std::numeric_limits<std::uint32_t>::max())
    median_and_mad<std::uint32_t>(t, increasing, median_ns, mad_ns);
  else
    median_and_mad<std::uint64_t>(t, increasing, median_ns, mad_ns);
  s.median_step_s = median_ns * 1e-9;
  s.median_rate_hz = 1e9 / median_ns;
  s.jitter_s = 1.4826 * mad_ns * 1e-9;  // 1.4826 MAD: the sd of a normal distribution

  const double gap_ns = kGapSteps * median_ns;
  const double burst_ns = span_ns > 0 ? kBurstFraction * span_ns / static_cast<double>(steps) : 0.0;
  std::size_t bursts = 0;
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] <= t[i - 1]) {
      ++bursts;  // a repeated or backward stamp arrived with its predecessor
      continue;
    }
    const auto d = static_cast<double>(step_of(t[i - 1], t[i]));
    if (d > gap_ns) ++s.gaps;
    if (d < burst_ns) ++bursts;
  }
  if (s.gaps > 0) s.longest_gap_s = static_cast<double>(longest) * 1e-9;
  s.burst_fraction = static_cast<double>(bursts) / static_cast<double>(steps);
  return s;
}

std::vector<std::string> ClockStats::warnings() const {
  std::vector<std::string> w;
  if (stamps < 2) return w;
  if (duplicates > 0) w.push_back(fmt::format("{} duplicate stamp(s) (equal to the one before)", duplicates));
  if (backwards > 0) w.push_back(fmt::format("{} stamp(s) go back in time", backwards));
  if (bursty()) {
    w.push_back(fmt::format(
        "bursty stamps: {} of the steps are shorter than a quarter of the mean step (samples stamped in "
        "batches, e.g. by the host): the mean rate {:.6g} Hz is the sample rate, not the median step's "
        "{:.6g} Hz",
        percent(burst_fraction), mean_rate_hz, median_rate_hz));
    return w;  // gaps and jitter are what bursts look like: one warning says it
  }
  const double steps = static_cast<double>(stamps - 1);
  if (gaps > 0 &&
      (static_cast<double>(gaps) > kMaxGapShare * steps || longest_gap_s > kMaxGapSteps * median_step_s))
    w.push_back(fmt::format("{} gap(s) longer than {} median steps ({} of the steps), the longest {:.6g} s",
                            gaps, kGapSteps, percent(static_cast<double>(gaps) / steps), longest_gap_s));
  if (median_step_s > 0 && jitter_s > kMaxJitterShare * median_step_s)
    w.push_back(fmt::format("jitter {:.3g} ms is {} of the median step {:.6g} ms", jitter_s * 1e3,
                            percent(jitter_s / median_step_s), median_step_s * 1e3));
  return w;
}

std::string clock_summary(const ClockStats& s) {
  return fmt::format(
      "{} stamps over {:.6g} s: mean rate {:.6g} Hz, median step {:.6g} ms ({:.6g} Hz), jitter {:.3g} ms, "
      "{} gap(s) (longest {:.6g} s), burst steps {}, {} duplicate(s), {} backward",
      s.stamps, s.span_s, s.mean_rate_hz, s.median_step_s * 1e3, s.median_rate_hz, s.jitter_s * 1e3, s.gaps,
      s.longest_gap_s, percent(s.burst_fraction), s.duplicates, s.backwards);
}

nlohmann::json clock_json(const ClockStats& s) {
  const auto w = s.warnings();
  return {{"stamps", s.stamps},
          {"span_s", s.span_s},
          {"mean_rate_hz", s.mean_rate_hz},
          {"median_step_s", s.median_step_s},
          {"median_rate_hz", s.median_rate_hz},
          {"jitter_s", s.jitter_s},
          {"gaps", s.gaps},
          {"longest_gap_s", s.longest_gap_s},
          {"burst_fraction", s.burst_fraction},
          {"duplicates", s.duplicates},
          {"backwards", s.backwards},
          {"clean", w.empty()},
          {"warnings", w}};
}

void retime_uniform(std::vector<std::int64_t>& t, double rate_hz) {
  if (!(rate_hz > 0.0) || !(rate_hz <= 1e9))
    throw Error(fmt::format("rate {} Hz: expected a sample rate in (0, 1e9] Hz", rate_hz));
  if (t.empty()) return;
  const long double step_ns = 1e9L / static_cast<long double>(rate_hz);
  const long double last = static_cast<long double>(t.size() - 1) * step_ns + static_cast<long double>(t[0]);
  if (last > static_cast<long double>(std::numeric_limits<std::int64_t>::max()) - 1.0L)
    throw Error(
        fmt::format("rate {} Hz: {} samples from the first stamp {} ns run past the largest ns timestamp",
                    rate_hz, t.size(), t[0]));
  const std::int64_t t0 = t[0];
  for (std::size_t k = 0; k < t.size(); ++k)
    t[k] = t0 + static_cast<std::int64_t>(std::llround(static_cast<long double>(k) * step_ns));
}

double median_rate_hz(const std::vector<std::int64_t>& t_ns) { return clock_stats(t_ns).median_rate_hz; }

}  // namespace accelbench::study
