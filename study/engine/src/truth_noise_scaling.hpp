#pragma once
// The noise family's N_*, Nu_*, Nt_* when the estimate has the orientation or temperature terms
// (calib/noise_scaling.hpp); the family itself is truth_noise.cpp.
#include <optional>

#include "accelbench/calib/noise_whitening.hpp"
#include "accelbench/study/engine/truth.hpp"

namespace accelbench::study {

/// The quantization's share of an interval's residual variance as the noise method reads it:
/// LSB²/12 (uniform rounding, white at the output rate), white_gain(n_k) times that when the
/// sums are whitened for the scenario's anti-alias filter (calib/noise_whitening.hpp).
struct QuantizationShare {
  double lsb_var_mps2sq = 0.0;              ///< LSB²/12, the unwhitened share
  std::optional<calib::Whitener> whitener;  ///< set when the estimator whitens
  double of(double samples) const {
    return whitener ? lsb_var_mps2sq * whitener->white_gain(static_cast<std::size_t>(samples))
                    : lsb_var_mps2sq;
  }
};
QuantizationShare quantization_share(const TruthContext& ctx);

/// Whether the estimate carries Nu_* or Nt_* names.
bool has_noise_scaling(const calib::Estimate& e);

/// Overwrites out's truth of N_* and sets those of Nu_*, Nt_*, and the bound's block of these
/// (out.bound must be set and sized to e.names; other rows are left as they are).
void noise_scaling_truth(const calib::Estimate& e, const TruthContext& ctx, TruthAndBound& out);

}  // namespace accelbench::study
