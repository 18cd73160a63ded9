#include "accelbench/study/io/readings.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <optional>

#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/text.hpp"

namespace accelbench::study {
namespace {

struct Line {
  std::size_t number;  // 1-based
  std::string text;
};

std::vector<Line> split_lines(const std::string& content) {
  std::vector<Line> lines;
  std::size_t start = 0, n = 1;
  while (start <= content.size()) {
    std::size_t end = content.find('\n', start);
    if (end == std::string::npos) end = content.size();
    std::string l = content.substr(start, end - start);
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back({n++, std::move(l)});
    if (end == content.size()) break;
    start = end + 1;
  }
  return lines;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

bool blank(const std::string& s) { return trim(s).empty(); }

std::vector<std::string> split_fields(const std::string& s, bool commas_only) {
  std::vector<std::string> f;
  if (commas_only) {
    std::size_t start = 0;
    while (true) {
      const std::size_t c = s.find(',', start);
      f.push_back(trim(s.substr(start, c == std::string::npos ? std::string::npos : c - start)));
      if (c == std::string::npos) break;
      start = c + 1;
    }
    return f;
  }
  // whitespace and/or commas as separators (imu_tk, tables without commas)
  std::string cur;
  bool have = false, after_comma = false;
  for (char ch : s) {
    if (ch == ',') {
      if (!have && after_comma) f.push_back("");  // ",," is an empty field
      if (have) f.push_back(cur);
      cur.clear();
      have = false;
      after_comma = true;
    } else if (ch == ' ' || ch == '\t') {
      if (have) {
        f.push_back(cur);
        cur.clear();
        have = false;
        after_comma = false;
      }
    } else {
      cur += ch;
      have = true;
    }
  }
  if (have) f.push_back(cur);
  return f;
}

/// A malformed line: thrown unless skipping.
struct BadLine {
  std::string message;
};

double parse_double(const std::string& path, const Line& line, std::size_t col, const std::string& name, const std::string& field) {
  if (field.empty()) throw BadLine{path + ":" + std::to_string(line.number) + ": field " + std::to_string(col + 1) + " (" + name + ") is empty"};
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(field.c_str(), &end);
  if (end != field.c_str() + field.size())
    throw BadLine{path + ":" + std::to_string(line.number) + ": field " + std::to_string(col + 1) + " (" + name + ") is not a number: '" + field + "'"};
  if (!std::isfinite(v))
    throw BadLine{path + ":" + std::to_string(line.number) + ": field " + std::to_string(col + 1) + " (" + name + ") is not finite: '" + field + "'"};
  return v;
}

std::int64_t parse_int64(const std::string& path, const Line& line, std::size_t col, const std::string& name, const std::string& field) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(field.c_str(), &end, 10);
  if (field.empty() || end != field.c_str() + field.size() || errno == ERANGE)
    throw BadLine{path + ":" + std::to_string(line.number) + ": field " + std::to_string(col + 1) + " (" + name +
                  ") is not an integer nanosecond timestamp: '" + field + "'"};
  return v;
}

/// A reading finite in its file's unit can overflow in m/s² (1e308 g).
void check_scaled(const std::string& path, const Line& line, const Vec3& v_mps2) {
  if (!v_mps2.allFinite())
    throw BadLine{path + ":" + std::to_string(line.number) + ": a value is out of range once converted to m/s^2"};
}

void note_skip(ReadReport& rep, const std::string& msg) {
  ++rep.skipped;
  if (rep.first_skipped.size() < 5) rep.first_skipped.push_back(msg);
}

const char* kEurocNames[7] = {"#timestamp [ns]", "w_RS_S_x [rad s^-1]", "w_RS_S_y [rad s^-1]", "w_RS_S_z [rad s^-1]",
                              "a_RS_S_x [m s^-2]",  "a_RS_S_y [m s^-2]",    "a_RS_S_z [m s^-2]"};

void finish_readings(const std::string& path, model::Readings& r) {
  if (r.size() == 0) throw Error(path + ": no data rows");
  r.sample_rate_hz = median_rate_hz(r.t_ns);
}

}  // namespace

DataFormat parse_data_format(const std::string& name) {
  if (name == "euroc") return DataFormat::euroc;
  if (name == "imutk" || name == "imu_tk") return DataFormat::imutk;
  if (name == "table") return DataFormat::table;
  const std::string near = nearest_key(name, {"euroc", "imutk", "table"});
  throw Error("unknown data format '" + name + "': expected euroc, imutk or table" + (near.empty() ? "" : "; did you mean '" + near + "'?"));
}

const char* to_string(DataFormat f) {
  switch (f) {
    case DataFormat::euroc: return "euroc";
    case DataFormat::imutk: return "imutk";
    case DataFormat::table: return "table";
  }
  return "?";
}

double unit_scale_mps2(const std::string& u) {
  if (u == "g") return units::kStandardGravity_mps2;
  if (u == "mps2" || u == "m/s^2" || u == "m/s2") return 1.0;
  throw Error("unknown unit '" + u + "': expected g or mps2");
}

double median_rate_hz(const std::vector<std::int64_t>& t_ns) {
  if (t_ns.size() < 2) return 0.0;
  // Steps as unsigned: t_ns increases, but its span may exceed the int64 range (e.g. -9e18 to 9e18).
  std::vector<std::uint64_t> d(t_ns.size() - 1);
  for (std::size_t i = 1; i < t_ns.size(); ++i)
    d[i - 1] = static_cast<std::uint64_t>(t_ns[i]) - static_cast<std::uint64_t>(t_ns[i - 1]);
  std::nth_element(d.begin(), d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2), d.end());
  const double dt = static_cast<double>(d[d.size() / 2]);
  return dt > 0 ? 1e9 / dt : 0.0;
}

DataFormat detect_data_format(const std::string& path) {
  const auto lines = split_lines(read_file(path));
  for (const auto& l : lines) {
    const std::string t = trim(l.text);
    if (t.empty()) continue;
    if (t.rfind("#timestamp", 0) == 0) return DataFormat::euroc;
    if (t[0] == '#' || t[0] == '%') continue;
    const auto f = split_fields(t, false);
    for (const auto& x : f)
      if (x == "gx") return DataFormat::table;
    if (f.size() == 7) return DataFormat::euroc;
    if (f.size() == 4) return DataFormat::imutk;
    throw Error(path + ":" + std::to_string(l.number) + ": cannot tell the data format from this line (" + std::to_string(f.size()) +
                " fields); give --format euroc|imutk|table");
  }
  throw Error(path + ": empty file, no data");
}

model::Readings read_euroc(const std::string& path, const ReadOptions& opt, ReadReport* report) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = ReadReport{};
  model::Readings r;
  std::size_t prev_line = 0;
  for (const Line& line : split_lines(read_file(path))) {
    if (blank(line.text)) continue;
    if (trim(line.text)[0] == '#') continue;  // the header (and comments)
    ++rep.data_lines;
    try {
      const auto f = split_fields(line.text, true);
      if (f.size() != 7)
        throw BadLine{path + ":" + std::to_string(line.number) + ": expected 7 comma-separated fields (EuRoC imu0/data.csv: " +
                      "#timestamp [ns],w_RS_S_x..z [rad s^-1],a_RS_S_x..z [m s^-2]), got " + std::to_string(f.size())};
      const std::int64_t t = parse_int64(path, line, 0, kEurocNames[0], f[0]);
      Vec3 a;
      for (int i = 1; i < 4; ++i) parse_double(path, line, static_cast<std::size_t>(i), kEurocNames[i], f[static_cast<std::size_t>(i)]);
      for (int i = 0; i < 3; ++i)
        a(i) = parse_double(path, line, static_cast<std::size_t>(4 + i), kEurocNames[4 + i], f[static_cast<std::size_t>(4 + i)]) * opt.unit_mps2;
      check_scaled(path, line, a);
      if (!r.t_ns.empty() && t <= r.t_ns.back())
        throw BadLine{path + ":" + std::to_string(line.number) + ": timestamp " + std::to_string(t) + " ns is not after the previous one (" +
                      std::to_string(r.t_ns.back()) + " ns at line " + std::to_string(prev_line) + "): timestamps must increase"};
      r.t_ns.push_back(t);
      r.y_mps2.push_back(a);
      prev_line = line.number;
      ++rep.rows;
    } catch (const BadLine& b) {
      if (!opt.skip_bad_lines) throw Error(b.message);
      note_skip(rep, b.message);
    }
  }
  finish_readings(path, r);
  return r;
}

model::Readings read_imutk(const std::string& path, const ReadOptions& opt, ReadReport* report) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = ReadReport{};
  model::Readings r;
  std::size_t prev_line = 0;
  static const char* names[4] = {"t [s]", "ax", "ay", "az"};
  for (const Line& line : split_lines(read_file(path))) {
    const std::string t = trim(line.text);
    if (t.empty() || t[0] == '#' || t[0] == '%') continue;
    ++rep.data_lines;
    try {
      const auto f = split_fields(t, false);
      if (f.size() != 4)
        throw BadLine{path + ":" + std::to_string(line.number) + ": expected 4 fields (imu_tk: t ax ay az, t in seconds), got " +
                      std::to_string(f.size())};
      const double ts = parse_double(path, line, 0, names[0], f[0]);
      Vec3 a;
      for (int i = 0; i < 3; ++i)
        a(i) = parse_double(path, line, static_cast<std::size_t>(i + 1), names[i + 1], f[static_cast<std::size_t>(i + 1)]) * opt.unit_mps2;
      check_scaled(path, line, a);
      if (std::abs(ts) > 9e9) throw BadLine{path + ":" + std::to_string(line.number) + ": field 1 (t [s]) out of range: '" + f[0] + "'"};
      const std::int64_t t_ns = units::s_to_ns(ts);
      if (!r.t_ns.empty() && t_ns <= r.t_ns.back())
        throw BadLine{path + ":" + std::to_string(line.number) + ": time " + f[0] + " s is not after the previous one (line " +
                      std::to_string(prev_line) + "): timestamps must increase"};
      r.t_ns.push_back(t_ns);
      r.y_mps2.push_back(a);
      prev_line = line.number;
      ++rep.rows;
    } catch (const BadLine& b) {
      if (!opt.skip_bad_lines) throw Error(b.message);
      note_skip(rep, b.message);
    }
  }
  finish_readings(path, r);
  return r;
}

model::Readings read_readings(const std::string& path, DataFormat format, const ReadOptions& options, ReadReport* report) {
  switch (format) {
    case DataFormat::euroc: return read_euroc(path, options, report);
    case DataFormat::imutk: return read_imutk(path, options, report);
    case DataFormat::table: break;
  }
  throw Error(path + ": a pose table holds interval means, not a time series (this command needs euroc or imutk data)");
}

PoseTable read_pose_table(const std::string& path, const ReadOptions& opt, ReadReport* report) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = ReadReport{};
  const auto lines = split_lines(read_file(path));
  PoseTable tab;
  std::vector<std::string> header;
  bool commas = false;
  std::size_t header_line = 0;
  static const std::vector<std::string> known = {"gx", "gy", "gz", "x", "y", "z", "n", "sd_x", "sd_y", "sd_z"};
  std::vector<int> col_of(known.size(), -1);
  for (const Line& line : lines) {
    const std::string t = trim(line.text);
    if (t.empty() || t[0] == '%' || (t[0] == '#' && !header.empty())) continue;
    if (header.empty()) {
      if (t[0] == '#') continue;
      commas = t.find(',') != std::string::npos;
      header = split_fields(t, commas);
      header_line = line.number;
      for (std::size_t c = 0; c < header.size(); ++c) {
        const auto it = std::find(known.begin(), known.end(), header[c]);
        if (it == known.end()) {
          const std::string near = nearest_key(header[c], known);
          throw Error(path + ":" + std::to_string(line.number) + ": unknown column '" + header[c] +
                      "' in the pose table header (expected gx,gy,gz,x,y,z and optionally n,sd_x,sd_y,sd_z)" +
                      (near.empty() ? "" : "; did you mean '" + near + "'?"));
        }
        const std::size_t k = static_cast<std::size_t>(it - known.begin());
        if (col_of[k] >= 0) throw Error(path + ":" + std::to_string(line.number) + ": column '" + header[c] + "' appears twice");
        col_of[k] = static_cast<int>(c);
      }
      for (std::size_t k = 0; k < 6; ++k)
        if (col_of[k] < 0)
          throw Error(path + ":" + std::to_string(line.number) + ": the pose table header lacks column '" + known[k] +
                      "' (required: gx,gy,gz,x,y,z)");
      const int n_sd = int(col_of[7] >= 0) + int(col_of[8] >= 0) + int(col_of[9] >= 0);
      if (n_sd != 0 && n_sd != 3) throw Error(path + ":" + std::to_string(line.number) + ": give all of sd_x,sd_y,sd_z or none");
      tab.has_samples = col_of[6] >= 0;
      tab.has_sd = n_sd == 3;
      continue;
    }
    ++rep.data_lines;
    try {
      const auto f = split_fields(t, commas);
      if (f.size() != header.size())
        throw BadLine{path + ":" + std::to_string(line.number) + ": expected " + std::to_string(header.size()) + " fields (as the header at line " +
                      std::to_string(header_line) + "), got " + std::to_string(f.size())};
      auto get = [&](std::size_t k) {
        const std::size_t c = static_cast<std::size_t>(col_of[k]);
        return parse_double(path, line, c, known[k], f[c]);
      };
      const Vec3 g(get(0), get(1), get(2));
      if (std::abs(g.norm() - 1.0) > 0.01)
        throw BadLine{path + ":" + std::to_string(line.number) + ": gx,gy,gz = (" + f[static_cast<std::size_t>(col_of[0])] + ", " +
                      f[static_cast<std::size_t>(col_of[1])] + ", " + f[static_cast<std::size_t>(col_of[2])] +
                      ") is not a unit vector (norm " + std::to_string(g.norm()) + "): expected the gravity direction in body axes"};
      const Vec3 m(get(3) * opt.unit_mps2, get(4) * opt.unit_mps2, get(5) * opt.unit_mps2);
      double n = 0;
      if (tab.has_samples) {
        n = get(6);
        if (!(n >= 1) || n != std::floor(n))
          throw BadLine{path + ":" + std::to_string(line.number) + ": field n must be a positive whole sample count, got '" +
                        f[static_cast<std::size_t>(col_of[6])] + "'"};
      }
      Vec3 sd = Vec3::Zero();
      if (tab.has_sd) {
        sd = Vec3(get(7), get(8), get(9)) * opt.unit_mps2;
        for (int i = 0; i < 3; ++i)
          if (sd(i) < 0) throw BadLine{path + ":" + std::to_string(line.number) + ": field " + known[static_cast<std::size_t>(7 + i)] + " is negative"};
      }
      check_scaled(path, line, m);
      check_scaled(path, line, sd);
      tab.up_B.push_back(g.normalized());
      tab.mean_mps2.push_back(m);
      tab.samples.push_back(n);
      tab.sd_mps2.push_back(sd);
      ++rep.rows;
    } catch (const BadLine& b) {
      if (!opt.skip_bad_lines) throw Error(b.message);
      note_skip(rep, b.message);
    }
  }
  if (header.empty()) throw Error(path + ": empty pose table (expected a header gx,gy,gz,x,y,z and one row per pose)");
  if (tab.size() == 0) throw Error(path + ": the pose table has a header but no rows");
  return tab;
}

std::vector<calib::PoseObservation> observations_of(const PoseTable& t) {
  std::vector<calib::PoseObservation> obs(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    obs[i].mean_mps2 = t.mean_mps2[i];
    obs[i].sd_mps2 = t.has_sd ? t.sd_mps2[i] : Vec3::Zero();
    obs[i].samples = t.has_samples ? t.samples[i] : 0.0;
    obs[i].up_B = t.up_B[i];
  }
  return obs;
}

}  // namespace accelbench::study
