#include "text_input.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include "accelbench/model/types.hpp"

namespace accelbench::study::detail {
namespace {

constexpr std::size_t kBufferBytes = std::size_t{1} << 20;

/// A directory given where a file is expected: say so, and name the EuRoC file inside if there.
[[noreturn]] void throw_directory(const std::string& path) {
  namespace fs = std::filesystem;
  std::string hint;
  for (const char* inside : {"imu0/data.csv", "mav0/imu0/data.csv"}) {
    std::error_code ec;
    if (fs::is_regular_file(fs::path(path) / inside, ec)) {
      hint = "; did you mean '" + (fs::path(path) / inside).string() + "'?";
      break;
    }
  }
  throw Error(path + ": is a directory, not a data file" + hint);
}

}  // namespace

LineReader::LineReader(const std::string& path) : path_(path) { open_at(0, UINT64_MAX); }

LineReader::LineReader(const std::string& path, std::uint64_t begin, std::uint64_t end,
                       std::size_t lines_before)
    : path_(path), line_(lines_before) {
  open_at(begin, end);
}

void LineReader::open_at(std::uint64_t begin, std::uint64_t end) {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) throw Error("cannot read '" + path_ + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd_, &st) != 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("cannot read '" + path_ + "': " + std::strerror(e));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd_);
    throw_directory(path_);
  }
  left_ = end == UINT64_MAX ? UINT64_MAX : end - begin;
  if (begin > 0 && ::lseek(fd_, static_cast<off_t>(begin), SEEK_SET) < 0) {
    const int e = errno;
    ::close(fd_);
    throw Error("cannot read '" + path_ + "': " + std::strerror(e));
  }
  consumed_ = begin;
  buf_.resize(kBufferBytes);
  try {
    fill();
  } catch (...) {
    ::close(fd_);
    throw;
  }
  // Skip a UTF-8 byte-order mark (spreadsheet exports write one).
  if (begin == 0 && end_ - begin_ >= 3 && std::memcmp(buf_.data() + begin_, "\xEF\xBB\xBF", 3) == 0)
    begin_ += 3;
  // The first buffer's mean line length scales the file size into a line count (5 % spare: the
  // vectors then rarely grow, and reserved pages that are never written cost no memory).
  const std::size_t first = end_ - begin_;
  const auto newlines = static_cast<std::size_t>(std::count(buf_.data() + begin_, buf_.data() + end_, '\n'));
  if (S_ISREG(st.st_mode)) size_ = static_cast<std::uint64_t>(st.st_size);
  if (S_ISREG(st.st_mode) && newlines > 0 && first > 0)
    estimate_ = static_cast<std::size_t>(static_cast<double>(st.st_size) * static_cast<double>(newlines) /
                                         static_cast<double>(first) * 1.05) +
                16;
}

LineReader::~LineReader() {
  if (fd_ >= 0) ::close(fd_);
}

void LineReader::fill() {
  // Keep the unread tail, then read until the buffer is full or the file ends.
  if (begin_ > 0) {
    std::memmove(buf_.data(), buf_.data() + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  while (!eof_ && end_ < buf_.size()) {
    const std::size_t want = static_cast<std::size_t>(std::min<std::uint64_t>(buf_.size() - end_, left_));
    if (want == 0) {
      eof_ = true;
      break;
    }
    const ssize_t n = ::read(fd_, buf_.data() + end_, want);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Error("cannot read '" + path_ + "': " + std::strerror(errno));
    }
    if (n == 0) eof_ = true;
    end_ += static_cast<std::size_t>(n);
    if (left_ != UINT64_MAX) left_ -= static_cast<std::uint64_t>(n);
  }
}

bool LineReader::next(std::string_view& line) {
  while (true) {
    const char* b = buf_.data() + begin_;
    const auto* nl = static_cast<const char*>(std::memchr(b, '\n', end_ - begin_));
    if (nl) {
      std::size_t len = static_cast<std::size_t>(nl - b);
      begin_ += len + 1;
      consumed_ += len + 1;
      if (len > 0 && b[len - 1] == '\r') --len;
      line = std::string_view(b, len);
      ++line_;
      return true;
    }
    if (eof_) {
      if (begin_ == end_) return false;
      std::size_t len = end_ - begin_;  // a last line without its end
      begin_ = end_;
      consumed_ += len;
      if (b[len - 1] == '\r') --len;
      line = std::string_view(b, len);
      ++line_;
      return true;
    }
    if (begin_ == 0 && end_ == buf_.size()) {
      if (buf_.size() >= kMaxLineBytes + 1)
        throw Error(path_ + ":" + std::to_string(line_ + 1) + ": line longer than " +
                    std::to_string(kMaxLineBytes) + " bytes: not a text data file");
      buf_.resize(kMaxLineBytes + 1);
    }
    fill();
  }
}

std::size_t LineReader::estimated_rows(std::size_t rows) const {
  const std::size_t at_least = rows + rows / 8 + 16;
  if (size_ == 0 || consumed_ == 0) return 2 * rows + 16;
  const double density = static_cast<double>(rows) / static_cast<double>(consumed_);
  return std::max(at_least, static_cast<std::size_t>(density * static_cast<double>(size_) * 1.05) + 16);
}

std::uint64_t middle_line_start(const std::string& path, std::uint64_t min_bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return 0;
  struct stat st {};
  std::uint64_t cut = 0;
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) >= min_bytes) {
    const auto size = static_cast<std::uint64_t>(st.st_size);
    std::vector<char> b(kMaxLineBytes);
    const std::uint64_t mid = size / 2;
    const ssize_t n = ::pread(fd, b.data(), b.size(), static_cast<off_t>(mid));
    if (n > 0) {
      const auto* nl = static_cast<const char*>(std::memchr(b.data(), '\n', static_cast<std::size_t>(n)));
      if (nl && mid + static_cast<std::uint64_t>(nl - b.data()) + 1 < size)
        cut = mid + static_cast<std::uint64_t>(nl - b.data()) + 1;
    }
  }
  ::close(fd);
  return cut;
}

std::string read_small_file(const std::string& path) {
  LineReader in(path);  // the checks: missing, unreadable, a directory
  std::string text;
  std::string_view line;
  while (in.next(line)) {
    text.append(line);
    text.push_back('\n');
  }
  return text;
}

std::string excerpt(std::string_view s, std::size_t max_chars) {
  static const char* hex = "0123456789abcdef";
  std::string out;
  std::size_t shown = 0;
  for (const char ch : s) {
    if (shown == max_chars) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(ch);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += ch;
    } else if (c == '\\') {
      out += "\\\\";
    } else {
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    }
    ++shown;
  }
  return out;
}

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

void split_fields(std::string_view s, bool commas_only, std::vector<std::string_view>& f) {
  f.clear();
  if (commas_only) {
    // One pass (fields are short: a memchr per field costs more than the scan).
    const char* p = s.data();
    const char* const end = p + s.size();
    const char* start = p;
    for (;; ++p) {
      if (p == end || *p == ',') {
        f.push_back(trim(std::string_view(start, static_cast<std::size_t>(p - start))));
        if (p == end) break;
        start = p + 1;
      }
    }
    return;
  }
  // Blanks and/or commas as separators (imu_tk text, tables without commas).
  std::size_t cur = 0;
  bool have = false, after_comma = false;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const char ch = s[i];
    if (ch == ',') {
      if (!have && after_comma) f.push_back({});  // ",," is an empty field
      if (have) f.push_back(s.substr(cur, i - cur));
      have = false;
      after_comma = true;
    } else if (ch == ' ' || ch == '\t') {
      if (have) {
        f.push_back(s.substr(cur, i - cur));
        have = false;
        after_comma = false;
      }
    } else if (!have) {
      cur = i;
      have = true;
    }
  }
  if (have) f.push_back(s.substr(cur));
}

namespace {
// from_chars takes no leading '+'; "+-1" stays an error.
std::string_view without_plus(std::string_view s) {
  return s.size() > 1 && s[0] == '+' && s[1] != '-' && s[1] != '+' ? s.substr(1) : s;
}
}  // namespace

NumberStatus parse_number(std::string_view s, double& v) {
  if (s.empty()) return NumberStatus::empty;
  const std::string_view t = without_plus(s);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v);
  if (r.ptr != t.data() + t.size()) return NumberStatus::not_a_number;
  if (r.ec == std::errc::result_out_of_range) {
    // Overflow or underflow: strtod tells them apart (±HUGE_VAL or a value near 0).
    const std::string copy(t);
    v = std::strtod(copy.c_str(), nullptr);
    if (!std::isfinite(v)) return NumberStatus::overflow;
    return NumberStatus::ok;
  }
  if (r.ec != std::errc()) return NumberStatus::not_a_number;
  return std::isfinite(v) ? NumberStatus::ok : NumberStatus::not_finite;
}

NumberStatus parse_integer(std::string_view s, std::int64_t& v) {
  if (s.empty()) return NumberStatus::empty;
  const std::string_view t = without_plus(s);
  const auto r = std::from_chars(t.data(), t.data() + t.size(), v, 10);
  if (r.ptr != t.data() + t.size()) return NumberStatus::not_a_number;
  if (r.ec == std::errc::result_out_of_range) return NumberStatus::overflow;
  if (r.ec != std::errc()) return NumberStatus::not_a_number;
  return NumberStatus::ok;
}

}  // namespace accelbench::study::detail
