#include "accelbench/study/io/calibration_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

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
      e["primary"] = run.primary && run.primary->index == static_cast<int>(&m - run.methods.data());
      e["fit_quality"] = fit_quality_json(*m.estimate);
      if (m.estimate->theta0_c) e["temperature"] = temperature_json(*m.estimate);
    } else {
      e["failure"] = m.failure;
    }
    j["methods"].push_back(e);
  }
  if (run.primary && run.primary->index >= 0 &&
      static_cast<std::size_t>(run.primary->index) < run.methods.size())
    j["primary"] = {{"method", run.methods[static_cast<std::size_t>(run.primary->index)].method},
                    {"reason", run.primary->reason}};
  if (run.faces) j["faces"] = faces_json(*run.faces);
  if (run.check) j["check"] = check_json(*run.check);
  return j;
}

nlohmann::json faces_json(const calib::FaceAssignment& a) {
  const std::vector<Vec3> faces = calib::six_faces();
  nlohmann::json counts = nlohmann::json::object();
  for (std::size_t f = 0; f < a.count.size() && f < faces.size(); ++f)
    counts[calib::face_name(faces[f])] = a.count[f];
  nlohmann::json un = nlohmann::json::array();
  for (std::size_t i : a.unassigned)
    un.push_back(
        {{"interval", i}, {"angle_deg", i < a.angle_rad.size() ? a.angle_rad[i] / units::kDegToRad : 0.0}});
  return {{"summary", a.summary}, {"counts", counts}, {"missing", a.missing}, {"unassigned", un}};
}

std::string faces_text(const calib::FaceAssignment& a) {
  std::string s = "faces: " + a.summary + "\n";
  for (std::size_t i : a.unassigned) {
    char buf[160];
    std::snprintf(
        buf, sizeof buf,
        "faces: interval %zu is %.1f deg from the nearest face (limit 15): not a face pose, left out\n", i,
        i < a.angle_rad.size() ? a.angle_rad[i] / units::kDegToRad : 0.0);
    s += buf;
  }
  if (!a.missing.empty()) {
    s += "faces: missing";
    for (const auto& m : a.missing) s += " " + m;
    s += " (no interval within 15 deg: record them next time)\n";
  }
  return s;
}

std::vector<ParameterRow> parameter_rows(const calib::Estimate& e, const InjectedTruth* truth,
                                         int two_point_axis, ReadingsUnit unit) {
  const Eigen::VectorXd se = std_errors_of(e) * std::sqrt(e.covariance_factor());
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
