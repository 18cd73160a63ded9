#pragma once
// The clock of a recording: statistics of its timestamps, whether they come from a clean sampling
// clock, and re-timing to a uniform grid.
//
// Statistics of the steps d_k = t_k − t_(k−1) (clock_stats):
//   stamps, span_s (last − first), mean_rate_hz = (stamps − 1) / span,
//   median_step_s (of the increasing steps) and median_rate_hz = 1 / median step,
//   jitter_s = 1.4826 · median |d − median step| (a robust sd of the steps),
//   gaps: steps > kGapSteps · median step (at least one sample missing), their count and the
//         longest step (longest_gap_s; 0 without gaps),
//   burst_fraction: share of the steps shorter than kBurstFraction · the mean step (samples that
//         arrived together: host timestamps delivered in batches),
//   duplicates (d = 0) and backwards (d < 0): non-increasing stamps.
//
// A clean sampling clock (warnings() empty) has no duplicate or backward stamp, is not bursty,
// has gaps in at most kMaxGapShare of its steps none longer than kMaxGapSteps steps, and jitter
// at most kMaxJitterShare of its median step. Thresholds and why in docs/formats.md.
//
// The recording's sample rate (sample_rate_hz()): the median step's rate, which ignores dropped
// samples and outliers; for bursty stamps the mean rate, since there the median step is the
// spacing inside a burst (e.g. 2 ms for a 100 Hz sensor delivered in batches).
#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace accelbench::study {

inline constexpr double kGapSteps = 1.5;         ///< a gap: step > 1.5 median steps
inline constexpr double kBurstFraction = 0.25;   ///< a burst step: < 1/4 of the mean step
inline constexpr double kBurstyShare = 0.25;     ///< bursty: at least 25 % burst steps
inline constexpr double kMaxGapShare = 0.01;     ///< clean: gaps in at most 1 % of the steps...
inline constexpr double kMaxGapSteps = 10.0;     ///< ...none longer than 10 median steps
inline constexpr double kMaxJitterShare = 0.10;  ///< clean: jitter at most 10 % of the median step

struct ClockStats {
  std::size_t stamps = 0;
  double span_s = 0.0;
  double mean_rate_hz = 0.0;    ///< 0 for fewer than 2 stamps or no span
  double median_step_s = 0.0;   ///< 0 without increasing steps
  double median_rate_hz = 0.0;  ///< 1 / median_step_s (0 without increasing steps)
  double jitter_s = 0.0;
  std::size_t gaps = 0;
  double longest_gap_s = 0.0;
  double burst_fraction = 0.0;
  std::size_t duplicates = 0;
  std::size_t backwards = 0;

  bool bursty() const { return burst_fraction >= kBurstyShare; }
  /// The rate a recording is taken to have: mean rate when bursty, else the median step's.
  double sample_rate_hz() const { return bursty() ? mean_rate_hz : median_rate_hz; }
  /// Why these stamps are not a clean sampling clock, one sentence each; empty when clean.
  std::vector<std::string> warnings() const;
};

ClockStats clock_stats(const std::vector<std::int64_t>& t_ns);

/// One line for a command to print: "N stamps over S s: mean rate ..., median step ..., ...".
std::string clock_summary(const ClockStats& stats);
/// {"stamps", "span_s", "mean_rate_hz", "median_step_s", "median_rate_hz", "jitter_s", "gaps",
///  "longest_gap_s", "burst_fraction", "duplicates", "backwards", "clean", "warnings"}.
nlohmann::json clock_json(const ClockStats& stats);

/// Stamps replaced by t_0 + round(k · 10⁹ / rate_hz) ns (the first stamp kept as the origin, so
/// a schedule or truth on the file's time axis still lines up). Error when rate_hz is not in
/// (0, 1e9] or the last stamp would not fit in 64 bits.
void retime_uniform(std::vector<std::int64_t>& t_ns, double rate_hz);

/// Median sample rate of a time series from its timestamps (0 for fewer than 2 samples or no
/// increasing step): clock_stats(t_ns).median_rate_hz.
double median_rate_hz(const std::vector<std::int64_t>& t_ns);

}  // namespace accelbench::study
