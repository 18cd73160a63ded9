# Shared by demo.sh, test.sh and fuzz.sh: install what is missing, then configure and build.
# Usage: source scripts/common.sh; accelbench_build BUILD_DIR [cmake args...]
#        accelbench_configure_clang BUILD_DIR SANITIZERS [cmake args...]; accelbench_configure_asan
set -euo pipefail
ACCELBENCH_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

accelbench_build() {
  local build_dir="$1"; shift
  "$ACCELBENCH_ROOT/scripts/deps.sh"
  local jobs; jobs="$(nproc 2>/dev/null || echo 2)"
  if [ ! -f "$build_dir/CMakeCache.txt" ]; then
    echo "configure: $build_dir"
  fi
  cmake -S "$ACCELBENCH_ROOT" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "$@" >"$build_dir.configure.log" 2>&1 || {
    cat "$build_dir.configure.log"; return 1; }
  echo "build: $build_dir (-j$jobs)"
  cmake --build "$build_dir" -j"$jobs"
}

# A clang build with sanitizers, -O1 (the usual level for them: exact stack traces at half the
# build time of -O3): accelbench_configure_clang BUILD_DIR SANITIZERS [cmake args...].
# Clang: on this code its front end takes a third to a half of GCC 12's time (Eigen's
# decompositions), and libFuzzer needs it anyway.
accelbench_configure_clang() {
  local build_dir="$1" sanitizers="$2"; shift 2
  "$ACCELBENCH_ROOT/scripts/deps.sh" clang libclang-rt-14-dev
  mkdir -p "$build_dir"
  echo "configure: $build_dir (clang, -fsanitize=$sanitizers)"
  CC=clang CXX=clang++ cmake -S "$ACCELBENCH_ROOT" -B "$build_dir" -DCMAKE_BUILD_TYPE=Release \
    -DACCELBENCH_SANITIZE="$sanitizers" -DACCELBENCH_BUILD_TESTS=ON -DACCELBENCH_BUILD_BENCH=OFF "$@" \
    >"$build_dir.configure.log" 2>&1 || { cat "$build_dir.configure.log"; return 1; }
}

# The one AddressSanitizer + UBSan build, build-asan/: the test suite and the libFuzzer targets
# in one set of objects, so the sanitizer and fuzz stages compile the libraries once.
# -fsanitize=fuzzer-no-link only adds libFuzzer's coverage counters, which the tests ignore;
# line tables give the fuzzers' reports their source lines.
ACCELBENCH_ASAN_BUILD="$ACCELBENCH_ROOT/build-asan"
accelbench_configure_asan() {
  accelbench_configure_clang "$ACCELBENCH_ASAN_BUILD" address,undefined \
    "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG -gline-tables-only" -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link \
    -DACCELBENCH_FUZZ=ON
}
