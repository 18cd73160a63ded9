#pragma once
#include <string>

namespace accelbench::study {
/// The accelbench version written into every result and summary.
std::string version();
}  // namespace accelbench::study
