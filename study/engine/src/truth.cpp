#include "accelbench/study/engine/truth.hpp"

#include <cmath>

#include "accelbench/study/engine/crlb.hpp"
#include "truth_families.hpp"

namespace accelbench::study {

double interval_temperature_c(const calib::StaticInterval& iv, const Scenario& scenario) {
  return std::isfinite(iv.temperature_c) ? iv.temperature_c : scenario.sensor.temperature.start_c;
}

TruthInterval truth_interval(const calib::StaticInterval& iv, const Vec3& f_B_mps2,
                             const model::SensorParams& params, double temperature_c) {
  TruthInterval t;
  t.detected = &iv;
  t.f_B_mps2 = f_B_mps2;
  t.samples = static_cast<double>(iv.samples);
  t.temperature_c = temperature_c;
  t.sigma_mps2 = white_noise_sigma(params, f_B_mps2, temperature_c);
  return t;
}

CrlbInterval to_crlb(const TruthInterval& iv, double sample_rate_hz) {
  CrlbInterval c;
  c.f_B_mps2 = iv.f_B_mps2;
  c.samples = iv.samples;
  c.sigma_mps2 = iv.sigma_mps2;
  if (iv.detected) {
    c.start_s = static_cast<double>(iv.detected->begin) / sample_rate_hz;
    c.end_s = static_cast<double>(iv.detected->end - 1) / sample_rate_hz;
  }
  return c;
}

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
