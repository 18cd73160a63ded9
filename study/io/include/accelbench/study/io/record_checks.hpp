#pragma once
// Checks of a record that make an answer look fine when it is not.
#include <string>

#include "accelbench/model/readings.hpp"

namespace accelbench::study {

/// Share of a record the static intervals must cover (calib::detect_static, default detector)
/// for its noise terms to be the sensor's and not the motion's.
inline constexpr double kStaticShareForNoise = 0.9;

/// "" when the record is static (the intervals cover at least kStaticShareForNoise of its
/// samples); otherwise what was found and what to do (--longest-static), also when the detector
/// cannot tell.
std::string not_static_warning(const model::Readings& readings);

}  // namespace accelbench::study
