#pragma once
// What every reader of a text file in study/io shares (private to study/io):
//
//   LineReader   a file read line by line through a fixed buffer, never whole: LF or CR LF
//                endings, a UTF-8 byte-order mark at the start of the file skipped; Error for a
//                missing or unreadable file, a directory, or a line longer than kMaxLineBytes
//                (not a text data file).
//   excerpt()    field text safe to quote in a message: bytes outside printable ASCII as \xNN,
//                at most a few dozen characters (a binary file is never echoed raw).
//   fields       split on commas (or on commas and blanks), each trimmed of blanks, as views.
//   numbers      std::from_chars (locale-independent, exact), a leading '+' accepted; overflow
//                reported as such.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace accelbench::study::detail {

inline constexpr std::size_t kMaxLineBytes = std::size_t{1} << 20;

class LineReader {
 public:
  explicit LineReader(const std::string& path);
  /// Bytes [begin, end) of the file only (begin at a line start; end past its last line's LF
  /// or at the end of the file), the first line numbered lines_before + 1; no byte-order mark
  /// is looked for unless begin is 0. Estimates are of the whole file.
  LineReader(const std::string& path, std::uint64_t begin, std::uint64_t end, std::size_t lines_before);
  ~LineReader();
  LineReader(const LineReader&) = delete;
  LineReader& operator=(const LineReader&) = delete;

  /// The next line without its end (LF or CR LF); false at the end of the file. The view is
  /// valid until the next call.
  bool next(std::string_view& line);
  /// 1-based number of the last line returned.
  std::size_t line_number() const { return line_; }
  const std::string& path() const { return path_; }
  /// Lines the file probably holds, from its size and the lines of the first buffer (for
  /// reserving the readings); 0 when unknown.
  std::size_t estimated_lines() const { return estimate_; }
  /// When `rows` filled the reserve after the bytes read so far: the rows the whole file
  /// probably holds at that density (5 % spare), for growing without doubling.
  std::size_t estimated_rows(std::size_t rows) const;

 private:
  void open_at(std::uint64_t begin, std::uint64_t end);
  void fill();
  std::string path_;
  int fd_ = -1;
  std::vector<char> buf_;
  std::size_t begin_ = 0, end_ = 0;  // unread bytes are buf_[begin_, end_)
  bool eof_ = false;
  std::size_t line_ = 0;
  std::size_t estimate_ = 0;
  std::uint64_t size_ = 0;      // of a regular file, else 0
  std::uint64_t consumed_ = 0;  // bytes before buf_[begin_]
  std::uint64_t left_ = 0;      // bytes still to read from the file (UINT64_MAX: to its end)
};

/// Where a file of at least min_bytes may be cut in two for reading the halves apart: just past
/// the first LF at or after its middle; 0 when it is shorter, not a regular file or unreadable,
/// or has no LF within kMaxLineBytes of the middle.
std::uint64_t middle_line_start(const std::string& path, std::uint64_t min_bytes);

/// A small file whole (a result JSON, a YAML): LineReader's errors (missing, a directory).
std::string read_small_file(const std::string& path);

/// s for a message: printable ASCII as is, every other byte as \xNN, cut after max_chars
/// characters with "..." appended.
std::string excerpt(std::string_view s, std::size_t max_chars = 40);

std::string_view trim(std::string_view s);
/// Fields of a line into out (cleared): commas_only splits on ',' alone; otherwise blanks and/or
/// commas separate (",," is an empty field). Every field trimmed of blanks.
void split_fields(std::string_view line, bool commas_only, std::vector<std::string_view>& out);

enum class NumberStatus { ok, empty, not_a_number, overflow, not_finite };
/// A decimal floating-point number filling all of s (NaN and infinity parse as not_finite).
NumberStatus parse_number(std::string_view s, double& value);
/// A decimal integer filling all of s (overflow when it does not fit in 64 bits).
NumberStatus parse_integer(std::string_view s, std::int64_t& value);

}  // namespace accelbench::study::detail
