#pragma once
// Calibration results and injected truth as files (shapes in docs/formats.md).
//
//   DIR/<method>.json   result_json(): method, accelbench_version, units, parameter_units, model
//                       convention, parameters + std_errors (shape by method), intrinsic block,
//                       covariance {order, matrix}, intervals, residual_rms, observability, linear
//                       correction, source (file, format, units, rate, clock statistics).
//                       SI (m/s² for biases) whatever unit the input came in, except raw counts:
//                       then the readings stay counts, so biases, interval means and residuals
//                       are counts and M, gains and k are counts per m/s² (units says so).
//   DIR/<method>.imu.yaml  a Kalibr-style imu.yaml fragment (scale-misalignment accelerometer);
//                       what a static calibration does not estimate is left out, never .nan.
//   DIR/<method>.imu_tk.calib  imu_tk's CalibratedTriad text (imu_tk_calibration()).
//   injected.yaml       the parameters a simulated trial really had (SI and the linear/intrinsic
//                       truth the estimators are compared on).
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/study/io/clock.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

/// Where a result came from (written under "source").
struct ResultSource {
  ResultSource() = default;
  /// The file's part (the recording's part is set by member).
  ResultSource(std::string data, std::string fmt, std::string units, double rate_hz, double g_mps2)
      : data_file(std::move(data)),
        format(std::move(fmt)),
        input_units(std::move(units)),
        sample_rate_hz(rate_hz),
        gravity_mps2(g_mps2) {}
  std::string data_file;
  std::string format;           ///< euroc, imutk, table
  std::string input_units;      ///< "m/s^2", "g" or "counts" (the JSON is SI unless counts)
  double sample_rate_hz = 0.0;  ///< 0 for a table
  double gravity_mps2 = units::kStandardGravity_mps2;
  ReadingsUnit unit = ReadingsUnit::mps2;  ///< what the readings were once read
  std::optional<ClockStats> clock;         ///< of the file's stamps (time series only)
  Timing timing = Timing::file;            ///< whether the stamps were replaced
};

/// The unit of an estimated parameter for readings in `unit`: calib::parameter_unit (SI) for
/// m/s²; for counts a bias (m/s^2) is in counts and a scale or gain (1) in counts/(m/s^2), since
/// M maps m/s² to counts; angles and the coefficients per m/s² of input keep theirs.
std::string parameter_unit_in(std::string_view name, ReadingsUnit unit);

/// The standard errors written with an estimate: √ of its covariance diagonal (negative rounding
/// clamped to 0), NaN for every parameter when it has no covariance (0×0: no noise information).
Eigen::VectorXd std_errors_of(const calib::Estimate& estimate);

nlohmann::json result_json(const calib::Estimate& estimate, const ResultSource& source = {});
/// The temperature model of an estimate that has one (Estimate::theta0_c set, known_pose_thermal):
/// {"theta0_c", "coefficients": {TB0: {value, std_error, unit}, ...}} (TB*, TSF*, TBq*, TSFq*);
/// null otherwise. In the result JSON (key "temperature") and calibration.json's method entry.
nlohmann::json temperature_json(const calib::Estimate& estimate);
/// Kalibr-style fragment; noise density from the intervals' sd when sample_rate_hz > 0. Keys a
/// static calibration does not estimate (accelerometer_random_walk; the noise density without a
/// rate or intervals) are left out with a comment saying so: Kalibr then stops and asks for them,
/// where a written 0 or identity would be taken as measured. Counts are labelled as such.
/// Error when the estimate carries no full linear correction (single-axis methods).
std::string kalibr_imu_yaml(const calib::Estimate& estimate, double sample_rate_hz,
                            ReadingsUnit unit = ReadingsUnit::mps2);

/// imu_tk's calibration file (imu_tk::CalibratedTriad_::save and load): whitespace-separated
/// numbers, row by row, a blank line after each block:
///   misalignment T (3×3, unit diagonal) | scale K (3×3, diagonal) | bias B (3 rows of 1)
/// imu_tk corrects X' = T K (X − B). From accelbench's y = M f + b: T K = M⁻¹ with K = diag(M⁻¹)
/// and T = M⁻¹ K⁻¹ (exact for any M⁻¹ with a non-zero diagonal), B = b. After the 21 numbers
/// (all imu_tk's load reads) '#' comment lines name the method and the units, among them
/// "# readings_unit: m/s^2|counts" (with counts K is in m/s² per count and B in counts).
/// Error when M⁻¹ has a zero diagonal entry (a mounting that swaps axes: no unit-diagonal T).
std::string imu_tk_calibration(const model::LinearCalibration& linear, ReadingsUnit unit,
                               const std::string& method);

/// What apply and tilt need back from a calibration file.
struct CalibrationFile {
  std::string method;  ///< "imu_tk" for an imu_tk file without accelbench's comment
  std::string format;  ///< "accelbench" (result JSON) or "imu_tk"
  model::LinearCalibration linear;
  ReadingsUnit unit = ReadingsUnit::mps2;  ///< the readings it maps (units.readings; m/s² if absent)
  bool unit_known = true;                  ///< false: an imu_tk file without "# readings_unit:"
  nlohmann::json json;                     ///< the result JSON (null for imu_tk)
};
/// Error naming the file when it is not a result JSON or has no "linear" correction.
CalibrationFile read_result_json(const std::string& path);
/// Error naming the file (and line) when it is not imu_tk's layout or T K is not invertible.
CalibrationFile read_imu_tk_calibration(const std::string& path);
/// A result JSON (first non-blank byte '{') or an imu_tk calibration file.
CalibrationFile read_calibration(const std::string& path);

/// The truth of one simulated trial.
struct InjectedTruth {
  std::string scenario;
  std::uint64_t seed = 0;
  std::uint64_t trial = 0;
  double gravity_mps2 = units::kStandardGravity_mps2;
  model::LinearCalibration linear;  ///< M = (I + M_dev) C_SB, b = K0 + turn-on bias
  model::Intrinsic intrinsic;
  Vec3 K2_per_mps2 = Vec3::Zero(), K3_per_mps2sq = Vec3::Zero();
  Vec3 Kip_per_mps2 = Vec3::Zero(), Kio_per_mps2 = Vec3::Zero();
  Vec3 dK1_asym = Vec3::Zero();  ///< scale asymmetry δK1
  /// The noise processes (injected.yaml's noise section; absent in older files: unknown).
  std::optional<Vec3> noise_density_mps2_rthz, bias_instability_mps2, bias_instability_tau_s,
      random_walk_mps3_rthz;
};

std::string injected_yaml(const Scenario& scenario, const model::SensorParams& trial_params,
                          const Vec3& turn_on_bias_mps2, std::uint64_t trial);
InjectedTruth read_injected_yaml(const std::string& path);

/// The true value of each parameter of an estimate where the truth defines it (M.., b.., gain..,
/// angle_.., k/b/alpha_<axis>, K0_<axis>.., two_point's k and b of `axis`, the noise method's
/// N_, B_, tau_, K_<axis>), else nullopt.
/// two_point_axis: the flipped axis (-1: taken from the estimate's note "axis N").
std::vector<std::optional<double>> injected_values(const InjectedTruth& truth,
                                                   const calib::Estimate& estimate, int two_point_axis = -1);

}  // namespace accelbench::study
