#pragma once
// Writers of simulated data and truth, and the nominal schedule file (layouts in docs/formats.md).
//
//   imu.csv       EuRoC imu0/data.csv layout; gyro columns = the ideal body rate from the truth
//                 (nearest physics step), accelerometer columns = the readings, m/s²
//   truth.csv     t_ns,qw,qx,qy,qz,wx,wy,wz,alpha_x,alpha_y,alpha_z,f_x,f_y,f_z,temperature_c,pose,static
//                 at the physics rate: q_WB, ω_B, α_B, f_B at the sensor (SI, body axes),
//                 pose = schedule index while dwelling (-1 moving), static = 0/1 from the truth
//   schedule.csv  pose,up_x,up_y,up_z,qw,qx,qy,qz,dwell_start_ns,dwell_end_ns: the nominal plan
// The readers of truth.csv and schedule.csv stream (line by line), skip a UTF-8 byte-order mark
// and quote field text escaped in their errors (as the readings' readers).
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/params.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/sim/rig.hpp"

namespace accelbench::study {

inline constexpr const char* kEurocHeader =
    "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y "
    "[m s^-2],a_RS_S_z [m s^-2]";
inline constexpr const char* kTruthHeader =
    "t_ns,qw,qx,qy,qz,wx,wy,wz,alpha_x,alpha_y,alpha_z,f_x,f_y,f_z,temperature_c,pose,static";
inline constexpr const char* kScheduleHeader = "pose,up_x,up_y,up_z,qw,qx,qy,qz,dwell_start_ns,dwell_end_ns";

/// EuRoC text of readings; omega_B_radps (one per sample) fills the gyro columns, else zeros.
std::string euroc_csv(const model::Readings& readings, const std::vector<Vec3>* omega_B_radps = nullptr);
/// The same text written to path as it is made (a buffer, not the whole text: a long record
/// needs no second copy in memory), atomically as write_file_atomic.
void write_euroc_file(const std::string& path, const model::Readings& readings,
                      const std::vector<Vec3>* omega_B_radps = nullptr);
/// The truth's body rate at each reading's timestamp (nearest physics step).
std::vector<Vec3> ideal_rate_at_samples(const model::Readings& readings, const sim::Trajectory& truth);

/// truth.csv text. Temperature from the motion if it carries one, else the sensor's profile.
std::string truth_csv(const sim::Trajectory& truth, const model::TemperatureProfile& temperature);

/// What tilt and calibrate need from a truth.csv: attitude, f_B and flags per physics step.
struct TruthTable {
  std::vector<std::int64_t> t_ns;
  std::vector<Quat> q_WB;
  std::vector<Vec3> f_B_mps2;
  std::vector<int> pose;
  std::vector<std::uint8_t> is_static;
  std::size_t size() const { return t_ns.size(); }
  /// Index of the row nearest to t (binary search); requires size() > 0.
  std::size_t nearest(std::int64_t t) const;
};
TruthTable read_truth_csv(const std::string& path);

std::string schedule_csv(const sim::NominalSchedule& nominal);
/// Dwell windows of a schedule file (header kScheduleHeader). Error names file, line, field.
std::vector<calib::NominalWindow> read_schedule_csv(const std::string& path);
std::vector<calib::NominalWindow> nominal_windows(const sim::NominalSchedule& nominal);

}  // namespace accelbench::study
