#include "accelbench/study/io/readings.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "accelbench/study/sys/text.hpp"
#include "readings_split.hpp"
#include "text_input.hpp"

namespace accelbench::study {
namespace {

using detail::excerpt;
using detail::LineReader;
using detail::NumberStatus;

/// A malformed line: thrown unless skipping.
struct BadLine {
  std::string message;
};

std::string where(const LineReader& in) { return in.path() + ":" + std::to_string(in.line_number()); }

std::string field_name(std::size_t col, std::string_view name) {
  return "field " + std::to_string(col + 1) + " (" + std::string(name) + ")";
}

double number_field(const LineReader& in, std::size_t col, std::string_view name, std::string_view field) {
  double v = 0;
  switch (detail::parse_number(field, v)) {
    case NumberStatus::ok:
      return v;
    case NumberStatus::empty:
      throw BadLine{where(in) + ": " + field_name(col, name) + " is empty"};
    case NumberStatus::overflow:
      throw BadLine{where(in) + ": " + field_name(col, name) +
                    " is out of range (beyond the largest double): '" + excerpt(field) + "'"};
    case NumberStatus::not_finite:
      throw BadLine{where(in) + ": " + field_name(col, name) + " is not finite: '" + excerpt(field) + "'"};
    case NumberStatus::not_a_number:
      break;
  }
  throw BadLine{where(in) + ": " + field_name(col, name) + " is not a number: '" + excerpt(field) + "'"};
}

/// A reading once scaled to its stored unit; out of range beyond kMaxReadingMagnitude (1e308 g
/// would be inf m/s²; 1e300 m/s² would overflow every sum of squares).
double reading_field(const LineReader& in, std::size_t col, std::string_view name, std::string_view field,
                     const ReadOptions& opt) {
  const double v = number_field(in, col, name, field) * opt.unit_mps2;
  if (!(std::abs(v) <= kMaxReadingMagnitude))
    throw BadLine{where(in) + ": " + field_name(col, name) + " is out of range: '" + excerpt(field) +
                  "' (a reading must be at most " + fmt::format("{:g}", kMaxReadingMagnitude) + " " +
                  unit_label(opt.unit) + " in magnitude once read" +
                  (opt.unit_mps2 != 1.0 ? ", here after the conversion to m/s^2)" : ")")};
  return v;
}

std::int64_t timestamp_field(const LineReader& in, std::size_t col, std::string_view name,
                             std::string_view field) {
  std::int64_t v = 0;
  if (detail::parse_integer(field, v) == NumberStatus::ok) return v;
  throw BadLine{where(in) + ": " + field_name(col, name) + " is not an integer nanosecond timestamp: '" +
                excerpt(field) + "'"};
}

void note_skip(ReadReport& rep, const std::string& msg) {
  ++rep.skipped;
  if (rep.first_skipped.size() < 5) rep.first_skipped.push_back(msg);
}

// string_view: passed per field, no strlen per call
constexpr std::string_view kEurocNames[7] = {
    "#timestamp [ns]",   "w_RS_S_x [rad s^-1]", "w_RS_S_y [rad s^-1]", "w_RS_S_z [rad s^-1]",
    "a_RS_S_x [m s^-2]", "a_RS_S_y [m s^-2]",   "a_RS_S_z [m s^-2]"};
constexpr std::string_view kImuTkNames[4] = {"t [s]", "ax", "ay", "az"};
constexpr const char* kRateHint = " (--rate HZ replaces the file's stamps by index/rate)";

bool comment_line(std::string_view t, DataFormat format) {
  return t[0] == '#' || (format != DataFormat::euroc && t[0] == '%');
}

/// One EuRoC line into the recording (the gyro columns checked, kept with keep_gyro).
void euroc_row(const LineReader& in, const std::vector<std::string_view>& f, const ReadOptions& opt,
               Recording& rec, std::size_t& prev_line) {
  if (f.size() != 7)
    throw BadLine{where(in) + ": expected 7 comma-separated fields (EuRoC imu0/data.csv: " +
                  "#timestamp [ns],w_RS_S_x..z [rad s^-1],a_RS_S_x..z [m s^-2]), got " +
                  std::to_string(f.size())};
  model::Readings& r = rec.readings;
  const std::int64_t t = timestamp_field(in, 0, kEurocNames[0], f[0]);
  Vec3 w, a;
  for (std::size_t i = 0; i < 3; ++i)
    w(static_cast<Eigen::Index>(i)) = number_field(in, 1 + i, kEurocNames[1 + i], f[1 + i]);
  for (std::size_t i = 0; i < 3; ++i)
    a(static_cast<Eigen::Index>(i)) = reading_field(in, 4 + i, kEurocNames[4 + i], f[4 + i], opt);
  if (!r.t_ns.empty() && t <= r.t_ns.back() && !(opt.rate_hz > 0))
    throw BadLine{where(in) + ": timestamp " + std::to_string(t) + " ns is not after the previous one (" +
                  std::to_string(r.t_ns.back()) + " ns at line " + std::to_string(prev_line) +
                  "): timestamps must increase" + kRateHint};
  r.t_ns.push_back(t);
  r.y_mps2.push_back(a);
  if (opt.keep_gyro) rec.gyro_radps.push_back(w);
  prev_line = in.line_number();
}

// The optional fifth imu_tk column: the sensor temperature, °C. The first data row decides
// whether the file has it; every row must then agree.
constexpr std::string_view kTemperatureName = "temperature [C]";

void imutk_row(const LineReader& in, const std::vector<std::string_view>& f, const ReadOptions& opt,
               Recording& rec, std::size_t& prev_line) {
  model::Readings& r = rec.readings;
  const bool first = r.t_ns.empty() && rec.report.rows == 0;
  if (first && f.size() == 5) rec.has_temperature = true;
  const std::size_t want = rec.has_temperature ? 5 : 4;
  if (f.size() != want)
    throw BadLine{where(in) + ": expected " + std::to_string(want) +
                  (rec.has_temperature
                       ? " fields (imu_tk with temperature: t ax ay az temperature_c, as the first "
                         "data row), got "
                       : " fields (imu_tk: t ax ay az, t in seconds; or 5 with a temperature "
                         "column from the first data row on), got ") +
                  std::to_string(f.size())};
  const double ts = number_field(in, 0, kImuTkNames[0], f[0]);
  Vec3 a;
  for (std::size_t i = 0; i < 3; ++i)
    a(static_cast<Eigen::Index>(i)) = reading_field(in, i + 1, kImuTkNames[i + 1], f[i + 1], opt);
  if (std::abs(ts) > 9e9)
    throw BadLine{where(in) + ": field 1 (t [s]) out of range: '" + excerpt(f[0]) + "'"};
  const std::int64_t t_ns = units::s_to_ns(ts);
  if (!r.t_ns.empty() && t_ns <= r.t_ns.back() && !(opt.rate_hz > 0))
    throw BadLine{where(in) + ": time " + excerpt(f[0]) + " s is not after the previous one (line " +
                  std::to_string(prev_line) + "): timestamps must increase" + kRateHint};
  double theta = 0.0;
  if (rec.has_temperature) {
    theta = number_field(in, 4, kTemperatureName, f[4]);
    if (!(theta >= -273.15 && theta <= 1000.0))
      throw BadLine{where(in) + ": " + field_name(4, kTemperatureName) + " = " + excerpt(f[4]) +
                    " is not a temperature in C (expected -273.15 to 1000)"};
  }
  r.t_ns.push_back(t_ns);
  r.y_mps2.push_back(a);
  if (rec.has_temperature) r.temperature_c.push_back(theta);
  prev_line = in.line_number();
}

}  // namespace

DataFormat parse_data_format(const std::string& name) {
  if (name == "euroc") return DataFormat::euroc;
  if (name == "imutk" || name == "imu_tk") return DataFormat::imutk;
  if (name == "table") return DataFormat::table;
  const std::string near = nearest_key(name, {"euroc", "imutk", "table"});
  throw Error("unknown data format '" + excerpt(name) + "': expected euroc, imutk or table" +
              (near.empty() ? "" : "; did you mean '" + near + "'?"));
}

const char* to_string(DataFormat f) {
  switch (f) {
    case DataFormat::euroc:
      return "euroc";
    case DataFormat::imutk:
      return "imutk";
    case DataFormat::table:
      return "table";
  }
  return "?";
}

const char* unit_label(ReadingsUnit u) { return u == ReadingsUnit::counts ? "counts" : "m/s^2"; }

ReadingsUnit parse_readings_unit(const std::string& label) {
  if (label == "m/s^2" || label == "mps2") return ReadingsUnit::mps2;
  if (label == "counts") return ReadingsUnit::counts;
  throw Error("unknown readings unit '" + excerpt(label) + "': expected m/s^2 or counts");
}

InputUnits parse_input_units(const std::string& u) {
  if (u == "g") return {"g", units::kStandardGravity_mps2, ReadingsUnit::mps2};
  if (u == "mps2" || u == "m/s^2" || u == "m/s2") return {"mps2", 1.0, ReadingsUnit::mps2};
  if (u == "counts") return {"counts", 1.0, ReadingsUnit::counts};
  const std::string near = nearest_key(u, {"g", "mps2", "counts"});
  throw Error("unknown unit '" + excerpt(u) + "': expected g, mps2 or counts" +
              (near.empty() ? "" : "; did you mean '" + near + "'?"));
}

double unit_scale_mps2(const std::string& u) {
  if (u == "counts") throw Error("unit 'counts' has no scale to m/s^2: counts are kept as they are");
  return parse_input_units(u).scale;
}

ReadOptions read_options_for(const std::string& units, bool skip_bad_lines) {
  const InputUnits in = parse_input_units(units);
  ReadOptions o;
  o.unit_mps2 = in.scale;
  o.unit = in.unit;
  o.skip_bad_lines = skip_bad_lines;
  return o;
}

const char* to_string(Timing t) {
  switch (t) {
    case Timing::file:
      return "file";
    case Timing::rate_option:
      return "rate_option";
    case Timing::bursty_retimed:
      return "bursty_retimed";
  }
  return "?";
}

DataFormat detect_data_format(const std::string& path) {
  LineReader in(path);
  std::vector<std::string_view> f;
  std::string_view line;
  while (in.next(line)) {
    const std::string_view t = detail::trim(line);
    if (t.empty()) continue;
    if (t.find('\0') != std::string_view::npos)
      throw Error(where(in) + ": this looks like a binary file, not text (a NUL byte in '" + excerpt(t) +
                  "'); expected EuRoC csv, imu_tk text or a pose table");
    if (t.rfind("#timestamp", 0) == 0) return DataFormat::euroc;
    if (t[0] == '#' || t[0] == '%') continue;
    detail::split_fields(t, false, f);
    for (const auto& x : f)
      if (x == "gx") return DataFormat::table;
    if (f.size() == 7) return DataFormat::euroc;
    if (f.size() == 4 || f.size() == 5) return DataFormat::imutk;
    throw Error(where(in) + ": cannot tell the data format from this line (" + std::to_string(f.size()) +
                " fields: '" + excerpt(t) + "'); give --format euroc|imutk|table");
  }
  throw Error(path + ": empty file, no data");
}

Recording read_recording(const std::string& path, DataFormat format, const ReadOptions& opt) {
  if (format == DataFormat::table)
    throw Error(
        path +
        ": a pose table holds interval means, not a time series (this command needs euroc or imutk data)");
  if (opt.rate_hz != 0.0 && !(opt.rate_hz > 0.0 && opt.rate_hz <= 1e9))
    throw Error(fmt::format("--rate {} Hz: expected a sample rate in (0, 1e9] Hz", opt.rate_hz));
  Recording rec;
  rec.unit = opt.unit;
  ReadReport& rep = rec.report;
  model::Readings& r = rec.readings;
  const bool euroc = format == DataFormat::euroc;
  ReadOptions o = opt;
  o.keep_gyro = opt.keep_gyro && euroc;
  // A long EuRoC file is read in two halves at once: the second on a thread of its own
  // (detail::TailPart), appended after the first when it read cleanly and its first stamp
  // follows the first half's last; else this thread reads it too, the one-thread way.
  const std::uint64_t cut =
      euroc && opt.two_thread_min_bytes > 0 ? detail::middle_line_start(path, opt.two_thread_min_bytes) : 0;
  std::unique_ptr<detail::TailPart> tail;
  if (cut > 0) tail = std::make_unique<detail::TailPart>(path, cut, o);
  LineReader in(path, 0, cut > 0 ? cut : UINT64_MAX, 0);
  const std::size_t cap = in.estimated_lines();
  r.t_ns.reserve(cap);
  r.y_mps2.reserve(cap);
  if (o.keep_gyro) rec.gyro_radps.reserve(cap);
  std::vector<std::string_view> f;
  std::size_t prev_line = 0;
  const auto read_lines = [&](LineReader& lines) {
    std::string_view line;
    while (lines.next(line)) {
      const std::string_view t = detail::trim(line);
      if (t.empty() || comment_line(t, format)) continue;  // EuRoC: the header (and comments)
      ++rep.data_lines;
      if (r.t_ns.size() == r.t_ns.capacity()) {
        // The first buffer's lines were shorter than the rest: grow to what the file holds at
        // the density read so far, not by doubling (a double-size copy at the end of a long file).
        const std::size_t more = lines.estimated_rows(r.t_ns.size());
        r.t_ns.reserve(more);
        r.y_mps2.reserve(more);
        if (o.keep_gyro) rec.gyro_radps.reserve(more);
      }
      try {
        if (euroc) {
          std::int64_t t_ns = 0;
          Vec3 w, a;
          if (detail::euroc_fast_row(t, o, r.t_ns.empty() ? nullptr : &r.t_ns.back(), t_ns, w, a)) {
            r.t_ns.push_back(t_ns);
            r.y_mps2.push_back(a);
            if (o.keep_gyro) rec.gyro_radps.push_back(w);
            prev_line = lines.line_number();
            ++rep.rows;
            continue;
          }
        }
        detail::split_fields(t, euroc, f);
        if (euroc)
          euroc_row(lines, f, o, rec, prev_line);
        else
          imutk_row(lines, f, o, rec, prev_line);
        ++rep.rows;
      } catch (const BadLine& b) {
        if (!opt.skip_bad_lines) throw Error(b.message);
        note_skip(rep, b.message);
      }
    }
  };
  read_lines(in);
  if (tail) {
    if (tail->finish() &&
        (tail->rows() == 0 || r.t_ns.empty() || opt.rate_hz > 0 || tail->first_t_ns() > r.t_ns.back())) {
      rep.data_lines += tail->data_lines();
      rep.rows += tail->rows();
      tail->move_into(rec);
    } else {
      tail.reset();
      LineReader rest(path, cut, UINT64_MAX, in.line_number());
      read_lines(rest);
    }
  }
  if (r.size() == 0)
    throw Error(path + ": no data rows" +
                (rep.skipped > 0 ? " (" + std::to_string(rep.skipped) +
                                       " malformed line(s) skipped; first: " + rep.first_skipped.front() + ")"
                                 : std::string()));
  rec.clock = clock_stats(r.t_ns);
  if (opt.rate_hz > 0) {
    retime_uniform(r.t_ns, opt.rate_hz);
    r.sample_rate_hz = opt.rate_hz;
    rec.timing = Timing::rate_option;
  } else {
    r.sample_rate_hz = rec.clock.sample_rate_hz();
    if (opt.retime_bursty && rec.clock.bursty() && rec.clock.mean_rate_hz > 0) {
      retime_uniform(r.t_ns, rec.clock.mean_rate_hz);
      rec.timing = Timing::bursty_retimed;
    }
  }
  return rec;
}

namespace {
model::Readings readings_of(const std::string& path, DataFormat format, const ReadOptions& opt,
                            ReadReport* report) {
  if (report) *report = ReadReport{};
  Recording rec = read_recording(path, format, opt);
  if (report) *report = std::move(rec.report);
  return std::move(rec.readings);
}
}  // namespace

model::Readings read_euroc(const std::string& path, const ReadOptions& opt, ReadReport* report) {
  return readings_of(path, DataFormat::euroc, opt, report);
}

model::Readings read_imutk(const std::string& path, const ReadOptions& opt, ReadReport* report) {
  return readings_of(path, DataFormat::imutk, opt, report);
}

model::Readings read_readings(const std::string& path, DataFormat format, const ReadOptions& options,
                              ReadReport* report) {
  return readings_of(path, format, options, report);
}

PoseTable read_pose_table(const std::string& path, const ReadOptions& opt, ReadReport* report) {
  ReadReport local;
  ReadReport& rep = report ? *report : local;
  rep = ReadReport{};
  LineReader in(path);
  PoseTable tab;
  std::vector<std::string> header;
  bool commas = false;
  std::size_t header_line = 0;
  static const std::vector<std::string> known = {"gx", "gy", "gz",   "x",    "y",
                                                 "z",  "n",  "sd_x", "sd_y", "sd_z"};
  std::vector<int> col_of(known.size(), -1);
  std::vector<std::string_view> f;
  std::string_view line;
  while (in.next(line)) {
    const std::string_view t = detail::trim(line);
    if (t.empty() || t[0] == '%' || (t[0] == '#' && !header.empty())) continue;
    if (header.empty()) {
      if (t[0] == '#') continue;
      commas = t.find(',') != std::string_view::npos;
      detail::split_fields(t, commas, f);
      header.assign(f.begin(), f.end());
      header_line = in.line_number();
      for (std::size_t c = 0; c < header.size(); ++c) {
        const auto it = std::find(known.begin(), known.end(), header[c]);
        if (it == known.end()) {
          const std::string near = nearest_key(header[c], known);
          throw Error(where(in) + ": unknown column '" + excerpt(header[c]) +
                      "' in the pose table header (expected gx,gy,gz,x,y,z and optionally n,sd_x,sd_y,sd_z)" +
                      (near.empty() ? "" : "; did you mean '" + near + "'?"));
        }
        const std::size_t k = static_cast<std::size_t>(it - known.begin());
        if (col_of[k] >= 0) throw Error(where(in) + ": column '" + excerpt(header[c]) + "' appears twice");
        col_of[k] = static_cast<int>(c);
      }
      for (std::size_t k = 0; k < 6; ++k)
        if (col_of[k] < 0)
          throw Error(where(in) + ": the pose table header lacks column '" + known[k] +
                      "' (required: gx,gy,gz,x,y,z)");
      const int n_sd = int(col_of[7] >= 0) + int(col_of[8] >= 0) + int(col_of[9] >= 0);
      if (n_sd != 0 && n_sd != 3) throw Error(where(in) + ": give all of sd_x,sd_y,sd_z or none");
      tab.has_samples = col_of[6] >= 0;
      tab.has_sd = n_sd == 3;
      continue;
    }
    ++rep.data_lines;
    try {
      detail::split_fields(t, commas, f);
      if (f.size() != header.size())
        throw BadLine{where(in) + ": expected " + std::to_string(header.size()) +
                      " fields (as the header at line " + std::to_string(header_line) + "), got " +
                      std::to_string(f.size())};
      const auto col = [&](std::size_t k) { return static_cast<std::size_t>(col_of[k]); };
      const auto get = [&](std::size_t k) { return number_field(in, col(k), known[k], f[col(k)]); };
      const auto reading = [&](std::size_t k) { return reading_field(in, col(k), known[k], f[col(k)], opt); };
      const Vec3 g(get(0), get(1), get(2));
      if (std::abs(g.norm() - 1.0) > 0.01)
        throw BadLine{where(in) + ": gx,gy,gz = (" + excerpt(f[col(0)]) + ", " + excerpt(f[col(1)]) + ", " +
                      excerpt(f[col(2)]) + ") is not a unit vector (norm " + std::to_string(g.norm()) +
                      "): expected the gravity direction in body axes"};
      const Vec3 m(reading(3), reading(4), reading(5));
      double n = 0;
      if (tab.has_samples) {
        n = get(6);
        if (!(n >= 1) || n != std::floor(n))
          throw BadLine{where(in) + ": field n must be a positive whole sample count, got '" +
                        excerpt(f[col(6)]) + "'"};
      }
      Vec3 sd = Vec3::Zero();
      if (tab.has_sd) {
        sd = Vec3(reading(7), reading(8), reading(9));
        for (std::size_t i = 0; i < 3; ++i) {
          const double s = sd(static_cast<Eigen::Index>(i));
          if (s < 0) throw BadLine{where(in) + ": field " + known[7 + i] + " is negative"};
          // The weights are n / sd²: a zero sd claims an exact mean.
          if (s == 0)
            throw BadLine{
                where(in) + ": pose row " + std::to_string(tab.size() + 1) + ": " + known[7 + i] +
                " is 0: a standard deviation must be > 0 (the pose is weighted by n/sd^2); give the "
                "samples' sd, or leave out the sd_* columns to estimate the noise from the residuals"};
        }
      }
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
  if (header.empty())
    throw Error(path + ": empty pose table (expected a header gx,gy,gz,x,y,z and one row per pose)");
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
