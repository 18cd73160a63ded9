#pragma once
// The orientation-free fits shared by orientation_free, orientation_free_gain and the ladder
// (internal).
#include <functional>

#include "accelbench/calib/calibrate.hpp"

namespace accelbench::calib::detail {

enum class FreeRung { bias_gain, bias_gain_orthogonality };

inline int rung_parameters(FreeRung r) { return r == FreeRung::bias_gain ? 6 : 9; }
inline const char* rung_name(FreeRung r) {
  return r == FreeRung::bias_gain ? "bias_gain" : "bias_gain_orthogonality";
}
inline const char* rung_method(FreeRung r) {
  return r == FreeRung::bias_gain ? "orientation_free_gain" : "orientation_free";
}

/// One rung fitted to all of in.poses (no exclusion); throws Error like orientation_free.
Estimate fit_free(const CalibInput& in, FreeRung rung);

/// The estimate of `fit` re-fitted without the flagged intervals, one at a time (CalibInput::
/// exclude_flagged); pose indices in the result refer to in.poses.
Estimate with_exclusion(const std::function<Estimate(const CalibInput&)>& fit, const CalibInput& in);

/// The input without the listed poses (indices into in.poses).
CalibInput without_poses(const CalibInput& in, const std::vector<std::size_t>& drop);

}  // namespace accelbench::calib::detail
