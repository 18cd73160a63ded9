# Shared by demo.sh, test.sh and fuzz.sh: install what is missing, then configure and build.
# Usage: source scripts/common.sh; accelbench_build BUILD_DIR [cmake args...]
#        accelbench_configure_asan            (configures build-asan; see below)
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

# The one AddressSanitizer + UBSan build (clang, -O1, line tables) in build-asan/: the test
# suite and the libFuzzer targets in one set of objects, so the sanitizer and fuzz stages
# compile the libraries once. -fsanitize=fuzzer-no-link only adds libFuzzer's coverage
# counters, which the tests ignore. Clang: on this code its front end takes a third to a
# half of GCC 12's time (Eigen's decompositions), and libFuzzer needs it anyway.
ACCELBENCH_ASAN_BUILD="$ACCELBENCH_ROOT/build-asan"
accelbench_configure_asan() {
  "$ACCELBENCH_ROOT/scripts/deps.sh" clang libclang-rt-14-dev
  mkdir -p "$ACCELBENCH_ASAN_BUILD"
  echo "configure: $ACCELBENCH_ASAN_BUILD (clang, ASan + UBSan, libFuzzer coverage)"
  CC=clang CXX=clang++ cmake -S "$ACCELBENCH_ROOT" -B "$ACCELBENCH_ASAN_BUILD" -DCMAKE_BUILD_TYPE=Release \
    "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG -gline-tables-only" -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link \
    -DACCELBENCH_SANITIZE=address,undefined -DACCELBENCH_FUZZ=ON -DACCELBENCH_BUILD_TESTS=ON \
    -DACCELBENCH_BUILD_BENCH=OFF >"$ACCELBENCH_ASAN_BUILD.configure.log" 2>&1 || {
    cat "$ACCELBENCH_ASAN_BUILD.configure.log"; return 1; }
}
