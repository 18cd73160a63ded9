// A long EuRoC file is read in two halves at once (the second on a thread of its own): the
// readings, the report, the clock and every message must be those of the one-thread read,
// whatever lies at the cut (bad lines, comments, a '+' sign, a stamp going back) and with
// --skip-bad-lines or not. two_thread_min_bytes = 1 cuts even these small files in two.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <vector>

#include "accelbench/study/io/readings.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/sys/atomic_write.hpp"

namespace fs = std::filesystem;
using namespace accelbench;
using namespace accelbench::study;

namespace {

fs::path dir_for(const std::string& name) {
  const fs::path d =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / ("split_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::vector<std::string> good_lines(std::size_t n) {
  std::vector<std::string> v;
  for (std::size_t k = 0; k < n; ++k)
    v.push_back(fmt::format("{},{},{},{},{},{},{}", 1'403'636'579'758'555'392LL + 5'000'000LL * k, 0.001 * k,
                            -0.002, 0.0031, 9.80665 + 1e-3 * static_cast<double>(k % 7), -0.12,
                            0.25 / (1.0 + k)));
  return v;
}

std::string text_of(const std::vector<std::string>& lines) {
  std::string t = std::string(kEurocHeader) + "\n";
  for (const auto& l : lines) t += l + "\n";
  return t;
}

struct Outcome {
  std::string error;
  Recording rec;
};

Outcome read_with(const std::string& path, std::uint64_t two_thread_min_bytes, bool skip,
                  bool keep_gyro = true, double rate_hz = 0.0) {
  ReadOptions o;
  o.rate_hz = rate_hz;
  o.two_thread_min_bytes = two_thread_min_bytes;
  o.skip_bad_lines = skip;
  o.keep_gyro = keep_gyro;
  Outcome out;
  try {
    out.rec = read_recording(path, DataFormat::euroc, o);
  } catch (const Error& e) {
    out.error = e.what();
  }
  return out;
}

void expect_same(const Outcome& one, const Outcome& two, const std::string& what) {
  EXPECT_EQ(two.error, one.error) << what;
  const Recording &a = one.rec, &b = two.rec;
  EXPECT_EQ(b.readings.t_ns, a.readings.t_ns) << what;
  ASSERT_EQ(b.readings.size(), a.readings.size()) << what;
  for (std::size_t k = 0; k < a.readings.size(); ++k)
    ASSERT_EQ(b.readings.y_mps2[k], a.readings.y_mps2[k]) << what << ", row " << k;
  ASSERT_EQ(b.gyro_radps.size(), a.gyro_radps.size()) << what;
  for (std::size_t k = 0; k < a.gyro_radps.size(); ++k) ASSERT_EQ(b.gyro_radps[k], a.gyro_radps[k]) << what;
  EXPECT_EQ(b.readings.sample_rate_hz, a.readings.sample_rate_hz) << what;
  EXPECT_EQ(b.report.data_lines, a.report.data_lines) << what;
  EXPECT_EQ(b.report.rows, a.report.rows) << what;
  EXPECT_EQ(b.report.skipped, a.report.skipped) << what;
  EXPECT_EQ(b.report.first_skipped, a.report.first_skipped) << what;
  EXPECT_EQ(b.clock.stamps, a.clock.stamps) << what;
  EXPECT_EQ(b.clock.median_step_s, a.clock.median_step_s) << what;
  EXPECT_EQ(b.clock.jitter_s, a.clock.jitter_s) << what;
}

}  // namespace

TEST(ParallelRead, CleanFileGivesTheOneThreadReadings) {
  const fs::path d = dir_for("clean");
  std::string text = text_of(good_lines(5000));
  text.pop_back();  // a last line without its LF
  const std::string p = (d / "data.csv").string();
  write_file_atomic(p, "\xEF\xBB\xBF" + text);
  const Outcome one = read_with(p, 0, false), two = read_with(p, 1, false);
  ASSERT_EQ(one.error, "");
  ASSERT_EQ(one.rec.readings.size(), 5000u);
  expect_same(one, two, "clean file");
  expect_same(read_with(p, 0, false, false), read_with(p, 1, false, false), "clean file, no gyro");
  // CR LF line ends: the cut is past an LF, the CR stays with the first half's last line.
  std::string crlf;
  for (const char c : text_of(good_lines(5000))) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  const std::string q = (d / "crlf.csv").string();
  write_file_atomic(q, crlf);
  const Outcome one_crlf = read_with(q, 0, false);
  ASSERT_EQ(one_crlf.error, "");
  expect_same(one_crlf, read_with(q, 1, false), "CR LF");
  EXPECT_EQ(one_crlf.rec.readings.t_ns, one.rec.readings.t_ns);
}

TEST(ParallelRead, BadLinesAroundTheCutGiveTheOneThreadMessagesAndCounts) {
  // Every line padded to one length, so the cut (just past the first LF at or after the middle
  // byte) falls at a known line, and a bad line is put at each line around it in turn.
  const fs::path d = dir_for("bad");
  const std::size_t n = 400, width = 150;
  const auto padded = [&](std::string l) {
    EXPECT_LT(l.size(), width);
    return l + std::string(width - std::min(width, l.size()), ' ');
  };
  std::vector<std::string> good = good_lines(n);
  for (auto& l : good) l = padded(l);
  const std::size_t header = std::string(kEurocHeader).size() + 1, size = header + n * (width + 1);
  const std::size_t cut_line = (size / 2 - header + width) / (width + 1);  // index of the line after the cut
  // {} is the line's own stamp (so only the named fault is one), {2} that of two rows before.
  const std::vector<std::string> bad = {
      "{},0.1,0.2,x,9.8,0.1,0.2",      // not a number (gyro)
      "{},0.1,0.2,0.3,9.8,0.1",        // six fields
      "{2},0.1,0.2,0.3,9.8,0.1,0.2",   // stamp goes back (after the cut: the joining test)
      "{},0.1,0.2,0.3,inf,0.1,0.2",    // not finite
      "# a comment",                   // skipped, not bad
      "",                              // blank
      "+{},0.1,0.2,0.3,9.8,0.1,0.2",   // valid, read by the general path only
      "{},0.1,0.2,1e999,9.8,0.1,0.2",  // gyro out of range
      "{},0.1,0.2,0.3,9.8,0.1,0.2 3",  // a blank inside a field
  };
  std::size_t cases = 0;
  for (std::size_t b = 0; b < bad.size(); ++b)
    for (int at = -3; at <= 3; ++at) {
      std::vector<std::string> lines = good;
      const auto k = static_cast<std::size_t>(static_cast<int>(cut_line) + at);
      const auto stamp = [](std::size_t row) {
        return 1'403'636'579'758'555'392LL + 5'000'000LL * static_cast<long long>(row);
      };
      std::string line = bad[b];
      for (const auto& [key, value] :
           {std::pair<std::string, long long>{"{2}", stamp(k - 2)}, {"{}", stamp(k)}})
        if (const auto at_key = line.find(key); at_key != std::string::npos)
          line.replace(at_key, key.size(), std::to_string(value));
      lines[k] = padded(line);
      const std::string p = (d / fmt::format("bad_{}_{}.csv", b, at + 3)).string();
      write_file_atomic(p, text_of(lines));
      ASSERT_EQ(fs::file_size(p), size);
      for (const bool skip : {false, true}) {
        const std::string what = fmt::format("bad line {} at cut {:+}, skip {}", b, at, skip);
        const Outcome one = read_with(p, 0, skip), two = read_with(p, 1, skip);
        // gyro columns not kept: only checked (a faster path of its own), as strictly
        const Outcome one_ng = read_with(p, 0, skip, false);
        expect_same(one_ng, read_with(p, 1, skip, false), what + ", no gyro");
        EXPECT_EQ(one_ng.error, one.error) << what;
        EXPECT_EQ(one_ng.rec.report.first_skipped, one.rec.report.first_skipped) << what;
        if (b == 2) {  // --rate: stamps may go back, on either side of the cut
          const Outcome r1 = read_with(p, 0, skip, true, 200.0), r2 = read_with(p, 1, skip, true, 200.0);
          EXPECT_EQ(r1.error, "") << what;
          EXPECT_EQ(r1.rec.readings.size(), n) << what;
          expect_same(r1, r2, what + ", --rate");
        }
        if (b < 4 || b > 6) {
          if (skip) {
            EXPECT_EQ(one.rec.report.skipped, 1u) << what;
          } else {
            EXPECT_NE(one.error, "") << what;
          }
        } else {
          EXPECT_EQ(one.error, "") << what;
        }
        expect_same(one, two, what);
        ++cases;
      }
    }
  EXPECT_EQ(cases, 2 * 7 * bad.size());
}
