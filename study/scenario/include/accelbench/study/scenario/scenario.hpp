#pragma once
// A scenario: everything one experiment needs, typed, validated and in SI.
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/calib/noise_scaling.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/sim/rig.hpp"
#include "accelbench/sim/schedule.hpp"

namespace accelbench::study {

/// A per-trial draw of one scalar scenario parameter, already converted to SI.
struct ParamDraw {
  enum class Kind { fixed, normal, uniform };
  std::string key;  ///< scenario key path it came from, e.g. "sensor.bias_mg[1]"
  Kind kind = Kind::fixed;
  double a = 0.0;  ///< fixed: value; normal: mean; uniform: low (SI)
  double b = 0.0;  ///< normal: sd; uniform: high (SI)
  /// Writes a drawn value (SI) into the sensor parameters.
  std::function<void(model::SensorParams&, double)> apply;
};

/// An external estimator program (calibration.external[]), run as the method external:NAME.
struct ExternalEstimatorSpec {
  std::string name;
  /// Command line with {readings} {schedule} {out} … placeholders. Run by argv, never through a
  /// shell: split into words by split_command_words (sys/quote.hpp), each placeholder
  /// substituted inside its word.
  std::string command;
};

struct CalibrationConfig {
  std::vector<std::string> methods = {"known_pose", "orientation_free"};
  calib::DetectorConfig detector;
  std::vector<ExternalEstimatorSpec> external;
  double external_timeout_s = 30.0;
  /// known_pose_thermal: the reference temperature of its coefficients (unset: sensor.theta0_c)
  /// and whether it fits the quadratic terms.
  std::optional<double> theta0_c;
  bool thermal_quadratic = false;
  /// Studies: run the method "noise" beside the listed methods (its coefficients as estimands).
  bool estimate_noise = true;
  /// noise: fit the white noise's orientation and temperature coefficients (calibration.noise;
  /// read only when given, so a scenario without it resolves as before).
  calib::NoiseScalingTerms noise_terms;
  /// ieee1293_tumble: fit the scale asymmetry δK1 (dK1_j) too.
  bool tumble_asymmetry = false;
};

/// The most trials a study may have: montecarlo.trials and every --trials are held to it.
inline constexpr long long kMaxTrials = 100'000'000;

struct MonteCarloConfig {
  int trials = 200;
  std::vector<ParamDraw> draws;
};

struct Scenario {
  std::string name;
  std::string description;
  std::string source_file;  ///< where it was loaded from (for messages)
  std::uint64_t seed = 1;
  sim::RigConfig rig;  ///< includes gravity, lever arm, physics rate
  sim::ScheduleSpec schedule;
  model::SensorParams sensor;
  CalibrationConfig calibration;
  MonteCarloConfig montecarlo;
  nlohmann::json resolved;  ///< the scenario as loaded, all overrides applied (unit keys)
};

/// Whether the sensor's noise is more than white: bias instability, random walk, an anti-alias
/// filter or quantization. Then the whole-noise bounds (engine/crlb.hpp) differ from the white
/// ones, and a scenario without calibration.methods runs the GLS fits.
bool noise_is_coloured(const model::SensorParams& sensor);

}  // namespace accelbench::study
