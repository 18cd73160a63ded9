#pragma once
// What every command that reads a recorded file takes: --data, --format, --units (mps2, g,
// counts), --skip-bad-lines, and for time series --rate (stamps replaced by index/rate) and
// --keep-stamps (bursty stamps not re-timed); and what it prints about the file it read (lines
// skipped, the clock of its stamps and any warning).
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <string>

#include "accelbench/study/io/clock.hpp"
#include "accelbench/study/io/readings.hpp"

namespace accelbench::app {

struct DataInput {
  std::string data, format, units = "mps2";
  bool skip_bad_lines = false;
  double rate_hz = 0.0;
  bool keep_stamps = false;

  /// --units, --skip-bad-lines (every command) and --rate, --keep-stamps (time series).
  /// retimes: the command detects static intervals, so bursty stamps are re-timed by default.
  void add_options(CLI::App* sub, bool time_series_only, bool retimes) {
    sub->add_option("--format,-f", format,
                    time_series_only ? "euroc | imutk (default: detected)"
                                     : "euroc | imutk | table (default: detected from the file)");
    sub->add_option("--units", units,
                    "unit of the readings in the file: mps2 | g | counts (raw numbers, kept as they are: the "
                    "calibration then maps counts; default mps2)");
    sub->add_option(
           "--rate", rate_hz,
           "replace the file's timestamps by first + index/RATE (Hz): for stamps that repeat, go back "
           "or come in bursts")
        ->check(CLI::Range(1e-9, 1e9));
    if (retimes)
      sub->add_flag(
          "--keep-stamps", keep_stamps,
          "keep bursty stamps as they are (by default they are re-timed to a uniform grid at their mean "
          "rate before static-interval detection)");
    sub->add_flag("--skip-bad-lines", skip_bad_lines,
                  "skip malformed data lines (their count is reported) instead of failing");
  }

  /// --format, or detected from the file when not given.
  study::DataFormat resolved_format() const {
    return format.empty() ? study::detect_data_format(data) : study::parse_data_format(format);
  }
  study::ReadOptions read_options() const {
    study::ReadOptions r = study::read_options_for(units, skip_bad_lines);
    r.rate_hz = rate_hz;
    return r;
  }
  study::InputUnits input_units() const { return study::parse_input_units(units); }
  /// A EuRoC or imu_tk file (a pose table has none). retime_bursty: unless --keep-stamps.
  study::Recording read_recording(bool retime_bursty, bool keep_gyro = false) const {
    study::ReadOptions o = read_options();
    o.retime_bursty = retime_bursty && !keep_stamps;
    o.keep_gyro = keep_gyro;
    return study::read_recording(data, resolved_format(), o);
  }
  /// A companion file's option: `given` if set, else `name` beside the data if it is there, else "".
  std::string given_or_beside(const std::string& given, const std::string& name) const {
    if (!given.empty()) return given;
    const std::filesystem::path beside = std::filesystem::path(data).parent_path() / name;
    return std::filesystem::exists(beside) ? beside.string() : std::string();
  }
};

/// Lines skipped (nothing is skipped silently).
inline void print_skipped(const std::string& data, const study::ReadReport& rep) {
  if (rep.skipped > 0)
    fmt::print("skipped {} malformed line(s) of {} (--skip-bad-lines); first: {}\n", rep.skipped, data,
               rep.first_skipped.front());
}

/// The clock of the file's stamps, its warnings (stderr) and what was done about the stamps.
inline void print_clock(const char* command, const study::Recording& rec) {
  fmt::print("clock: {}\n", study::clock_summary(rec.clock));
  std::fflush(stdout);  // the warnings (stderr) after the line they qualify
  for (const std::string& w : rec.clock.warnings())
    fmt::print(stderr, "accelbench {}: warning: the stamps are not a clean sampling clock: {}\n", command, w);
  if (rec.timing == study::Timing::rate_option)
    fmt::print("stamps replaced by first + index/rate at {:.6g} Hz (--rate)\n", rec.readings.sample_rate_hz);
  else if (rec.timing == study::Timing::bursty_retimed)
    fmt::print(
        "bursty stamps re-timed to a uniform grid at their mean rate {:.6g} Hz before static-interval "
        "detection (interval times are on that grid; --keep-stamps keeps the file's stamps, --rate HZ sets "
        "the rate)\n",
        rec.readings.sample_rate_hz);
}

inline void print_read_notes(const char* command, const std::string& data, const study::Recording& rec) {
  print_skipped(data, rec.report);
  print_clock(command, rec);
}

}  // namespace accelbench::app
