#include "accelbench/study/io/outputs.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/study/io/calibration_report.hpp"

namespace accelbench::study {

namespace {
std::vector<std::string> figure(const std::string& base) {
  return {base + ".png", base + ".svg", base + ".gp", base + ".dat"};
}
std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}
}  // namespace

const OutputKind& run_outputs() {
  static const OutputKind k{
      "run",
      std::vector<std::string>{"trials.csv", "summary.json", "run_input.json", ".work", "hist_*"} +
          figure("tilt"),
      {},
      false};
  return k;
}

const OutputKind& sweep_outputs() {
  static const OutputKind k{"sweep", {"sweep.csv", "sweep_*"}, {"points"}, true};
  return k;
}

const OutputKind& merge_outputs() {
  static const OutputKind k{"merge", {"trials.csv", "summary.json"}, {"slurm", "logs", "shards"}, false};
  return k;
}

const OutputKind& slurm_outputs() {
  static const OutputKind k{"slurm", {"slurm", "logs", "shards", "trials.csv", "summary.json"}, {}, true};
  return k;
}

OutputKind regress_outputs(const std::vector<std::string>& keys) {
  OutputKind k{"regress", {}, {}, true};
  for (const auto& key : keys) {  // names, not patterns: a '*' in a scenario name matches only itself
    std::string p;
    for (char c : key) {
      if (c == '*' || c == '?' || c == '[' || c == '\\') p += '\\';
      p += c;
    }
    k.outputs.push_back(p);
  }
  return k;
}

const OutputKind& simulate_outputs() {
  static const OutputKind k{
      "simulate",
      std::vector<std::string>{"imu.csv", "truth.csv", "injected.yaml", "schedule.csv", "scenario.json"} +
          figure("readings"),
      {},
      false};
  return k;
}

const OutputKind& calibrate_outputs() {
  static const OutputKind k = [] {
    OutputKind o{"calibrate",
                 std::vector<std::string>{"calibration.json"} + figure("intervals") + figure("residuals"),
                 {},
                 false};
    for (const auto& m : calib::extended_method_names()) {
      o.outputs.push_back(result_file_name(m));
      o.outputs.push_back(kalibr_file_name(m));
      o.outputs.push_back(imu_tk_file_name(m));
    }
    return o;
  }();
  return k;
}

const OutputKind& design_outputs() {
  static const OutputKind k{
      "design",
      std::vector<std::string>{"schedule.csv", "scenario.yaml", "design.json", "instructions.txt", "verify"} +
          figure("design_verify"),
      {},
      false};
  return k;
}

const OutputKind& tilt_outputs() {
  static const OutputKind k{"tilt", {"tilt.csv", "tilt.json"}, {}, false};
  return k;
}

const OutputKind& allan_outputs() {
  static const OutputKind k{
      "allan", std::vector<std::string>{"allan.csv", "allan.json"} + figure("allan"), {}, false};
  return k;
}

// ---------------------------------------------------------------------------------------------

namespace {

/// Lines of a file, read in blocks (never whole); -1 when it cannot be read.
long long count_lines(const std::string& path, long long* bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return -1;  // a FIFO or device: the reader says what it is
  }
  *bytes = static_cast<long long>(st.st_size);
  static thread_local char buf[1 << 16];
  long long lines = 0;
  char last = '\n';
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) break;
    for (const char* p = buf;
         (p = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(buf + n - p)))); ++p)
      ++lines;
    last = buf[n - 1];
  }
  ::close(fd);
  return lines + (last != '\n' ? 1 : 0);
}

// The readers stream (no whole-file text, no vector of lines; the two-thread EuRoC read maps
// and releases blocks as it copies them): what grows with the file is the parsed samples,
// 32 B a line (stamp + Vec3), which vector growth may double for a moment, and the clock
// statistics' 4-B step. Measured on the 10-million-line bench file (1.45 GB of EuRoC text):
// calibrate and allan peak at 354 MiB, 36 B a line over the process; 64 B a line bounds it.
constexpr double kBytesPerRow = 64;

double extra_bytes_per_row(const std::string& command) {
  if (command == "calibrate") return 16;  // interval membership and the plot's bucket (bounded)
  if (command == "apply") return 112;     // the gyro columns passed through, the corrected copy
  if (command == "allan") return 48;      // the longest static part, copied
  if (command == "tilt") return 48;       // the calibrated readings
  return 0;
}

}  // namespace

MemoryEstimate data_memory_estimate(const std::string& command, const std::vector<std::string>& files) {
  MemoryEstimate e;
  e.parts.push_back({"the process itself", 64.0 * 1024 * 1024});
  for (std::size_t i = 0; i < files.size(); ++i) {
    long long bytes = 0;
    const long long lines = count_lines(files[i], &bytes);
    if (lines < 0) continue;
    const double per_row = kBytesPerRow + (i == 0 ? extra_bytes_per_row(command) : 0.0);
    e.parts.push_back({fmt::format("'{}' ({} B): {} lines x {:g} B", files[i], bytes, lines, per_row),
                       per_row * static_cast<double>(lines)});
  }
  e.knobs = "split the record into shorter files";
  return e;
}

void check_data_memory(const std::string& command, const std::vector<std::string>& files,
                       const std::string& max_memory) {
  check_memory(command, data_memory_estimate(command, files), memory_limit(max_memory));
}

}  // namespace accelbench::study
