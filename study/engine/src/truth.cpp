#include "accelbench/study/engine/truth.hpp"

#include "accelbench/study/engine/crlb.hpp"
#include "truth_families.hpp"

namespace accelbench::study {

const std::vector<TruthFamily>& truth_families() {
  // Claim order: specific families first, the linear catch-all last.
  static const std::vector<TruthFamily> families = {
      reduced_family(), noise_family(), spin_family(), thermal_truth_family(), linear_family(),
  };
  return families;
}

const TruthFamily* family_for(const std::string& method, const calib::Estimate& estimate) {
  for (const auto& f : truth_families())
    if (f.claims(method, estimate)) return &f;
  return nullptr;
}

std::vector<std::string> method_caveats(const std::string& method, const Scenario& scenario) {
  for (const auto& f : truth_families())
    if (f.models)
      if (const std::optional<unsigned> m = f.models(method, scenario))
        return crlb_caveats(scenario.sensor, *m);
  return crlb_caveats(scenario.sensor, 0);
}

bool is_intrinsic_set(const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (n == "gain0" || n == "angle_xy") return true;
  return false;
}

}  // namespace accelbench::study
