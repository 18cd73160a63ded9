// keep_freed_memory: blocks below 32 MB come from the heap, and what is freed stays with the
// process (no mmap per block, no trim after it). Each test runs in a process of its own (ctest),
// so glibc's thresholds start at their defaults, under which both checks below fail: a 24 MB
// block is mapped by itself (threshold 128 kB) and a freed top of the heap is trimmed.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "accelbench/study/sys/memory.hpp"

#ifdef __GLIBC__
#include <malloc.h>
#endif

namespace accelbench::study {
namespace {

TEST(KeepFreedMemory, BlocksComeFromTheHeapAndStayAfterTheirFree) {
#if ACCELBENCH_TEST_SANITIZED
  GTEST_SKIP() << "a sanitizer's allocator is not glibc's";
#elif !defined(__GLIBC__)
  GTEST_SKIP() << "glibc's allocator only";
#else
  keep_freed_memory();
  constexpr std::size_t kBytes = 24u << 20;
  const struct mallinfo2 before = mallinfo2();
  void* p = std::malloc(kBytes);
  ASSERT_NE(p, nullptr);
  std::memset(p, 1, kBytes);
  const struct mallinfo2 during = mallinfo2();
  EXPECT_EQ(during.hblks, before.hblks) << "the block was mapped by itself";
  std::free(p);
  const struct mallinfo2 after = mallinfo2();
  EXPECT_GE(after.fordblks, kBytes) << "the freed block went back to the system";
#endif
}

}  // namespace
}  // namespace accelbench::study
