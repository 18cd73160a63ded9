#pragma once
// What every command that reads a recorded file takes: --data, --format, --units, --skip-bad-lines.
#include <filesystem>
#include <string>

#include "accelbench/study/io/readings.hpp"

namespace accelbench::app {

struct DataInput {
  std::string data, format, units = "mps2";
  bool skip_bad_lines = false;

  /// --format, or detected from the file when not given.
  study::DataFormat resolved_format() const {
    return format.empty() ? study::detect_data_format(data) : study::parse_data_format(format);
  }
  study::ReadOptions read_options() const {
    study::ReadOptions r;
    r.unit_mps2 = study::unit_scale_mps2(units);
    r.skip_bad_lines = skip_bad_lines;
    return r;
  }
  /// The readings of a EuRoC or imu_tk file (a pose table has none).
  model::Readings read_readings(study::ReadReport* report = nullptr) const {
    return study::read_readings(data, resolved_format(), read_options(), report);
  }
  /// A companion file's option: `given` if set, else `name` beside the data if it is there, else "".
  std::string given_or_beside(const std::string& given, const std::string& name) const {
    if (!given.empty()) return given;
    const std::filesystem::path beside = std::filesystem::path(data).parent_path() / name;
    return std::filesystem::exists(beside) ? beside.string() : std::string();
  }
};

}  // namespace accelbench::app
