#pragma once
// Calibration results and injected truth as files (shapes in docs/formats.md).
//
//   DIR/<method>.json   result_json(): method, accelbench_version, units, model convention,
//                       parameters + std_errors (shape by method), intrinsic block, covariance
//                       {order, matrix}, intervals, residual_rms, observability, linear correction.
//                       Always SI (m/s² for biases) whatever unit the input came in.
//   DIR/<method>.imu.yaml  a Kalibr-style imu.yaml fragment (scale-misalignment accelerometer).
//   injected.yaml       the parameters a simulated trial really had (SI and the linear/intrinsic
//                       truth the estimators are compared on).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

/// Where a result came from (written under "source").
struct ResultSource {
  std::string data_file;
  std::string format;             ///< euroc, imutk, table
  std::string input_units;        ///< "m/s^2" or "g" (the JSON is SI regardless)
  double sample_rate_hz = 0.0;    ///< 0 for a table
  double gravity_mps2 = units::kStandardGravity_mps2;
};

/// The standard errors written with an estimate: √ of its covariance diagonal (negative rounding
/// clamped to 0), NaN for every parameter when it has no covariance (0×0: no noise information).
Eigen::VectorXd std_errors_of(const calib::Estimate& estimate);

nlohmann::json result_json(const calib::Estimate& estimate, const ResultSource& source = {});
/// Kalibr-style fragment; noise density from the intervals' sd when sample_rate_hz > 0.
/// Error when the estimate carries no full linear correction (single-axis methods).
std::string kalibr_imu_yaml(const calib::Estimate& estimate, double sample_rate_hz);

/// What apply and tilt need back from a result file.
struct CalibrationFile {
  std::string method;
  model::LinearCalibration linear;
  nlohmann::json json;
};
/// Error naming the file when it is not a result JSON or has no "linear" correction.
CalibrationFile read_result_json(const std::string& path);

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
};

std::string injected_yaml(const Scenario& scenario, const model::SensorParams& trial_params, const Vec3& turn_on_bias_mps2,
                          std::uint64_t trial);
InjectedTruth read_injected_yaml(const std::string& path);

/// The true value of each parameter of an estimate where the truth defines it (M.., b.., gain..,
/// angle_.., k/b/alpha_<axis>, K0_<axis>.., two_point's k and b of `axis`), else nullopt.
/// two_point_axis: the flipped axis (-1: taken from the estimate's note "axis N").
std::vector<std::optional<double>> injected_values(const InjectedTruth& truth, const calib::Estimate& estimate, int two_point_axis = -1);

}  // namespace accelbench::study
