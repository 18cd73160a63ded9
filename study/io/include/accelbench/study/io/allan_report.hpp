#pragma once
// `accelbench allan`'s files, from model/allan.hpp's curves and fits, one per axis (x, y, z).
//
//   allan.csv   tau_s,adev_x_mps2,adev_y_mps2,adev_z_mps2,rel_error
//               one row per τ of the grid the three axes share; Allan deviation in m/s²;
//               rel_error ≈ 1/√(2 (n/m − 1)), the same for every axis (axis x's is written)
//   allan.json  per term an array [x, y, z] in SI, null where the record does not show the term:
//                 noise_density (N, m/s²/√Hz), bias_instability (B, m/s²), random_walk (K, m/s³/√Hz),
//                 bias_floor_tau_s (s), gauss_markov_sd (m/s²), gauss_markov_tau_s (s);
//               "units" {term: unit}, "convention" (how N, B, K are read), and the record:
//               "samples", "sample_rate_hz", "duration_s" (first to last timestamp), "data" (its
//               path), "accelbench_version"; with the file's clock given (the command gives
//               it) "clock" (clock_json), "timing" (file, rate_option, bursty_retimed) and
//               "readings_unit" (also written whenever the readings are counts).
//   Readings in counts (--units counts): every m/s² above is counts instead (adev_x_counts,
//   noise_density in counts/sqrt(Hz), ...), and "units" says so.
#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/allan.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/study/io/readings.hpp"

namespace accelbench::study {

/// The Allan deviation of each axis and the noise terms read off it.
struct AllanAnalysis {
  std::array<model::AllanCurve, 3> curves;
  std::array<model::NoiseFit, 3> fits;
};
/// model::allan_deviation on the 2^(k/points_per_octave) grid, then model::fit_noise per axis.
AllanAnalysis analyse_allan(const model::Readings& readings, int points_per_octave);

/// The samples of a record's longest static interval (calib::detect_static, default detector;
/// Error when there is none), for noise terms free of the motion between poses.
struct StaticPart {
  model::Readings readings;  ///< rate, timestamps and readings of the interval only
  calib::StaticInterval interval;
};
StaticPart longest_static_part(const model::Readings& readings);

/// First to last timestamp, s (0 for fewer than two samples).
double record_duration_s(const model::Readings& readings);

std::string allan_csv(const AllanAnalysis& analysis, ReadingsUnit unit = ReadingsUnit::mps2);
/// readings: the record the analysis is of; data_path: its file, as given; clock: the file's
/// stamps (nullptr: not written).
nlohmann::json allan_json(const AllanAnalysis& analysis, const model::Readings& readings,
                          const std::string& data_path, ReadingsUnit unit = ReadingsUnit::mps2,
                          const ClockStats* clock = nullptr, Timing timing = Timing::file);

}  // namespace accelbench::study
