#pragma once
// Readers of recorded accelerometer data (exact layouts in docs/formats.md):
//
//   euroc   imu0/data.csv: "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],
//           w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]";
//           7 comma-separated columns, integer ns timestamps; the gyro columns are ignored.
//   imutk   imu_tk's text: "t ax ay az" per line, t in seconds, space/tab or comma separated;
//           lines starting with '#' or '%' are comments.
//   table   the source paper's form: header naming columns gx,gy,gz,x,y,z (+ optional n,
//           sd_x,sd_y,sd_z), one row per pose: gravity direction in body axes (unit vector) and
//           the mean readings.
//
// Malformed data (non-numeric field, wrong column count, non-increasing timestamps, NaN or
// infinity) is an Error naming the file, the line and the field. With skip_bad_lines such lines
// are skipped instead and counted in ReadReport (the caller reports the count).
#include <cstddef>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/readings.hpp"

namespace accelbench::study {

enum class DataFormat { euroc, imutk, table };

/// "euroc", "imutk" or "table"; Error lists the accepted names otherwise.
DataFormat parse_data_format(const std::string& name);
const char* to_string(DataFormat f);
/// The format of a file from its first non-comment line: "#timestamp" header or 7 columns:
/// euroc; a header with gx: table; 4 numeric columns: imutk. Error when it cannot tell.
DataFormat detect_data_format(const std::string& path);

/// "g" -> 9.80665 (standard gravity), "mps2" (or "m/s^2") -> 1. Error otherwise.
double unit_scale_mps2(const std::string& units);

struct ReadOptions {
  double unit_mps2 = 1.0;        ///< the readings' unit in m/s² (1 for m/s², 9.80665 for g)
  bool skip_bad_lines = false;   ///< skip malformed lines (counted) instead of failing
};

struct ReadReport {
  std::size_t data_lines = 0;    ///< lines holding data (not header or comment)
  std::size_t rows = 0;          ///< rows accepted
  std::size_t skipped = 0;       ///< malformed lines skipped (only with skip_bad_lines)
  std::vector<std::string> first_skipped;  ///< messages of the first few skipped lines
};

model::Readings read_euroc(const std::string& path, const ReadOptions& options = {}, ReadReport* report = nullptr);
model::Readings read_imutk(const std::string& path, const ReadOptions& options = {}, ReadReport* report = nullptr);
/// euroc or imutk (a table holds no time series: Error).
model::Readings read_readings(const std::string& path, DataFormat format, const ReadOptions& options = {},
                              ReadReport* report = nullptr);

struct PoseTable {
  std::vector<Vec3> up_B;         ///< unit gravity-reaction direction, body axes
  std::vector<Vec3> mean_mps2;    ///< mean readings, m/s²
  std::vector<double> samples;    ///< n per row (0 when the column is absent)
  std::vector<Vec3> sd_mps2;      ///< per-axis sd (0 when absent)
  bool has_samples = false;
  bool has_sd = false;
  std::size_t size() const { return up_B.size(); }
};

PoseTable read_pose_table(const std::string& path, const ReadOptions& options = {}, ReadReport* report = nullptr);
/// Calibration observations of a table (up_B set on each; sd and n where the table has them).
std::vector<calib::PoseObservation> observations_of(const PoseTable& table);

/// Median sample rate of a time series from its timestamps (0 for fewer than 2 samples).
double median_rate_hz(const std::vector<std::int64_t>& t_ns);

}  // namespace accelbench::study
