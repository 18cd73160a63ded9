#include "accelbench/study/io/record_checks.hpp"

#include <fmt/format.h>

#include "accelbench/calib/intervals.hpp"

namespace accelbench::study {

std::string not_static_warning(const model::Readings& r) {
  if (r.size() < 2) return "";
  std::vector<calib::StaticInterval> iv;
  try {
    iv = calib::detect_static(r, calib::DetectorConfig{});
  } catch (const std::exception& e) {
    return std::string("cannot tell whether the record is static (") + e.what() +
           "); N, B and K are the sensor's only if it is";
  }
  std::size_t samples = 0;
  for (const auto& i : iv) samples += i.samples;
  const double share = static_cast<double>(samples) / static_cast<double>(r.size());
  if (share >= kStaticShareForNoise) return "";
  return fmt::format(
      "the record is not static: its {} static interval(s) cover {:.0f} % of the samples, so N, B and K "
      "include the motion; use --longest-static (or a record taken at rest)",
      iv.size(), 100.0 * share);
}

}  // namespace accelbench::study
