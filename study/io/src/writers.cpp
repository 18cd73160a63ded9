#include "accelbench/study/io/writers.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>

#include "accelbench/model/accelerometer.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "text_input.hpp"

namespace accelbench::study {
namespace {

// Enough digits to round-trip a double (shortest representation).
std::string shortest_num(double v) { return fmt::format("{}", v); }

double field_double(const std::string& path, std::size_t line, const std::string& name, std::string_view s) {
  double v = 0;
  if (detail::parse_number(s, v) != detail::NumberStatus::ok)
    throw Error(path + ":" + std::to_string(line) + ": field " + name + " is not a finite number: '" +
                detail::excerpt(s) + "'");
  return v;
}
std::int64_t field_int(const std::string& path, std::size_t line, const std::string& name,
                       std::string_view s) {
  std::int64_t v = 0;
  if (detail::parse_integer(s, v) != detail::NumberStatus::ok)
    throw Error(path + ":" + std::to_string(line) + ": field " + name + " is not an integer: '" +
                detail::excerpt(s) + "'");
  return v;
}

/// Lines of a CSV with an exact header, streamed; calls row(line_number, fields, names) for each
/// data row.
template <class F>
void read_csv_with_header(const std::string& path, const std::string& header, F&& row) {
  detail::LineReader in(path);
  std::vector<std::string_view> want_views;
  detail::split_fields(header, true, want_views);
  const std::vector<std::string> want(want_views.begin(), want_views.end());
  std::vector<std::string_view> f;
  std::string_view line;
  bool have_header = false;
  while (in.next(line)) {
    if (line.find_first_not_of(" \t") == std::string_view::npos) continue;
    detail::split_fields(line, true, f);
    const std::size_t n = in.line_number();
    if (!have_header) {
      if (!std::equal(f.begin(), f.end(), want.begin(), want.end()))
        throw Error(path + ":" + std::to_string(n) + ": expected the header '" + header + "'");
      have_header = true;
      continue;
    }
    if (f.size() != want.size())
      throw Error(path + ":" + std::to_string(n) + ": expected " + std::to_string(want.size()) +
                  " fields, got " + std::to_string(f.size()));
    row(n, f, want);
  }
  if (!have_header) throw Error(path + ": empty file (expected the header '" + header + "')");
}

/// A file written through a buffer to a temporary beside it, fsynced and renamed over the final
/// name (write_file_atomic's guarantee, without holding the whole text).
class StreamedFile {
 public:
  explicit StreamedFile(const std::string& path) : path_(path), tmp_(temp_path_for(path)) {
    if (path.empty()) throw Error("cannot write a file with an empty path");
    fd_ = ::open(tmp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd_ < 0) throw Error("cannot write '" + path + "': " + std::strerror(errno));
    buf_.reserve(kChunk + 4096);
  }
  ~StreamedFile() {
    if (fd_ >= 0) {
      ::close(fd_);
      std::remove(tmp_.c_str());
    }
  }
  StreamedFile(const StreamedFile&) = delete;
  StreamedFile& operator=(const StreamedFile&) = delete;
  fmt::memory_buffer& buffer() { return buf_; }
  void maybe_flush() {
    if (buf_.size() >= kChunk) flush();
  }
  void commit() {
    flush();
    if (::fsync(fd_) != 0) fail("fsync failed");
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) {
      const int err = errno;
      std::remove(tmp_.c_str());
      throw Error("cannot write '" + path_ + "': close failed: " + std::strerror(err));
    }
    commit_temp_file(tmp_, path_);
  }

 private:
  static constexpr std::size_t kChunk = std::size_t{1} << 20;
  [[noreturn]] void fail(const char* what) {
    const int err = errno;
    throw Error("cannot write '" + path_ + "': " + what + ": " + std::strerror(err));
  }
  void flush() {
    const char* p = buf_.data();
    std::size_t left = buf_.size();
    while (left > 0) {
      const ssize_t n = ::write(fd_, p, left);
      if (n < 0) {
        if (errno == EINTR) continue;
        fail("write failed");
      }
      p += n;
      left -= static_cast<std::size_t>(n);
    }
    buf_.clear();
  }
  std::string path_, tmp_;
  int fd_ = -1;
  fmt::memory_buffer buf_;
};

}  // namespace

std::string euroc_csv(const model::Readings& r, const std::vector<Vec3>* omega) {
  if (omega && omega->size() != r.size())
    throw Error("euroc_csv: gyro column count differs from the readings");
  std::string s = std::string(kEurocHeader) + "\n";
  s.reserve(s.size() + r.size() * 110);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const Vec3 w = omega ? (*omega)[k] : Vec3::Zero();
    const Vec3& a = r.y_mps2[k];
    s += fmt::format("{},{},{},{},{},{},{}\n", r.t_ns[k], shortest_num(w(0)), shortest_num(w(1)),
                     shortest_num(w(2)), shortest_num(a(0)), shortest_num(a(1)), shortest_num(a(2)));
  }
  return s;
}

void write_euroc_file(const std::string& path, const model::Readings& r, const std::vector<Vec3>* omega) {
  if (omega && omega->size() != r.size())
    throw Error("write_euroc_file: gyro column count differs from the readings");
  StreamedFile out(path);
  auto& b = out.buffer();
  fmt::format_to(std::back_inserter(b), "{}\n", kEurocHeader);
  for (std::size_t k = 0; k < r.size(); ++k) {
    const Vec3 w = omega ? (*omega)[k] : Vec3::Zero();
    const Vec3& a = r.y_mps2[k];
    // {} is the shortest text that reads back to the same double, as shortest_num() in euroc_csv
    fmt::format_to(std::back_inserter(b), "{},{},{},{},{},{},{}\n", r.t_ns[k], w(0), w(1), w(2), a(0), a(1),
                   a(2));
    out.maybe_flush();
  }
  out.commit();
}

std::vector<Vec3> ideal_rate_at_samples(const model::Readings& r, const sim::Trajectory& truth) {
  std::vector<Vec3> w(r.size(), Vec3::Zero());
  const auto& m = truth.motion;
  if (m.omega_B_radps.empty() || m.dt_ns <= 0) return w;
  const std::int64_t last = static_cast<std::int64_t>(m.omega_B_radps.size()) - 1;
  for (std::size_t k = 0; k < r.size(); ++k) {
    const std::int64_t d = r.t_ns[k] - m.t0_ns;
    std::int64_t i = (d + m.dt_ns / 2) / m.dt_ns;
    i = std::clamp<std::int64_t>(i, 0, last);
    w[k] = m.omega_B_radps[static_cast<std::size_t>(i)];
  }
  return w;
}

std::string truth_csv(const sim::Trajectory& t, const model::TemperatureProfile& temperature) {
  const auto& m = t.motion;
  const std::size_t n = m.size();
  if (t.q_WB.size() != n || t.pose.size() != n || t.is_static.size() != n || m.omega_B_radps.size() != n ||
      m.alpha_B_radps2.size() != n)
    throw Error("truth_csv: trajectory columns have different lengths");
  std::string s = std::string(kTruthHeader) + "\n";
  s.reserve(s.size() + n * 260);
  for (std::size_t k = 0; k < n; ++k) {
    const std::int64_t t_ns = m.t0_ns + static_cast<std::int64_t>(k) * m.dt_ns;
    const double theta = m.temperature_c.size() == n
                             ? m.temperature_c[k]
                             : model::temperature_at(temperature, units::ns_to_s(t_ns - m.t0_ns));
    const Quat& q = t.q_WB[k];
    const Vec3 &w = m.omega_B_radps[k], &a = m.alpha_B_radps2[k], &f = m.f_B_mps2[k];
    s += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}\n", t_ns, shortest_num(q.w()),
                     shortest_num(q.x()), shortest_num(q.y()), shortest_num(q.z()), shortest_num(w(0)),
                     shortest_num(w(1)), shortest_num(w(2)), shortest_num(a(0)), shortest_num(a(1)),
                     shortest_num(a(2)), shortest_num(f(0)), shortest_num(f(1)), shortest_num(f(2)),
                     shortest_num(theta), t.pose[k], int(t.is_static[k] != 0));
  }
  return s;
}

std::size_t TruthTable::nearest(std::int64_t t) const {
  const auto it = std::lower_bound(t_ns.begin(), t_ns.end(), t);
  if (it == t_ns.begin()) return 0;
  if (it == t_ns.end()) return t_ns.size() - 1;
  const std::size_t i = static_cast<std::size_t>(it - t_ns.begin());
  return (t_ns[i] - t) < (t - t_ns[i - 1]) ? i : i - 1;
}

TruthTable read_truth_csv(const std::string& path) {
  TruthTable tt;
  read_csv_with_header(
      path, kTruthHeader,
      [&](std::size_t line, const std::vector<std::string_view>& f, const std::vector<std::string>& names) {
        const std::int64_t t = field_int(path, line, names[0], f[0]);
        if (!tt.t_ns.empty() && t <= tt.t_ns.back())
          throw Error(path + ":" + std::to_string(line) + ": field t_ns: timestamps must increase (" +
                      detail::excerpt(f[0]) + " after " + std::to_string(tt.t_ns.back()) + ")");
        double v[13];
        for (int i = 0; i < 13; ++i)
          v[i] = field_double(path, line, names[static_cast<std::size_t>(1 + i)],
                              f[static_cast<std::size_t>(1 + i)]);
        tt.t_ns.push_back(t);
        tt.q_WB.push_back(Quat(v[0], v[1], v[2], v[3]).normalized());
        tt.f_B_mps2.push_back(Vec3(v[10], v[11], v[12]));
        tt.pose.push_back(static_cast<int>(field_int(path, line, names[15], f[15])));
        tt.is_static.push_back(static_cast<std::uint8_t>(field_int(path, line, names[16], f[16]) != 0));
      });
  if (tt.size() == 0) throw Error(path + ": no truth rows");
  return tt;
}

std::string schedule_csv(const sim::NominalSchedule& nominal) {
  std::string s = std::string(kScheduleHeader) + "\n";
  for (std::size_t k = 0; k < nominal.poses.size(); ++k) {
    const auto& p = nominal.poses[k];
    s += fmt::format("{},{},{},{},{},{},{},{},{},{}\n", k, shortest_num(p.up_B(0)), shortest_num(p.up_B(1)),
                     shortest_num(p.up_B(2)), shortest_num(p.q_WB.w()), shortest_num(p.q_WB.x()),
                     shortest_num(p.q_WB.y()), shortest_num(p.q_WB.z()), p.dwell_start_ns, p.dwell_end_ns);
  }
  return s;
}

std::vector<calib::NominalWindow> read_schedule_csv(const std::string& path) {
  std::vector<calib::NominalWindow> w;
  read_csv_with_header(
      path, kScheduleHeader,
      [&](std::size_t line, const std::vector<std::string_view>& f, const std::vector<std::string>& names) {
        calib::NominalWindow nw;
        nw.up_B = Vec3(field_double(path, line, names[1], f[1]), field_double(path, line, names[2], f[2]),
                       field_double(path, line, names[3], f[3]));
        if (std::abs(nw.up_B.norm() - 1.0) > 0.01)
          throw Error(path + ":" + std::to_string(line) +
                      ": fields up_x,up_y,up_z: not a unit vector (norm " + shortest_num(nw.up_B.norm()) +
                      ")");
        nw.up_B.normalize();
        nw.start_ns = field_int(path, line, names[8], f[8]);
        nw.end_ns = field_int(path, line, names[9], f[9]);
        if (nw.end_ns < nw.start_ns)
          throw Error(path + ":" + std::to_string(line) + ": field dwell_end_ns is before dwell_start_ns");
        w.push_back(nw);
      });
  if (w.empty()) throw Error(path + ": the schedule has no poses");
  return w;
}

std::vector<calib::NominalWindow> nominal_windows(const sim::NominalSchedule& nominal) {
  std::vector<calib::NominalWindow> w;
  w.reserve(nominal.poses.size());
  for (const auto& p : nominal.poses) w.push_back({p.up_B, p.dwell_start_ns, p.dwell_end_ns});
  return w;
}

}  // namespace accelbench::study
