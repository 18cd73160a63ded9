#!/usr/bin/env bash
# Installs what is missing, builds everything and runs the whole suite with ctest.
#   ./scripts/test.sh             Release build in build/, full suite
#   ./scripts/test.sh --sanitize  AddressSanitizer + UBSan build (clang) in build-asan/, the suite but `slow`
#   ./scripts/test.sh --tsan      ThreadSanitizer build in build-tsan/, the parallel study tests
#   ./scripts/test.sh --fuzz      libFuzzer targets (in build-asan/), bounded run from the seed corpus
#   ./scripts/test.sh --ci        every CI stage in order (scripts/ci.sh; what .ci/run runs)
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/common.sh"
cd "$ACCELBENCH_ROOT"

if [ "${1:-}" = "--ci" ]; then exec "$ACCELBENCH_ROOT/scripts/ci.sh"; fi

mode="release"
[ "${1:-}" = "--sanitize" ] && mode="asan"
[ "${1:-}" = "--tsan" ] && mode="tsan"
[ "${1:-}" = "--fuzz" ] && mode="fuzz"

jobs="$(nproc 2>/dev/null || echo 2)"
case "$mode" in
  release)
    mkdir -p build
    # Explicit: demo.sh shares build/ and configures it without tests.
    accelbench_build build -DACCELBENCH_BUILD_TESTS=ON -DACCELBENCH_BUILD_BENCH=ON
    cd build && ctest --output-on-failure -j"$jobs" --timeout 900
    ;;
  asan)
    # Shared with the fuzz stage (common.sh).
    accelbench_configure_asan
    echo "build: build-asan (-j$jobs)"
    cmake --build build-asan -j"$jobs"
    cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
      ctest --output-on-failure -j"$jobs" --timeout 1800 -LE slow
    ;;
  tsan)
    # The tests labelled tsan (tests/CMakeLists.txt: the suites that exercise threads), built
    # from the test files that hold them (target tsan_tests).
    accelbench_configure_clang build-tsan thread "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG"
    echo "build: build-tsan (tsan_tests, -j$jobs)"
    cmake --build build-tsan --target tsan_tests -j"$jobs"
    cd build-tsan && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
      ctest --output-on-failure -j"$jobs" --timeout 1800 -L tsan --no-tests=error
    ;;
  fuzz)
    "$ACCELBENCH_ROOT/scripts/fuzz.sh"
    ;;
esac
