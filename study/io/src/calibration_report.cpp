#include "accelbench/study/io/calibration_report.hpp"

#include <algorithm>

#include "accelbench/calib/parameters.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

std::string result_file_name(const std::string& method) { return file_name_component(method) + ".json"; }
std::string kalibr_file_name(const std::string& method) { return file_name_component(method) + ".imu.yaml"; }
std::string imu_tk_file_name(const std::string& method) {
  return file_name_component(method) + ".imu_tk.calib";
}

nlohmann::json calibration_json(const CalibrationRun& run) {
  nlohmann::json j = {{"accelbench_version", version()},
                      {"data", run.data},
                      {"format", run.format},
                      {"intervals", run.intervals},
                      {"detect_failure", run.detect_failure},
                      {"methods", nlohmann::json::array()}};
  if (run.unit) j["readings_unit"] = unit_label(*run.unit);
  for (const MethodRun& m : run.methods) {
    nlohmann::json e = {{"method", m.method}, {"ok", m.estimate != nullptr}};
    if (m.estimate) {
      e["result"] = result_file_name(m.method);
      if (m.estimate->linear) {
        e["kalibr"] = kalibr_file_name(m.method);
        if (run.imu_tk_files &&
            std::find(run.no_imu_tk.begin(), run.no_imu_tk.end(), m.method) == run.no_imu_tk.end())
          e["imu_tk"] = imu_tk_file_name(m.method);
      }
    } else {
      e["failure"] = m.failure;
    }
    j["methods"].push_back(e);
  }
  return j;
}

std::vector<ParameterRow> parameter_rows(const calib::Estimate& e, const InjectedTruth* truth,
                                         int two_point_axis, ReadingsUnit unit) {
  const Eigen::VectorXd se = std_errors_of(e);
  std::vector<std::optional<double>> inj;
  if (truth) inj = injected_values(*truth, e, two_point_axis);
  std::vector<ParameterRow> rows;
  for (std::size_t i = 0; i < e.names.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    ParameterRow& r = rows.emplace_back();
    r.name = e.names[i];
    r.value = e.values(k);
    r.std_error = se(k);
    r.unit = parameter_unit_in(e.names[i], unit);
    if (truth && inj[i]) {
      r.injected = *inj[i];
      r.z = (r.value - *r.injected) / r.std_error;
    }
  }
  return rows;
}

}  // namespace accelbench::study
