#pragma once
// The single-trial calibration path shared by `calibrate` and the Monte Carlo:
//
//   readings ─► calib::detect_static ─► intervals ─► calib::associate (with nominal windows)
//            ─► per method: CalibInput ─► calib::estimate(method, input) ─► Estimate | failure
//
// Known-pose methods get the associated intervals with their nominal up_B; orientation_free
// gets every detected interval without directions (the poses are unknown to it). A failing
// method (unsupported input, unobservable, failed solve) is recorded with its reason and never
// stops the others; a detector failure fails every method with the detector's reason.
// No I/O, no global state: safe to call from several threads at once.
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

struct PipelineConfig {
  /// Method names (calib::method_names(), "external:NAME"), or {"all"}: every built-in method
  /// the input supports (calib::supports), in calib::method_names() order.
  std::vector<std::string> methods = {"known_pose", "orientation_free"};
  calib::DetectorConfig detector;
  double gravity_mps2 = units::kStandardGravity_mps2;
  double pose_sd_rad = 0.0;           ///< pose_refine prior (scenario's positioning error)
  bool noise_from_residuals = false;  ///< for tables without sd and n
  int two_point_axis = -1;
  /// Runs "external:NAME" methods (the study supplies it); unset: such methods fail with a reason.
  std::function<calib::Estimate(const std::string& method, const calib::CalibInput& input,
                                const model::Readings* readings)>
      external;
};

/// PipelineConfig from a scenario (its methods, detector, gravity and positioning error).
PipelineConfig pipeline_config(const Scenario& scenario);

struct MethodOutcome {
  std::string method;
  std::optional<calib::Estimate> estimate;  ///< set on success
  std::string failure;                      ///< the reason, when estimate is empty
  bool ok() const { return estimate.has_value(); }
};

struct PipelineResult {
  std::vector<calib::StaticInterval> intervals;
  calib::Association association;       ///< empty without nominal windows
  std::string detect_failure;           ///< non-empty when detection failed
  std::vector<MethodOutcome> outcomes;  ///< one per method run, in order
  /// The outcome of a method, or nullptr.
  const MethodOutcome* find(const std::string& method) const;
};

/// Readings (+ optional nominal windows; nullptr or empty: poses unknown).
PipelineResult run_pipeline(const model::Readings& readings, const std::vector<calib::NominalWindow>* windows,
                            const PipelineConfig& config);

/// A table of interval means (no time series, no detection).
PipelineResult run_pipeline_table(const std::vector<calib::PoseObservation>& poses,
                                  const PipelineConfig& config);

}  // namespace accelbench::study
