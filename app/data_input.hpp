#pragma once
// What every command that reads a recorded file takes: --data, --format, --units, --skip-bad-lines.
#include <string>

#include "accelbench/model/readings.hpp"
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
};

}  // namespace accelbench::app
