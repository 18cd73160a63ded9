#pragma once
// Applying a calibration: corrected specific force f̂ = M⁻¹ (y − b) (sensor axes, m/s²), and
// the tilt of each static interval after correction. Roll, pitch and the up direction are
// model::tilt_of's (model/inverse.hpp: the one tilt convention).
#include <vector>

#include "accelbench/calib/estimate.hpp"
#include "accelbench/model/inverse.hpp"
#include "accelbench/model/readings.hpp"

namespace accelbench::calib {

/// The full linear correction of an estimate; throws Error naming the method when it has none
/// (two_point, planar_four and ieee1293_tumble calibrate single axes, not the triad).
const model::LinearCalibration& correction_of(const Estimate& estimate);

/// Corrected readings (same timestamps, temperature and saturation flags).
model::Readings apply(const model::Readings& readings, const Estimate& estimate);
model::Readings apply(const model::Readings& readings, const model::LinearCalibration& correction);

/// Tilt of each interval's mean after correction (model::tilt_of; Error for a zero mean).
std::vector<model::Tilt> tilt_per_interval(const std::vector<StaticInterval>& intervals,
                                           const model::LinearCalibration& correction);

}  // namespace accelbench::calib
