#pragma once
// Readers of recorded accelerometer data (exact layouts in docs/formats.md):
//
//   euroc   imu0/data.csv: "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],
//           w_RS_S_z [rad s^-1],a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]";
//           7 comma-separated columns, integer ns timestamps; the gyro columns are checked and
//           kept only when asked (ReadOptions::keep_gyro: `apply` passes them through).
//   imutk   imu_tk's text: "t ax ay az" per line, t in seconds, space/tab or comma separated;
//           an optional fifth column is the sensor temperature in °C (then on every row);
//           lines starting with '#' or '%' are comments.
//   table   the source paper's form: header naming columns gx,gy,gz,x,y,z (+ optional n,
//           sd_x,sd_y,sd_z), one row per pose: gravity direction in body axes (unit vector) and
//           the mean readings.
//
// Every reader streams: the file is read line by line through a fixed buffer straight into the
// arrays (reserved from the file size), so memory is about the readings themselves. A long EuRoC
// file is read in two halves at once (ReadOptions::two_thread_min_bytes). A UTF-8
// byte-order mark at the start of a file is skipped; CR LF line ends are accepted.
//
// Units of the acceleration columns (--units): mps2 (m/s², the default), g (× 9.80665 on
// reading) or counts (raw numbers, kept as they are: a calibration then maps counts, M in counts
// per m/s² and the bias in counts). What the numbers are once read is a ReadingsUnit, and every
// output labels them with unit_label().
//
// Malformed data (non-numeric field, wrong column count, non-increasing timestamps, NaN,
// infinity, a number out of range) is an Error naming the file, the line and the field; field
// text is quoted through an escaping excerpt (no raw bytes of a binary file). With
// skip_bad_lines such lines are skipped instead and counted in ReadReport (the caller reports
// the count). A directory, a missing file and a file that is not text are errors naming it.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/model/readings.hpp"
#include "accelbench/study/io/clock.hpp"

namespace accelbench::study {

enum class DataFormat { euroc, imutk, table };

/// "euroc", "imutk" or "table"; Error lists the accepted names otherwise.
DataFormat parse_data_format(const std::string& name);
const char* to_string(DataFormat f);
/// The format of a file from its first non-comment line: "#timestamp" header or 7 columns:
/// euroc; a header with gx: table; 4 numeric columns: imutk. Error when it cannot tell.
DataFormat detect_data_format(const std::string& path);

/// What the acceleration numbers are once read.
enum class ReadingsUnit { mps2, counts };
/// "m/s^2" or "counts": the label of readings, biases and residuals in every output.
const char* unit_label(ReadingsUnit unit);
/// The inverse of unit_label ("m/s^2", also "mps2"; "counts"); Error otherwise.
ReadingsUnit parse_readings_unit(const std::string& label);

/// The --units of a file: how its acceleration columns are read.
struct InputUnits {
  std::string name = "mps2";  ///< canonical: "mps2", "g" or "counts"
  double scale = 1.0;         ///< multiplier on reading (9.80665 for g)
  ReadingsUnit unit = ReadingsUnit::mps2;
};
/// "mps2" (or "m/s^2", "m/s2"), "g", "counts"; Error listing them otherwise.
InputUnits parse_input_units(const std::string& name);
/// "g" -> 9.80665 (standard gravity), "mps2" (or "m/s^2") -> 1. Error otherwise (counts have no
/// scale to m/s²: parse_input_units).
double unit_scale_mps2(const std::string& units);

/// The largest magnitude a reading may have in its stored unit: beyond it sums of squares over a
/// record overflow or lose every digit, and no sensor reads it (a 40-bit ADC stays below).
inline constexpr double kMaxReadingMagnitude = 1e12;

struct ReadOptions {
  double unit_mps2 = 1.0;  ///< the readings' unit in m/s² (1 for m/s², 9.80665 for g; 1 for counts)
  ReadingsUnit unit = ReadingsUnit::mps2;  ///< what the numbers are once read
  bool skip_bad_lines = false;             ///< skip malformed lines (counted) instead of failing
  /// > 0: the file's stamps are replaced by first + k / rate_hz (retime_uniform); they may then
  /// repeat or go back (their statistics are still reported in Recording::clock).
  double rate_hz = 0.0;
  /// Bursty stamps (ClockStats::bursty) replaced by a uniform grid at their mean rate, for the
  /// static-interval detector, whose windows and gap test read the stamps.
  bool retime_bursty = false;
  bool keep_gyro = false;  ///< EuRoC: keep the gyro columns in Recording::gyro_radps
  /// EuRoC files at least this long are read in two halves at once (two threads; the same
  /// readings, messages and counts as one thread); 0: always one thread.
  std::uint64_t two_thread_min_bytes = std::uint64_t{64} << 20;
};
/// ReadOptions for --units (parse_input_units) and --skip-bad-lines.
ReadOptions read_options_for(const std::string& units, bool skip_bad_lines = false);

struct ReadReport {
  std::size_t data_lines = 0;              ///< lines holding data (not header or comment)
  std::size_t rows = 0;                    ///< rows accepted
  std::size_t skipped = 0;                 ///< malformed lines skipped (only with skip_bad_lines)
  std::vector<std::string> first_skipped;  ///< messages of the first few skipped lines
};

/// How the stamps of a Recording came to be.
enum class Timing { file, rate_option, bursty_retimed };
/// "file", "rate_option", "bursty_retimed".
const char* to_string(Timing t);

/// A time series as read, with what the writers need to know about it.
struct Recording {
  model::Readings readings;  ///< stamps as used (re-timed unless timing == file)
  ReadingsUnit unit = ReadingsUnit::mps2;
  ClockStats clock;  ///< of the file's own stamps, before any re-timing
  Timing timing = Timing::file;
  std::vector<Vec3> gyro_radps;  ///< with keep_gyro and EuRoC data: the gyro columns (else empty)
  ReadReport report;
  bool has_temperature = false;  ///< imu_tk with the temperature column: readings.temperature_c is filled
};

/// euroc or imutk (a table holds no time series: Error). sample_rate_hz = clock.sample_rate_hz()
/// (the rate option when given).
Recording read_recording(const std::string& path, DataFormat format, const ReadOptions& options = {});

model::Readings read_euroc(const std::string& path, const ReadOptions& options = {},
                           ReadReport* report = nullptr);
model::Readings read_imutk(const std::string& path, const ReadOptions& options = {},
                           ReadReport* report = nullptr);
/// euroc or imutk (a table holds no time series: Error).
model::Readings read_readings(const std::string& path, DataFormat format, const ReadOptions& options = {},
                              ReadReport* report = nullptr);

struct PoseTable {
  std::vector<Vec3> up_B;       ///< unit gravity-reaction direction, body axes
  std::vector<Vec3> mean_mps2;  ///< mean readings, m/s² (counts with ReadingsUnit::counts)
  std::vector<double> samples;  ///< n per row (0 when the column is absent)
  std::vector<Vec3> sd_mps2;    ///< per-axis sd (0 when absent; > 0 when present)
  bool has_samples = false;
  bool has_sd = false;
  std::size_t size() const { return up_B.size(); }
};

PoseTable read_pose_table(const std::string& path, const ReadOptions& options = {},
                          ReadReport* report = nullptr);
/// Calibration observations of a table (up_B set on each; sd and n where the table has them).
std::vector<calib::PoseObservation> observations_of(const PoseTable& table);

}  // namespace accelbench::study
