#pragma once
// The factories of the truth families (engine/truth.hpp), one per file truth_<family>.cpp.
#include "accelbench/study/engine/crlb.hpp"
#include "accelbench/study/engine/truth.hpp"
#include "accelbench/study/io/trials_csv.hpp"  // kNaN, the value of a truth or bound not known

namespace accelbench::study {

/// The reduced estimators in their own parameterisations (engine/reduced_truth.hpp):
/// two_point (k, b), planar_four (k_a, b_a, alpha_a), ieee1293_tumble (K0_i, K1_i, K3_i or
/// K1eff_i, K2_i, Kip_i/Kio_i, delta_i_p). Claims by method name.
TruthFamily reduced_family();

/// The noise method's N_*, B_*, K_* (calib/noise.hpp): truth from the trial's noise
/// parameters as the pooled residual variance sees them, the bound of a variance estimate.
TruthFamily noise_family();

/// Lever arm and size effect of spin_lever_arm, spin_size_effect (calib/spin.hpp): truth from
/// mounting.lever_arm_m and the size-effect offsets, the bound of the joint model at the truth.
TruthFamily spin_family();

/// known_pose_thermal's M, b, TB, TSF (TBq, TSFq) at the estimate's θ0, and the bound of its
/// measurement model (calib/thermal.hpp) at the truth (truth_thermal.cpp).
TruthFamily thermal_truth_family();

/// The 12-parameter linear model (M00..M22, b0..b2) and its intrinsic set (gain0..2,
/// angle_xy, angle_xz, angle_yz, b0..b2): truth from the linear part of the sensor, the
/// known-pose or orientation-free bound (engine/crlb.hpp). The catch-all: last in the list.
TruthFamily linear_family();

}  // namespace accelbench::study
