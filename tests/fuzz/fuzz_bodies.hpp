#pragma once
// The bodies of the libFuzzer targets, shared with the regression test that replays the
// committed corpus and crash inputs (tests/app/test_fuzz_regressions.cpp) in every build.
//
// Contract under test: every input either gives a value or throws accelbench::Error.
// Only accelbench::Error is caught here: any other exception escapes, and libFuzzer (or
// gtest) reports it as a crash, as do sanitizer reports, aborts and hangs.
#include <sys/mman.h>
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "accelbench/model/types.hpp"
#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/scenario/draws.hpp"
#include "accelbench/study/scenario/key_path.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/scenario/sweep_grid.hpp"

namespace accelbench::fuzz {

/// Splits "text\n%%set\nexpr1\nexpr2..." into the text and the --set expressions after the marker.
inline std::string split_overrides(std::string_view input, std::vector<std::string>& overrides) {
  constexpr std::string_view marker = "\n%%set\n";
  const std::size_t at = input.find(marker);
  if (at == std::string_view::npos) return std::string(input);
  std::string_view rest = input.substr(at + marker.size());
  while (!rest.empty()) {
    const std::size_t nl = rest.find('\n');
    overrides.emplace_back(rest.substr(0, nl));
    if (nl == std::string_view::npos) break;
    rest = rest.substr(nl + 1);
  }
  return std::string(input.substr(0, at));
}

/// Scenario text (optionally followed by "\n%%set\n" and one --set expression per line).
inline void scenario_one(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> overrides;
  const std::string text = split_overrides({reinterpret_cast<const char*>(data), size}, overrides);
  try {
    const study::Scenario s = study::load_scenario_text(text, "fuzz.yaml", overrides);
    // A loaded scenario is valid: drawing a trial's sensor must not fail.
    (void)study::sensor_for_trial(s, 0);
  } catch (const Error&) {
  }
}

/// A memory file the readers open by path (/proc/self/fd/N): no disk traffic per input.
class MemFile {
 public:
  MemFile() : fd_(::memfd_create("accelbench-fuzz", 0)) {
    if (fd_ < 0) throw std::runtime_error("memfd_create failed");
    path_ = "/proc/self/fd/" + std::to_string(fd_);
  }
  ~MemFile() { ::close(fd_); }
  MemFile(const MemFile&) = delete;
  MemFile& operator=(const MemFile&) = delete;
  const std::string& write(const char* data, std::size_t size) {
    if (::ftruncate(fd_, 0) != 0) throw std::runtime_error("ftruncate failed");
    std::size_t done = 0;
    while (done < size) {
      const ssize_t n = ::pwrite(fd_, data + done, size - done, static_cast<off_t>(done));
      if (n <= 0) throw std::runtime_error("pwrite failed");
      done += static_cast<std::size_t>(n);
    }
    return path_;
  }

 private:
  int fd_;
  std::string path_;
};

/// First byte: format (bits 0-1: euroc, imutk, table, detect), skip_bad_lines (bit 2),
/// readings in g (bit 3), in counts (bit 4, over g), --rate 50 (bit 5), bursty stamps re-timed
/// and the gyro columns kept (bit 6). The rest: the file's content.
inline void readers_one(const std::uint8_t* data, std::size_t size) {
  static MemFile file;
  if (size == 0) return;
  const std::uint8_t mode = data[0];
  const std::string& path = file.write(reinterpret_cast<const char*>(data + 1), size - 1);
  study::ReadOptions options = study::read_options_for((mode & 16) != 0  ? "counts"
                                                       : (mode & 8) != 0 ? "g"
                                                                         : "mps2");
  options.skip_bad_lines = (mode & 4) != 0;
  options.rate_hz = (mode & 32) != 0 ? 50.0 : 0.0;
  options.retime_bursty = options.keep_gyro = (mode & 64) != 0;
  try {
    study::DataFormat format = study::DataFormat::euroc;
    switch (mode & 3) {
      case 0:
        format = study::DataFormat::euroc;
        break;
      case 1:
        format = study::DataFormat::imutk;
        break;
      case 2:
        format = study::DataFormat::table;
        break;
      default:
        format = study::detect_data_format(path);
        break;
    }
    study::ReadReport report;
    if (format == study::DataFormat::table) {
      const study::PoseTable table = study::read_pose_table(path, options, &report);
      const auto obs = study::observations_of(table);
      if (obs.size() != table.size()) throw std::logic_error("observations_of lost rows");
      for (std::size_t i = 0; i < table.size(); ++i)
        if (!table.up_B[i].allFinite() || !table.mean_mps2[i].allFinite() || !table.sd_mps2[i].allFinite())
          throw std::logic_error("read_pose_table accepted a non-finite value");
      if (table.has_sd)
        for (const Vec3& sd : table.sd_mps2)
          if (!(sd.minCoeff() > 0)) throw std::logic_error("read_pose_table accepted an sd <= 0");
    } else {
      const study::Recording rec = study::read_recording(path, format, options);
      const model::Readings& r = rec.readings;
      report = rec.report;
      if (r.size() == 0) throw std::logic_error("reader returned no rows without an error");
      if (r.t_ns.size() != r.size()) throw std::logic_error("timestamps and readings differ in count");
      for (std::size_t i = 1; i < r.t_ns.size(); ++i)
        if (r.t_ns[i] <= r.t_ns[i - 1]) throw std::logic_error("reader accepted non-increasing timestamps");
      for (const Vec3& y : r.y_mps2)
        if (!y.allFinite() || y.cwiseAbs().maxCoeff() > study::kMaxReadingMagnitude)
          throw std::logic_error("reader accepted a non-finite or out-of-range reading");
      if (!std::isfinite(r.sample_rate_hz)) throw std::logic_error("non-finite sample rate");
      if (options.keep_gyro && format == study::DataFormat::euroc && rec.gyro_radps.size() != r.size())
        throw std::logic_error("gyro columns lost rows");
      const study::ClockStats& c = rec.clock;
      if (c.stamps != r.size() || !std::isfinite(c.mean_rate_hz) || !std::isfinite(c.jitter_s) ||
          !(c.burst_fraction >= 0 && c.burst_fraction <= 1))
        throw std::logic_error("clock statistics inconsistent with the readings");
      (void)study::clock_json(c).dump();
    }
    if (report.skipped > 0 && !options.skip_bad_lines)
      throw std::logic_error("lines skipped without skip_bad_lines");
  } catch (const Error&) {
  }
}

/// First byte: what to parse (mod 4): a --set expression; a --vary expression (and its values);
/// several --vary lines into a grid and its overrides; a --set expression applied to a small
/// valid scenario. The rest: the expression text (one per line for the grid).
inline void expressions_one(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return;
  const std::uint8_t mode = data[0];
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    switch (mode % 4) {
      case 0: {
        const study::SetOverride o = study::parse_set_override(text);
        if (study::key_path_string(o.elements) != o.path) throw std::logic_error("path not canonical");
        break;
      }
      case 1: {
        const study::VaryAxis axis = study::parse_vary(text);
        const std::vector<double> v = axis.values();
        if (v.size() != static_cast<std::size_t>(axis.steps))
          throw std::logic_error("values() size != steps");
        for (double x : v)
          if (!std::isfinite(x)) throw std::logic_error("parse_vary gave a non-finite grid value");
        break;
      }
      case 2: {
        std::vector<study::VaryAxis> axes;
        std::istringstream in(text);
        std::string line;
        while (std::getline(in, line) && axes.size() < 4) axes.push_back(study::parse_vary(line));
        const auto grid = study::make_grid(axes);
        // The overrides of a point must parse back as --set expressions.
        if (!grid.empty())
          for (const std::string& o : grid.front().overrides(axes)) (void)study::parse_set_override(o);
        break;
      }
      default: {
        static const std::string base =
            "name: fuzz\nseed: 1\nschedule: {preset: six_position, dwell_s: 2.0, transition_s: 1.0}\n"
            "sensor: {sample_rate_hz: 100, noise: {noise_density_ug_rthz: 100}}\n"
            "calibration: {methods: [known_pose]}\nmontecarlo: {trials: 2}\n";
        std::vector<std::string> overrides;
        std::istringstream in(text);
        std::string line;
        while (std::getline(in, line) && overrides.size() < 4) overrides.push_back(line);
        (void)study::load_scenario_text(base, "fuzz_base.yaml", overrides);
        break;
      }
    }
  } catch (const Error&) {
  }
}

}  // namespace accelbench::fuzz
