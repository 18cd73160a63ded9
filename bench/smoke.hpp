#pragma once
// ACCELBENCH_BENCH_SMOKE set: every benchmark runs once at a small size. CI runs the benchmarks
// that way (ctest label bench) to see that they build and run; no figure comes from it.
#include <cstddef>
#include <cstdlib>

namespace accelbench::bench {

inline bool smoke() {
  static const bool s = std::getenv("ACCELBENCH_BENCH_SMOKE") != nullptr;
  return s;
}

/// The full size for a measurement, the small one for a smoke run.
template <class T>
T size(T full, T small) {
  return smoke() ? small : full;
}

}  // namespace accelbench::bench
