#pragma once
// The single-trial calibration path shared by `calibrate` and the Monte Carlo:
//
//   readings ─► calib::detect_static ─► intervals ─► calib::associate (with nominal windows)
//            ─► per method: CalibInput ─► calib::estimate(method, input) ─► Estimate | failure
//
// Known-pose methods (calib::needs_known_poses) get the associated intervals with their nominal
// up_B; the orientation-free family gets every detected interval without directions (the poses
// are unknown to it). With faces, the nominal poses are the six ±axis faces matched to the
// intervals by direction (calib::assign_faces: any order, repeats allowed; the closed forms
// two_point and planar_four get each face's repeats pooled, calib::merge_repeats). A failing
// method (unsupported input, unobservable, failed solve) is recorded with its reason and never
// stops the others; a detector failure fails every method with the detector's reason.
// No I/O, no global state: safe to call from several threads at once.
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/faces.hpp"
#include "accelbench/calib/noise.hpp"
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
  /// Nominal poses from the readings: the six ±axis faces (calib::assign_faces, far intervals
  /// left out and listed in PipelineResult::faces), instead of windows.
  bool faces = false;
  /// CalibInput's disturbed-pose handling and diagnostics (a Monte Carlo study turns the
  /// diagnostics off: they cost about as much as the fit and its trials need the estimate alone).
  calib::RobustLoss robust_loss = calib::RobustLoss::none;
  double robust_scale_sigma = 3.0;
  bool exclude_flagged = false;
  bool diagnostics = true;
  /// The commanded spins (spin_windows), for spin_lever_arm and spin_size_effect; the rate comes
  /// from the readings' gyro channel when it has one, else from these.
  std::vector<calib::SpinWindow> spins;
  /// known_pose_thermal: θ0 (unset: the mean interval temperature) and the quadratic terms.
  std::optional<double> theta0_c;
  bool thermal_quadratic = false;
  /// noise: the orientation and temperature terms of the white noise (noise_scaling.hpp).
  calib::NoiseScalingTerms noise_terms;
  /// noise: what the method is told of the sensor (its anti-alias filter).
  calib::NoiseOptions noise;
  bool tumble_asymmetry = false;  ///< ieee1293_tumble: fit the scale asymmetry dK1_j too
  /// known_pose_gls, orientation_free_gls: the sensor whose noise (noise, acq: rate, filter,
  /// quantization) gives the covariance of the means (interval_mean_covariance; the filter runs
  /// at noise.antialias.physics_rate_hz). A scenario's sensor; unset: the record's own noise
  /// estimate (the noise method on the initial rest) with noise.antialias.
  std::optional<model::SensorParams> noise_model;
  /// Runs "external:NAME" methods (the study supplies it); unset: such methods fail with a reason.
  std::function<calib::Estimate(const std::string& method, const calib::CalibInput& input,
                                const model::Readings* readings)>
      external;
};

/// The noise method's options for a scenario: its sensor's anti-alias filter at the rig's physics
/// rate (the estimator whitens for it; the truth family reads the same).
calib::NoiseOptions noise_options(const Scenario& scenario);

/// The value of calibrate --antialias: "ORDER,BANDWIDTH_HZ,PHYSICS_RATE_HZ" (order 1 or 2, the
/// −3 dB frequency, the rate the filter runs at), or "0" (no filter, over a scenario's). Throws
/// Error naming the option and the field; the sample rate is checked against the readings
/// later (model::validate).
model::AntialiasFilter parse_antialias(std::string_view text);

/// PipelineConfig from a scenario (its methods, detector, gravity and positioning error).
PipelineConfig pipeline_config(const Scenario& scenario);

/// The methods a study of the scenario runs: names with "all" expanded to every built-in method
/// the scenario's nominal poses support (calib::supports on the poses of sim::plan, with their
/// directions, the dwell's sample count and the positioning error), in calib::method_names()
/// order, each once; then "noise" unless listed, calibration.estimate_noise is false or the
/// fidelity is "means" (every study reports the noise coefficients, where it has samples to read
/// them from). Error when "all" finds none.
std::vector<std::string> study_methods(const Scenario& scenario, const std::vector<std::string>& names,
                                       const std::string& fidelity = "sample");

struct MethodOutcome {
  std::string method;
  std::optional<calib::Estimate> estimate;  ///< set on success
  std::string failure;                      ///< the reason, when estimate is empty
  /// What the method was given (leave-one-out and the verdict re-use it) and, per pose of it,
  /// the detected interval it came from (empty for a table: pose k is row k).
  std::shared_ptr<const calib::CalibInput> input;
  std::vector<std::size_t> interval_of_pose;
  bool ok() const { return estimate.has_value(); }
};

struct PipelineResult {
  std::vector<calib::StaticInterval> intervals;
  calib::Association association;              ///< empty without nominal windows
  std::optional<calib::FaceAssignment> faces;  ///< with PipelineConfig::faces
  std::string faces_failure;            ///< why the faces could not be assigned (known-pose methods fail)
  std::string detect_failure;           ///< non-empty when detection failed
  std::vector<MethodOutcome> outcomes;  ///< one per method run, in order
  /// The outcome of a method, or nullptr.
  const MethodOutcome* find(const std::string& method) const;
};

/// Readings (+ optional nominal windows; nullptr or empty: poses unknown).
PipelineResult run_pipeline(const model::Readings& readings, const std::vector<calib::NominalWindow>* windows,
                            const PipelineConfig& config);

/// Static intervals already found (their means, sds, counts and places), without the record:
/// what run_pipeline does after detection, but the methods that read the samples (noise, the
/// spins; GLS without a noise model) fail for want of them. The means-level fidelity's path.
PipelineResult run_pipeline_intervals(std::vector<calib::StaticInterval> intervals,
                                      const std::vector<calib::NominalWindow>* windows,
                                      const PipelineConfig& config);

/// A table of interval means (no time series, no detection).
PipelineResult run_pipeline_table(const std::vector<calib::PoseObservation>& poses,
                                  const PipelineConfig& config);

}  // namespace accelbench::study
