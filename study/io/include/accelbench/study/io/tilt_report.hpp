#pragma once
// `accelbench tilt`'s files: roll and pitch of each static interval's mean, raw and corrected by a
// calibration (model::tilt_of, the convention of model/inverse.hpp), and, with the truth, the true
// tilt and the tilt errors before and after the calibration.
//
//   tilt.csv   interval,start_s,end_s,roll_raw_deg,pitch_raw_deg,roll_cal_deg,pitch_cal_deg
//              and with the truth ,roll_true_deg,pitch_true_deg,tilt_error_before_deg,tilt_error_after_deg
//              interval: 0-based; start_s/end_s: first/last sample, s; angles in degrees
//   tilt.json  "calibration" (the result file), "method", "data" (the readings file), "intervals"
//              (count), "convention"; with the truth "tilt_error_rms_before_deg" and
//              "tilt_error_rms_after_deg" (rms over the intervals, degrees)
// True tilt: the truth row nearest the interval's midpoint, up = R_WBᵀ e_z. Tilt error: the
// angle between the estimated and the true up (model::tilt_error_rad).
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/intervals.hpp"
#include "accelbench/model/inverse.hpp"
#include "accelbench/model/linear.hpp"
#include "accelbench/study/io/writers.hpp"

namespace accelbench::study {

struct TiltAgainstTruth {
  double roll_true_deg = 0, pitch_true_deg = 0;
  double error_before_deg = 0, error_after_deg = 0;
};

struct TiltRow {
  std::size_t interval = 0;
  double start_s = 0, end_s = 0;
  double roll_raw_deg = 0, pitch_raw_deg = 0;
  double roll_cal_deg = 0, pitch_cal_deg = 0;
  std::optional<TiltAgainstTruth> truth;  ///< set when the report has a truth
};

struct TiltReport {
  std::vector<TiltRow> rows;  ///< one per interval, in order
  bool with_truth = false;
  std::optional<double> rms_before_deg, rms_after_deg;  ///< with a truth and at least one interval
};

/// Error (from model::tilt_of) for an interval whose mean, raw or corrected, is zero.
TiltReport tilt_report(const std::vector<calib::StaticInterval>& intervals,
                       const model::LinearCalibration& correction, const TruthTable* truth = nullptr);

std::string tilt_csv(const TiltReport& report);
nlohmann::json tilt_json(const TiltReport& report, const std::string& calibration_path,
                         const std::string& method, const std::string& data_path);

}  // namespace accelbench::study
