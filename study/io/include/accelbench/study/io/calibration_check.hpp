#pragma once
// Which of a calibrate run's results to quote, and whether it is as good as its noise floor:
// the per-interval residual table, the leave-one-pose-out check and the verdict, as JSON (in
// calibration.json) and as the text `calibrate` prints.
//
// Primary result: among the estimates that determine every parameter they report, the first of
//   1. consistent (no significant misfit, calib::kMisfitP) and well-conditioned (no
//      FitDiagnostics::ill_conditioned), the most parameters;
//   2. well-conditioned, the most parameters;
//   3. the most parameters;
// ties go to the earlier method (the order they ran in).
//
// Residual table, per fitted pose (its interval where it came from one): the norm error of the
// interval mean before and after the correction, in units of the noise sd of that norm:
//   before  e₀ = (‖m‖ − g) / σ₀,   σ₀² = Σ_i (m_i/‖m‖)² s_i²/n        (readings in m/s² only)
//   after   e₁ = (‖f̂‖ − g) / σ₁,  f̂ = M⁻¹(m − b),  σ₁² = Σ_i ((f̂/‖f̂‖)ᵀ M⁻¹)_i² s_i²/n
// (a norm error needs no direction, so it checks orientation-free and known-pose fits alike),
// with the fit's own interval check (calib::IntervalCheck: statistic, p, flag) and the leave-one-
// out prediction error (calib::leave_one_pose_out, re-fitted).
#include <cstddef>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/diagnostics.hpp"
#include "accelbench/calib/estimate.hpp"
#include "accelbench/study/io/readings.hpp"

namespace accelbench::study {

struct PrimaryChoice {
  int index = -1;      ///< into the estimates given, -1 when none qualifies
  std::string reason;  ///< why it, in words
};
/// estimates: one per method run, nullptr for a failed one (kept so that indices match).
PrimaryChoice choose_primary(const std::vector<const calib::Estimate*>& estimates);

struct ResidualRow {
  std::size_t pose = 0;                   ///< index into the fit's CalibInput::poses
  std::optional<std::size_t> interval;    ///< the detected interval it came from
  double start_s = 0.0, end_s = 0.0;      ///< interval times (0 for a table)
  std::string direction;                  ///< nominal face or direction, else the calibrated one
  std::optional<double> before_sigma;     ///< e₀ (readings in m/s² only)
  double after_sigma = 0.0;               ///< e₁
  double statistic = 0.0, p_value = 1.0;  ///< the fit's interval check (0, 1 when unavailable)
  std::optional<double> loo_sigma;        ///< leave-one-out prediction error (re-fitted)
  bool flagged = false;
  bool excluded = false;  ///< left out by --exclude-flagged
  double robust_weight = 1.0;
};

/// Leave-one-pose-out re-fits are computed up to this many poses (their cost is quadratic).
inline constexpr std::size_t kMaxLeaveOneOutPoses = 100;

struct CheckReport {
  std::string method;  ///< the primary method
  std::vector<ResidualRow> rows;
  calib::LeaveOneOut loo;
  std::string loo_skipped;  ///< why loo was not computed (more than kMaxLeaveOneOutPoses poses)
  calib::Verdict verdict;
};

/// The check of one estimate on the input it was fitted to. interval_of_pose: per pose, its
/// detected interval (empty: none, a table). The leave-one-out re-fits the estimate's method (the
/// ladder's selected rung).
CheckReport check_report(const calib::Estimate& estimate, const calib::CalibInput& input,
                         const std::vector<std::size_t>& interval_of_pose, ReadingsUnit unit);

nlohmann::json check_json(const CheckReport& report);
/// The residual table as printed: every row when at most max_rows, else the flagged and excluded
/// ones and the worst of the rest by |after| up to max_rows, saying how many are left out.
std::string residual_table_text(const CheckReport& report, std::size_t max_rows = 20);

/// What the fit says about itself, for printing after the parameter table: χ²/dof and p (and
/// whether the standard errors shown are scaled), the ladder's rungs, the diagnostics' notes.
std::string fit_quality_text(const calib::Estimate& estimate);
/// "std error" or "scaled SE" (the header of the table's error column).
std::string std_error_header(const calib::Estimate& estimate);

/// Per method in calibration.json: χ²/dof, p, misfit, which covariance is primary, the ladder's
/// model selection, the diagnostics' flags and notes.
nlohmann::json fit_quality_json(const calib::Estimate& estimate);

}  // namespace accelbench::study
