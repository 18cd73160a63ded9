#include "accelbench/calib/stats.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>

namespace accelbench::calib::stats {

double kth_smallest(std::vector<double>& v, std::size_t k) {
  const std::size_t n = v.size();
  if (n <= 64) {  // small: nothing to gain
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  }
  thread_local std::vector<std::uint64_t> buffer;  // the bits of v, reused from call to call
  std::vector<std::uint64_t>& key = buffer;        // the thread-local looked up once, not per element
  key.resize(n);
  std::uint64_t lo = ~std::uint64_t{0}, hi = 0;
  std::memcpy(key.data(), v.data(), n * sizeof(double));
  for (const std::uint64_t x : key) {
    lo = std::min(lo, x);
    hi = std::max(hi, x);
  }
  if (hi >> 63) {  // a negative value (or −0): the bit order is not the value order
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
    return v[k];
  }
  constexpr int kBits = 11;
  std::size_t m = n;  // candidates: key[0, m), all sharing the bits above `top`
  int top = lo == hi ? 0 : 64 - __builtin_clzll(lo ^ hi);  // bits [0, top) still differ
  std::uint32_t count[2][1u << kBits];
  while (top > 0 && m > 32) {
    const int shift = std::max(0, top - kBits);
    const std::uint64_t mask = (std::uint64_t{1} << (top - shift)) - 1;
    std::memset(count, 0, sizeof count);
    // Two histograms, alternately: runs of one digit do not wait on their own increments.
    std::size_t j = 0;
    for (; j + 2 <= m; j += 2) {
      ++count[0][(key[j] >> shift) & mask];
      ++count[1][(key[j + 1] >> shift) & mask];
    }
    if (j < m) ++count[0][(key[j] >> shift) & mask];
    std::uint64_t digit = 0;
    std::size_t below = 0;
    for (;; ++digit) {
      const std::size_t c = count[0][digit] + count[1][digit];
      if (below + c > k) break;
      below += c;
    }
    k -= below;
    std::size_t kept = 0;
    for (std::size_t q = 0; q < m; ++q) {  // keep that digit's keys, without a branch
      key[kept] = key[q];
      kept += ((key[q] >> shift) & mask) == digit;
    }
    m = kept;
    top = shift;
  }
  std::nth_element(key.begin(), key.begin() + static_cast<std::ptrdiff_t>(k),
                   key.begin() + static_cast<std::ptrdiff_t>(m));
  double out;
  std::memcpy(&out, &key[k], sizeof out);
  return out;
}

}  // namespace accelbench::calib::stats
