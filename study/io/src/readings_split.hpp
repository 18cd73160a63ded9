#pragma once
// The EuRoC reader's fast line path and its second-half reader (private to study/io):
//
//   euroc_fast_row  the common line in one pass straight from the text; false for anything
//                   else, which the general path (readings.cpp) then reads, so every message is
//                   the general path's.
//   TailPart        the lines of [cut, end of file) read on a thread of their own, through the
//                   fast path alone, into blocks of rows. It gives up at the first line the fast
//                   path does not take (a malformed line, a comment is fine): the caller then
//                   reads that part itself, the one-thread way, so the messages, line numbers
//                   and skip counts are always those of the one-thread read.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "accelbench/study/io/readings.hpp"

namespace accelbench::study::detail {

/// prev_t_ns: the previous row's stamp (nullptr for the first row).
bool euroc_fast_row(std::string_view line, const ReadOptions& opt, const std::int64_t* prev_t_ns,
                    std::int64_t& t_ns, Vec3& w, Vec3& a);

class TailPart {
 public:
  /// Starts reading [cut, end of file) of path (cut at a line start).
  TailPart(const std::string& path, std::uint64_t cut, const ReadOptions& opt);
  ~TailPart();  // stops the thread and waits for it
  TailPart(const TailPart&) = delete;
  TailPart& operator=(const TailPart&) = delete;

  /// Waits for the thread; true when it read every line of the part.
  bool finish();
  std::size_t rows() const { return rows_; }
  std::size_t data_lines() const { return rows_; }                       // every data line became a row
  std::int64_t first_t_ns() const { return blocks_.front().t.front(); }  ///< rows() > 0
  /// Appends the rows to rec (block by block, each freed once copied: no second copy of the part).
  void move_into(Recording& rec);

 private:
  /// Pages straight from mmap, back to the system at once when freed (malloc would keep blocks
  /// below its mmap threshold in this thread's heap, resident while the copy grows the arrays).
  template <class T>
  struct Pages {
    using value_type = T;
    Pages() = default;
    template <class U>
    Pages(const Pages<U>&) {}
    T* allocate(std::size_t n);
    void deallocate(T* p, std::size_t n);
    bool operator==(const Pages&) const { return true; }
    bool operator!=(const Pages&) const { return false; }
  };
  struct Block {
    std::vector<std::int64_t, Pages<std::int64_t>> t;
    std::vector<Vec3, Pages<Vec3>> y, gyro;
  };
  void run();
  std::string path_;
  std::uint64_t cut_;
  ReadOptions opt_;
  std::vector<Block> blocks_;
  std::size_t rows_ = 0;
  bool ok_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace accelbench::study::detail
