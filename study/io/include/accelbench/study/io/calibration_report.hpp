#pragma once
// `accelbench calibrate`'s summary file, the names of its per-method files, and the comparison of
// each estimate with the injected truth.
//
//   <method>.json       result_json() (result.hpp)
//   <method>.imu.yaml   kalibr_imu_yaml(), for methods with a triad correction (Estimate::linear)
//   <method>.imu_tk.calib  imu_tk_calibration(), for the same methods
//   calibration.json    {"accelbench_version", "data" (readings file), "format" (euroc|imutk|table),
//                        "intervals" (static intervals detected), "detect_failure" (reason, or ""),
//                        ["readings_unit" (m/s^2|counts), when known,]
//                        "methods": one per method run, in order:
//                          {"method", "ok": true, "result": "<method>.json"[, "kalibr": "<method>.imu.yaml"]
//                           [, "imu_tk": "<method>.imu_tk.calib" when written], "primary": bool,
//                           "fit_quality": fit_quality_json() (chi2/dof, p, misfit, model selection)}
//                          or {"method", "ok": false, "failure": reason},
//                        ["primary": {"method", "reason"}, when one was chosen (choose_primary),]
//                        ["faces": {"summary", "counts" {face: n}, "missing", "unassigned"
//                         (interval indices more than 15 degrees from every face)}, with faces,]
//                        ["check": check_json() of the primary result (residual table,
//                         leave-one-out, verdict)]}
//   parameter rows      per parameter of an estimate: value, standard error (std_errors_of), unit
//                       (parameter_unit_in: counts where the readings were counts); against an
//                       injected.yaml, the injected value where the truth defines it
//                       (injected_values) and z = (estimate − injected) / SE.
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/calib/faces.hpp"
#include "accelbench/study/io/calibration_check.hpp"
#include "accelbench/study/io/result.hpp"

namespace accelbench::study {

/// <method>.json, <method>.imu.yaml and <method>.imu_tk.calib, the method through
/// file_name_component (sys/quote.hpp).
std::string result_file_name(const std::string& method);
std::string kalibr_file_name(const std::string& method);
std::string imu_tk_file_name(const std::string& method);

/// One method of a calibrate run: its estimate, or why it failed.
struct MethodRun {
  std::string method;
  const calib::Estimate* estimate = nullptr;  ///< set on success
  std::string failure;
};

struct CalibrationRun {
  std::string data, format;
  std::size_t intervals = 0;
  std::string detect_failure;
  std::vector<MethodRun> methods;
  std::optional<ReadingsUnit> unit;      ///< what the readings were (written when set)
  bool imu_tk_files = false;             ///< <method>.imu_tk.calib written beside each triad result...
  std::vector<std::string> no_imu_tk;    ///< ...except these (M⁻¹ with a zero diagonal: axes swapped)
  std::optional<PrimaryChoice> primary;  ///< index into methods
  const calib::FaceAssignment* faces = nullptr;  ///< --schedule faces
  const CheckReport* check = nullptr;            ///< of the primary result
};

nlohmann::json calibration_json(const CalibrationRun& run);

/// The faces' part of calibration.json and the lines `calibrate` prints about them (the summary,
/// unmatched intervals with their angle, missing faces).
nlohmann::json faces_json(const calib::FaceAssignment& faces);
std::string faces_text(const calib::FaceAssignment& faces);

struct ParameterRow {
  std::string name;
  double value = 0, std_error = 0;
  std::string unit;
  std::optional<double> injected;  ///< where the truth defines the parameter
  std::optional<double> z;         ///< (value − injected) / std_error, with injected
};

/// std_error is the primary one (Estimate::primary_std_errors: scaled by sqrt(chi2/dof) when
/// the misfit is significant; std_error_header() names it).
/// truth: nullptr when none is known (no injected or z). two_point_axis as injected_values.
std::vector<ParameterRow> parameter_rows(const calib::Estimate& estimate,
                                         const InjectedTruth* truth = nullptr, int two_point_axis = -1,
                                         ReadingsUnit unit = ReadingsUnit::mps2);

}  // namespace accelbench::study
