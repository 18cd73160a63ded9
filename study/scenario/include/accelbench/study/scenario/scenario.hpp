#pragma once
// A scenario: everything one experiment needs, typed, validated and in SI.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/sim/rig.hpp"
#include "accelbench/sim/schedule.hpp"

namespace accelbench::study {

/// A per-trial draw of one scalar scenario parameter, already converted to SI.
struct ParamDraw {
  enum class Kind { fixed, normal, uniform };
  std::string key;                 ///< scenario key path it came from, e.g. "sensor.bias_mg[1]"
  Kind kind = Kind::fixed;
  double a = 0.0;                  ///< fixed: value; normal: mean; uniform: low (SI)
  double b = 0.0;                  ///< normal: sd; uniform: high (SI)
  /// Writes a drawn value (SI) into the sensor parameters.
  std::function<void(model::SensorParams&, double)> apply;
};

struct CalibrationConfig {
  std::vector<std::string> methods = {"known_pose", "orientation_free"};
  calib::DetectorConfig detector;
  /// External estimators: name -> command line with {readings} {schedule} {out} placeholders.
  std::vector<std::pair<std::string, std::string>> external;
  double external_timeout_s = 30.0;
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
  std::string source_file;         ///< where it was loaded from (for messages)
  std::uint64_t seed = 1;
  sim::RigConfig rig;              ///< includes gravity, lever arm, physics rate
  sim::ScheduleSpec schedule;
  model::SensorParams sensor;
  CalibrationConfig calibration;
  MonteCarloConfig montecarlo;
  nlohmann::json resolved;         ///< the scenario as loaded, all overrides applied (unit keys)
};

}  // namespace accelbench::study
