#include "accelbench/study/io/tilt_report.hpp"

#include <fmt/format.h>

#include <cmath>

namespace accelbench::study {

TiltReport tilt_report(const std::vector<calib::StaticInterval>& intervals,
                       const model::LinearCalibration& cal, const TruthTable* truth) {
  const double d = units::kRadToDeg;
  TiltReport rep;
  rep.with_truth = truth != nullptr;
  double sb = 0, sa = 0;  // sums of squared errors, degrees²
  int n = 0;
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    const auto& iv = intervals[k];
    const model::Tilt before = model::tilt_of(iv.mean_mps2);
    const model::Tilt after = model::tilt_of(cal.correct(iv.mean_mps2));
    TiltRow& row = rep.rows.emplace_back();
    row.interval = k;
    row.start_s = units::ns_to_s(iv.start_ns);
    row.end_s = units::ns_to_s(iv.end_ns);
    row.roll_raw_deg = before.roll_rad * d;
    row.pitch_raw_deg = before.pitch_rad * d;
    row.roll_cal_deg = after.roll_rad * d;
    row.pitch_cal_deg = after.pitch_rad * d;
    if (truth) {
      const std::size_t i = truth->nearest((iv.start_ns + iv.end_ns) / 2);
      const Vec3 up_true = truth->q_WB[i].toRotationMatrix().transpose() * Vec3::UnitZ();
      const model::Tilt tt = model::tilt_of(up_true);
      TiltAgainstTruth& t = row.truth.emplace();
      t.roll_true_deg = tt.roll_rad * d;
      t.pitch_true_deg = tt.pitch_rad * d;
      t.error_before_deg = model::tilt_error_rad(before.up_B, up_true) * d;
      t.error_after_deg = model::tilt_error_rad(after.up_B, up_true) * d;
      sb += t.error_before_deg * t.error_before_deg, sa += t.error_after_deg * t.error_after_deg, ++n;
    }
  }
  if (n > 0) {
    rep.rms_before_deg = std::sqrt(sb / n);
    rep.rms_after_deg = std::sqrt(sa / n);
  }
  return rep;
}

std::string tilt_csv(const TiltReport& rep) {
  std::string csv = "interval,start_s,end_s,roll_raw_deg,pitch_raw_deg,roll_cal_deg,pitch_cal_deg";
  if (rep.with_truth) csv += ",roll_true_deg,pitch_true_deg,tilt_error_before_deg,tilt_error_after_deg";
  csv += "\n";
  for (const TiltRow& r : rep.rows) {
    csv += fmt::format("{},{},{},{},{},{},{}", r.interval, r.start_s, r.end_s, r.roll_raw_deg,
                       r.pitch_raw_deg, r.roll_cal_deg, r.pitch_cal_deg);
    if (r.truth)
      csv += fmt::format(",{},{},{},{}", r.truth->roll_true_deg, r.truth->pitch_true_deg,
                         r.truth->error_before_deg, r.truth->error_after_deg);
    csv += "\n";
  }
  return csv;
}

nlohmann::json tilt_json(const TiltReport& rep, const std::string& calibration_path,
                         const std::string& method, const std::string& data_path) {
  nlohmann::json j = {
      {"calibration", calibration_path},
      {"method", method},
      {"data", data_path},
      {"intervals", rep.rows.size()},
      {"convention",
       "roll = atan2(g_y, g_z), pitch = atan2(-g_x, sqrt(g_y^2 + g_z^2)), g = corrected f / |f|, degrees"}};
  if (rep.rms_before_deg) j["tilt_error_rms_before_deg"] = *rep.rms_before_deg;
  if (rep.rms_after_deg) j["tilt_error_rms_after_deg"] = *rep.rms_after_deg;
  return j;
}

}  // namespace accelbench::study
