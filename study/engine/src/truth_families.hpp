#pragma once
// The factories of the truth families (engine/truth.hpp), one per file truth_<family>.cpp.
#include "accelbench/study/engine/truth.hpp"

namespace accelbench::study {

/// known_pose_thermal's M, b, TB, TSF (TBq, TSFq) at the estimate's θ0, and the bound of its
/// measurement model (calib/thermal.hpp) at the truth (truth_thermal.cpp).
TruthFamily thermal_truth_family();

/// The 12-parameter linear model (M00..M22, b0..b2) and its intrinsic set (gain0..2,
/// angle_xy, angle_xz, angle_yz, b0..b2): truth from the linear part of the sensor, the
/// known-pose or orientation-free bound (engine/crlb.hpp). The catch-all: last in the list.
TruthFamily linear_family();

}  // namespace accelbench::study
