#include "accelbench/study/io/allan_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <optional>

#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

namespace {
nlohmann::json opt_json(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}
}  // namespace

AllanAnalysis analyse_allan(const model::Readings& r, int points_per_octave) {
  AllanAnalysis a;
  a.curves = model::allan_deviation(r, points_per_octave);
  for (std::size_t i = 0; i < 3; ++i) a.fits[i] = model::fit_noise(a.curves[i]);
  return a;
}

StaticPart longest_static_part(const model::Readings& r) {
  const auto iv = calib::detect_static(r, calib::DetectorConfig{});  // throws when there is none
  const auto it = std::max_element(iv.begin(), iv.end(),
                                   [](const auto& a, const auto& b) { return a.samples < b.samples; });
  const auto begin = static_cast<std::ptrdiff_t>(it->begin), end = static_cast<std::ptrdiff_t>(it->end);
  StaticPart s;
  s.interval = *it;
  s.readings.sample_rate_hz = r.sample_rate_hz;
  s.readings.t_ns.assign(r.t_ns.begin() + begin, r.t_ns.begin() + end);
  s.readings.y_mps2.assign(r.y_mps2.begin() + begin, r.y_mps2.begin() + end);
  return s;
}

double record_duration_s(const model::Readings& r) {
  return r.size() > 1 ? units::ns_to_s(r.t_ns.back() - r.t_ns.front()) : 0.0;
}

std::string allan_csv(const AllanAnalysis& a, ReadingsUnit unit) {
  const auto& c = a.curves;
  std::string csv = unit == ReadingsUnit::counts
                        ? "tau_s,adev_x_counts,adev_y_counts,adev_z_counts,rel_error\n"
                        : "tau_s,adev_x_mps2,adev_y_mps2,adev_z_mps2,rel_error\n";
  for (std::size_t k = 0; k < c[0].tau_s.size(); ++k)
    csv += fmt::format("{},{},{},{},{}\n", c[0].tau_s[k], c[0].adev[k], c[1].adev[k], c[2].adev[k],
                       c[0].rel_error[k]);
  return csv;
}

nlohmann::json allan_json(const AllanAnalysis& a, const model::Readings& r, const std::string& data_path,
                          ReadingsUnit unit, const ClockStats* clock, Timing timing) {
  nlohmann::json j;
  for (const char* key : {"noise_density", "bias_instability", "random_walk", "bias_floor_tau_s",
                          "gauss_markov_sd", "gauss_markov_tau_s"})
    j[key] = nlohmann::json::array();
  for (const auto& f : a.fits) {
    j["noise_density"].push_back(opt_json(f.white_noise_density));
    j["bias_instability"].push_back(opt_json(f.bias_instability));
    j["random_walk"].push_back(opt_json(f.random_walk));
    j["bias_floor_tau_s"].push_back(opt_json(f.floor_tau_s));
    j["gauss_markov_sd"].push_back(opt_json(f.gauss_markov_sd));
    j["gauss_markov_tau_s"].push_back(opt_json(f.gauss_markov_tau_s));
  }
  if (unit == ReadingsUnit::counts)
    j["units"] = {{"noise_density", "counts/sqrt(Hz)"}, {"bias_instability", "counts"},
                  {"random_walk", "counts/s/sqrt(Hz)"}, {"bias_floor_tau_s", "s"},
                  {"gauss_markov_sd", "counts"},        {"gauss_markov_tau_s", "s"}};
  else
    j["units"] = {{"noise_density", "m/s^2/sqrt(Hz)"}, {"bias_instability", "m/s^2"},
                  {"random_walk", "m/s^3/sqrt(Hz)"},   {"bias_floor_tau_s", "s"},
                  {"gauss_markov_sd", "m/s^2"},        {"gauss_markov_tau_s", "s"}};
  j["convention"] =
      "N = sigma(tau) sqrt(tau) on the -1/2 slope; B = floor / 0.664; K = sigma(tau) sqrt(3/tau) on the +1/2 "
      "slope; null: not seen";
  j["samples"] = r.size();
  j["sample_rate_hz"] = r.sample_rate_hz;
  j["duration_s"] = record_duration_s(r);
  j["data"] = data_path;
  j["accelbench_version"] = version();
  // What the record was: written by the command (clock given) or whenever not m/s².
  if (clock || unit != ReadingsUnit::mps2) j["readings_unit"] = unit_label(unit);
  if (clock) {
    j["clock"] = clock_json(*clock);
    j["timing"] = to_string(timing);
  }
  return j;
}

}  // namespace accelbench::study
