#include "accelbench/study/io/trials_csv.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "accelbench/model/types.hpp"
#include "accelbench/study/sys/quote.hpp"

namespace accelbench::study {

namespace {

// A number as trials.csv writes it (shortest round-trip; nan, inf, -inf), appended to a row
// being built (no string per number).
void append_double(fmt::memory_buffer& out, double v) {
  if (std::isnan(v)) {
    out.append(std::string_view("nan"));
  } else if (std::isinf(v)) {
    out.append(std::string_view(v > 0 ? "inf" : "-inf"));
  } else {
    fmt::format_to(std::back_inserter(out), "{}", v);
  }
}

}  // namespace

std::string format_double(double v) {
  fmt::memory_buffer b;
  append_double(b, v);
  return fmt::to_string(b);
}

nlohmann::ordered_json json_number(double v) {
  if (!std::isfinite(v)) return nullptr;
  return v;
}

std::string format_trial_rows(const TrialResult& t) {
  fmt::memory_buffer out;
  const auto put = [&out](std::string_view s) { out.append(s); };
  for (const auto& m : t.methods) {
    const std::string method = csv_field(m.method);
    if (!m.ok) {
      fmt::format_to(std::back_inserter(out), "{},{},,failed,,,,,,,{}\n", t.trial, method,
                     csv_field(m.reason));
      continue;
    }
    for (const auto& p : m.params) {
      fmt::format_to(std::back_inserter(out), "{},{},{},ok,", t.trial, method, csv_field(p.name));
      for (const double v : {p.truth, p.estimate, p.std_error, p.error, p.crlb_sd}) {
        append_double(out, v);
        put(",");
      }
      append_double(out, m.nees);
      put(",\n");
    }
  }
  return fmt::to_string(out);
}

TrialsCsvWriter::TrialsCsvWriter(const std::string& path, bool append) : path_(path) {
  f_ = std::fopen(path.c_str(), append ? "ab" : "wb");
  if (!f_) throw Error("cannot write '" + path + "': " + std::strerror(errno));
  if (!append) {
    std::fputs(kTrialsCsvHeader, f_);
    std::fputc('\n', f_);
  }
}

TrialsCsvWriter::~TrialsCsvWriter() {
  if (f_) std::fclose(f_);
}

void TrialsCsvWriter::write(const TrialResult& t) {
  const std::string* rows = &t.rows;
  if (t.rows.empty()) {
    buf_ = format_trial_rows(t);
    rows = &buf_;
  }
  if (std::fwrite(rows->data(), 1, rows->size(), f_) != rows->size())
    throw Error("write to '" + path_ + "' failed: " + std::strerror(errno));
}

void TrialsCsvWriter::flush() {
  if (std::fflush(f_) != 0) throw Error("write to '" + path_ + "' failed: " + std::strerror(errno));
}

namespace {

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool inq = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (inq) {
      if (c == '"') {
        if (i + 1 < line.size() && line[i + 1] == '"') {
          cur += '"';
          ++i;
        } else {
          inq = false;
        }
      } else {
        cur += c;
      }
    } else if (c == '"') {
      inq = true;
    } else if (c == ',') {
      out.push_back(std::move(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(std::move(cur));
  return out;
}

double parse_num(const std::string& s, const std::string& where) {
  if (s.empty()) return kNaN;
  if (s == "nan") return kNaN;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size()) throw Error(where + ": '" + s + "' is not a number");
  return v;
}

}  // namespace

std::uint64_t read_trials_csv(const std::string& path,
                              const std::function<void(const TrialResult&)>& on_trial) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  std::string line;
  if (!std::getline(in, line) || line != kTrialsCsvHeader)
    throw Error("'" + path + "' line 1: not a trials.csv header (expected '" + std::string(kTrialsCsvHeader) +
                "')");
  std::uint64_t lineno = 1, count = 0;
  TrialResult cur;
  bool have = false;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string where = fmt::format("'{}' line {}", path, lineno);
    if (in.eof()) throw Error(where + ": truncated row (no end of line)");
    const auto f = split_csv(line);
    if (f.size() != 11) throw Error(fmt::format("{}: {} fields, expected 11", where, f.size()));
    char* end = nullptr;
    const std::uint64_t trial = std::strtoull(f[0].c_str(), &end, 10);
    if (f[0].empty() || end != f[0].c_str() + f[0].size())
      throw Error(where + ": trial '" + f[0] + "' is not an index");
    if (have && trial != cur.trial) {
      if (trial < cur.trial) throw Error(fmt::format("{}: trial {} after trial {}", where, trial, cur.trial));
      on_trial(cur);
      ++count;
      cur = TrialResult{};
      have = false;
    }
    if (!have) {
      cur.trial = trial;
      have = true;
    }
    const std::string method = csv_text(f[1]);
    if (f[3] == "failed") {
      MethodResult m;
      m.method = method;
      m.ok = false;
      m.reason = csv_text(f[10]);
      cur.methods.push_back(std::move(m));
      continue;
    }
    if (f[3] != "ok") throw Error(where + ": status '" + f[3] + "' is neither ok nor failed");
    if (cur.methods.empty() || cur.methods.back().method != method || !cur.methods.back().ok) {
      MethodResult m;
      m.method = method;
      m.ok = true;
      m.nees = parse_num(f[9], where);
      cur.methods.push_back(std::move(m));
    }
    ParamResult p;
    p.name = csv_text(f[2]);
    p.truth = parse_num(f[4], where);
    p.estimate = parse_num(f[5], where);
    p.std_error = parse_num(f[6], where);
    p.error = parse_num(f[7], where);
    p.crlb_sd = parse_num(f[8], where);
    cur.methods.back().params.push_back(std::move(p));
  }
  if (have) {
    on_trial(cur);
    ++count;
  }
  return count;
}

std::uint64_t truncate_to_whole_trials(const std::string& trials_path, std::uint64_t trial_begin) {
  std::ifstream in(trials_path, std::ios::binary);
  std::string line;
  bool have_header = false;
  std::uint64_t keep = 0;         // byte offset to cut at
  std::uint64_t offset = 0;       // of the current line
  std::uint64_t block_start = 0;  // offset of the first row of the current trial
  bool in_block = false;
  std::uint64_t current = 0, whole = 0;
  std::size_t line_no = 0;
  while (in && std::getline(in, line)) {
    ++line_no;
    const bool terminated = !in.eof();  // getline stopped at a '\n'
    const std::uint64_t next = offset + line.size() + (terminated ? 1 : 0);
    if (!have_header) {
      if (terminated && line == kTrialsCsvHeader) {
        have_header = true;
        keep = next;
      }
      if (!have_header && (terminated || line != std::string(kTrialsCsvHeader).substr(0, line.size())))
        throw Error(trials_path + ":1: not a trials.csv header: '" + line + "'");
      offset = next;
      continue;
    }
    if (!terminated) break;  // a row cut mid-line: it goes with its (dropped) trial
    const std::size_t comma = line.find(',');
    std::uint64_t id = 0;
    try {
      std::size_t used = 0;
      id = std::stoull(line.substr(0, comma), &used);
      if (comma == std::string::npos || used != comma) throw std::invalid_argument("id");
    } catch (const std::exception&) {
      throw Error(trials_path + ":" + std::to_string(line_no) + ": malformed row (no trial index): '" +
                  line.substr(0, 80) + "'");
    }
    if (!in_block || id != current) {
      const std::uint64_t expect = trial_begin + (in_block ? whole + 1 : 0);
      if (id != expect)
        throw Error(trials_path + ":" + std::to_string(line_no) + ": trial " + std::to_string(id) +
                    " where " + std::to_string(expect) + " was expected (rows of one study, in trial order)");
      if (in_block) ++whole;  // the previous trial is followed by another: it is whole
      in_block = true;
      current = id;
      block_start = offset;
    }
    keep = block_start;
    offset = next;
  }
  if (!have_header) {
    keep = 0;
    whole = 0;
  }
  in.close();
  if (!have_header) {
    std::ofstream out(trials_path, std::ios::binary | std::ios::trunc);
    out << kTrialsCsvHeader << '\n';
    if (!out) throw Error("cannot write '" + trials_path + "'");
    return 0;
  }
  if (::truncate(trials_path.c_str(), static_cast<off_t>(keep)) != 0)
    throw Error("cannot truncate '" + trials_path + "': " + std::strerror(errno));
  return whole;
}

}  // namespace accelbench::study
