#pragma once
// Static intervals found in readings alone (no truth, no schedule).
//
// Statistic: for every sliding window of w = round(window_s · f_s) samples, the per-axis sample
// variance s²_i. Under white noise of sd σ_i at rest, (w−1) s²_i / σ_i² ~ χ²(w−1), so
//     S = Σ_i (w−1) s²_i / σ_i²  ~  χ²(3(w−1))   (static window).
// The noise floor σ_i is estimated from the record itself: a low quantile of the window variances
// (corrected by the χ² quantile for a first guess), then the median over the windows classified
// static, iterated. A window is static when S is below the χ²(3(w−1)) quantile at 1 − false_alarm
// (times threshold_factor when set). Static samples are the union of static windows (windows
// that share no sample do not join); a run's ends are cut where its mean has begun to move
// (edge_test), then by trim_s (transition "artifact" samples), and it is kept when at least
// min_interval_s long. Windows spanning a timestamp gap longer than window_s are never static.
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "accelbench/model/readings.hpp"

namespace accelbench::calib {

struct StaticInterval {
  std::size_t begin = 0;      ///< first sample index (after edge trimming)
  std::size_t end = 0;        ///< one past the last sample index
  std::int64_t start_ns = 0;  ///< timestamp of the first sample
  std::int64_t end_ns = 0;    ///< timestamp of the last sample
  std::size_t samples = 0;    ///< end - begin
  Vec3 mean_mps2 = Vec3::Zero();
  Vec3 sd_mps2 = Vec3::Zero();  ///< population standard deviation per axis (as the source paper)
  /// Mean sensor temperature over the interval, °C (NaN when the readings carry none): the
  /// temperature estimators' Δθ of the interval.
  double temperature_c = std::numeric_limits<double>::quiet_NaN();
};

struct DetectorConfig {
  double window_s = 0.5;        ///< sliding window of the variance statistic
  double min_interval_s = 0.4;  ///< shorter candidate intervals are dropped
  /// Cut from both ends of each interval (transition artifacts), after the edge test. The onset
  /// of a smooth transition is invisible to any window statistic for a while (for a minimum-jerk
  /// move the deviation grows as t³, so the blind depth grows as σ^(2/7)); with the edge test,
  /// 0.25 s keeps the bias of the interval means below 5 % of their standard error up to 0.01 g
  /// noise with 1-2 s transitions (docs/calibration.md).
  double trim_s = 0.25;
  /// Threshold factor on the automatically estimated noise floor; the floor itself comes from
  /// the data (see detect_static), so no per-dataset constant is needed.
  double threshold_factor = 0.0;  ///< 0 = automatic
  double false_alarm = 1e-6;      ///< per-window probability that a static window is rejected
  /// Cut each run's ends where its mean has begun to move (a change-point test of the tail mean
  /// against the run's centre, before trim_s): the variance test alone lets a slow onset into
  /// the interval, biasing its mean by a fraction of its standard error.
  bool edge_test = true;
  /// An axis that never changes is a dead axis and an Error, unless this is set (noise-free
  /// simulations in which an axis sees no input, e.g. the rotation axis of a tumble).
  bool allow_constant_axis = false;
  /// Memory against time: the window variances (24 bytes a window) are kept between the noise
  /// floor's pass and the classification for records of up to this many windows (48 MB; hours
  /// at 100 Hz), and computed twice for longer ones. Both give the same bits.
  std::size_t max_stored_windows = std::size_t{1} << 21;
};

/// Diagnostics of one detection run, for reports and plots.
struct DetectionReport {
  std::vector<StaticInterval> intervals;
  Vec3 noise_sd_mps2 = Vec3::Zero();  ///< estimated per-sample noise floor per axis
  double threshold = 0.0;             ///< on the statistic S above
  std::size_t window_samples = 0;
  double static_fraction = 0.0;  ///< of windows classified static
};

/// Finds every static interval. Throws Error when none can be found, saying why (record shorter
/// than a window, a dead (constant) axis, non-finite readings, no run of static windows long
/// enough, noise so high that motion cannot be seen).
std::vector<StaticInterval> detect_static(const model::Readings& readings, const DetectorConfig& config);
/// The same with diagnostics.
DetectionReport detect_static_report(const model::Readings& readings, const DetectorConfig& config);

/// Mean and population sd of samples [begin, end) (two-pass, exact). Throws Error on an empty
/// or out-of-range span.
StaticInterval summarize(const model::Readings& readings, std::size_t begin, std::size_t end);

}  // namespace accelbench::calib
