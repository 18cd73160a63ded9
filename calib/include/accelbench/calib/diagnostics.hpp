#pragma once
// Is a calibration as good as its noise floor, and if not, why? The thresholds of
// Estimate::diagnostics, the leave-one-pose-out check by re-fitting, and a short verdict.
//
// Goodness of fit. χ² = Σ_k r_kᵀ r_k with r_k = √w_k ∘ (m_k − m̂_k) is χ²(dof) when the model
// holds and the noise of the means is sd²/n (white noise). p = P(χ²(dof) ≥ χ²) < kMisfitP is a
// significant misfit: the covariance scaled by χ²/dof is then primary, since the white-noise
// errors understate the real ones by at least √(χ²/dof).
//
// Intervals. T_k = r_kᵀ (I − H_kk)⁺ r_k ~ χ²(dof_k) (IntervalCheck); for a linear model T_k is
// exactly the drop of χ² when pose k is left out. Flagged when its p-value is below
// kIntervalFamilyAlpha / K: a 1 % chance that any interval of a good recording is flagged.
//
// Conditioning. The information of the reported parameters scaled to unit diagonal: condition
// number above kConditionLimit (the worst-determined combination is then known 100 times worse
// than the parameters one by one suggest), or a variance inflation C_jj I_jj above
// kInflationLimit (an SE ten times what the parameter's own information gives), is flagged.
// A parameter rests on one pose when without that pose it is undetermined, its SE grows by more
// than kInfluenceSeRatio (the pose carries over 3/4 of its information), or it moves by more than
// kInfluenceSe standard errors (first order: Δθ = −C X̃_kᵀ (I − H_kk)⁺ r_k).
#include <optional>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/estimate.hpp"

namespace accelbench::calib {

inline constexpr double kMisfitP = 1e-3;
inline constexpr double kIntervalFamilyAlpha = 0.01;
inline constexpr double kConditionLimit = 1e4;
inline constexpr double kInflationLimit = 100.0;
inline constexpr double kInfluenceSe = 3.0;
inline constexpr double kInfluenceSeRatio = 2.0;
inline constexpr double kLadderLevel = 0.01;

/// P(χ²(dof) ≥ x) and P(F(d1, d2) ≥ f) (regularised incomplete gamma and beta functions).
double chi2_sf(double x, double dof);
double f_sf(double f, double d1, double d2);

/// Leave-one-pose-out by re-fitting: for each pose k, the method on the other poses, then the
/// prediction of pose k (known directions: m̂ = g M u_k + b; orientation-free: the nearest point
/// of the fitted ellipsoid, u_k re-fitted with the calibration held) and its error in units of
/// the noise sd of pose k's mean. A re-fit that fails (the rest does not determine the model)
/// is reported with its reason, never thrown.
struct PosePrediction {
  std::size_t pose = 0;
  bool determined = true;  ///< false: the others do not determine the model (reason says why)
  std::string reason;
  Vec3 error_sigma = Vec3::Zero();  ///< √w ∘ (m_k − m̂_k) with the calibration fitted without pose k
  double error_norm_sigma = 0.0;    ///< ‖error_sigma‖
};
struct LeaveOneOut {
  std::vector<PosePrediction> poses;
  double rms_sigma = 0.0;  ///< rms of error_norm_sigma over the determined poses
  std::size_t undetermined = 0;
};
LeaveOneOut leave_one_pose_out(const std::string& method, const CalibInput& input);

/// The shortest dwell the verdict advises: the default detector's window, trims and minimum
/// interval need about 1.5 s of rest per pose (docs/real-data.md recommends 2 s).
inline constexpr double kMinAdvisedDwell_s = 2.0;

/// Targets the dwell advice aims at, per parameter group (parameters.hpp), in physical units
/// whatever the readings' unit: bias in m/s² (converted by the fitted gain of its axis), gain
/// and M entries relative to the axis gain, angles in rad.
struct VerdictTargets {
  double bias_mps2 = 1e-3;  ///< ≈ 0.1 mg
  double gain = 1e-4;       ///< 100 ppm
  double angle_rad = 1e-4;  ///< 0.1 mrad
};

struct Verdict {
  bool consistent_with_noise = false;  ///< no significant misfit and no interval flagged
  /// What limits the calibration: "noise" (more dwell helps), "misfit" (the model or the poses
  /// are wrong: more dwell does not help), "geometry" (directions are missing or a parameter
  /// rests on one pose: more directions, not more time).
  std::string limited_by;
  std::string worst_parameter;  ///< the parameter furthest from its target (primary SE)
  double worst_ratio = 0.0;     ///< its SE / target
  /// Dwell per interval that brings the worst parameter's white-noise SE to its target:
  /// SE ∝ 1/√n, so n' = n (SE/target)². dwell_factor = n'/n; dwell_s when the intervals' times
  /// are known (mean dwell × factor). NaN when more time would not help (misfit, geometry).
  double dwell_factor = 0.0;
  double dwell_s = 0.0;
  double current_dwell_s = 0.0;            ///< mean dwell of the fitted intervals (0 when unknown)
  std::vector<std::string> missing_faces;  ///< ±axis directions (sensor frame) without a pose within 30°
  double largest_gap_deg = 0.0;            ///< angular radius of the largest empty cap among the directions
  std::string text;                        ///< the above in a few sentences
};
Verdict verdict(const Estimate& estimate, const CalibInput& input, const VerdictTargets& targets = {});

/// One call for a report: the estimate (with its diagnostics), the re-fitted leave-one-out and
/// the verdict.
struct CalibrationCheck {
  Estimate estimate;
  LeaveOneOut loo;
  Verdict verdict;
};
CalibrationCheck check_calibration(const std::string& method, const CalibInput& input,
                                   const VerdictTargets& targets = {});

}  // namespace accelbench::calib
