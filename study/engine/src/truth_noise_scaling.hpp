#pragma once
// The noise family's N_*, Nu_*, Nt_* when the estimate has the orientation or temperature terms
// (calib/noise_scaling.hpp); the family itself is truth_noise.cpp.
#include "accelbench/study/engine/truth.hpp"

namespace accelbench::study {

/// Whether the estimate carries Nu_* or Nt_* names.
bool has_noise_scaling(const calib::Estimate& e);

/// Overwrites out's truth of N_* and sets those of Nu_*, Nt_*, and the bound's block of these
/// (out.bound must be set and sized to e.names; other rows are left as they are).
void noise_scaling_truth(const calib::Estimate& e, const TruthContext& ctx, TruthAndBound& out);

}  // namespace accelbench::study
