#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs each for a
# bounded time from its committed seed corpus (tests/fuzz/corpus/<target>/), after replaying
# the committed crash inputs (tests/fuzz/regressions/<target>/).
#   FUZZ_SECONDS   time per target (default 60)
#   FUZZ_TIMEOUT   per-input time limit in seconds, beyond which an input counts as a hang (default 10)
#   FUZZ_TARGETS   targets to run (default: fuzz_scenario fuzz_readers fuzz_expressions fuzz_writers)
# Fails on any crash, hang, sanitizer report, leak, out-of-memory or uncaught exception;
# the offending input is left in build-fuzz/artifacts/<target>/.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

seconds="${FUZZ_SECONDS:-60}"
timeout_s="${FUZZ_TIMEOUT:-10}"
targets=(${FUZZ_TARGETS:-fuzz_scenario fuzz_readers fuzz_expressions fuzz_writers})
build="$ROOT/build-fuzz"
jobs="$(nproc 2>/dev/null || echo 2)"

"$ROOT/scripts/deps.sh" clang libclang-rt-14-dev

mkdir -p "$build"
echo "configure: $build (clang, libFuzzer, ASan+UBSan)"
# -O1 with line tables only: what libFuzzer and the sanitizers need for exact reports, at a
# fraction of the build time of -O2 -g on two cores.
CC=clang CXX=clang++ cmake -S "$ROOT" -B "$build" -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG -gline-tables-only" \
  -DACCELBENCH_FUZZ=ON -DACCELBENCH_BUILD_TESTS=OFF -DACCELBENCH_BUILD_BENCH=OFF -DACCELBENCH_UNITY=ON \
  -DACCELBENCH_SANITIZE=address,undefined -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link \
  >"$build.configure.log" 2>&1 || { cat "$build.configure.log"; exit 1; }
echo "build: fuzz targets (-j$jobs)"
cmake --build "$build" --target "${targets[@]}" -j"$jobs"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/$t"
  seeds="$ROOT/tests/fuzz/corpus/$t"
  regressions="$ROOT/tests/fuzz/regressions/$t"
  work="$build/corpus/$t"          # grows during the run; the committed seeds stay as they are
  artifacts="$build/artifacts/$t/"
  mkdir -p "$work" "$artifacts"
  log="$build/$t.log"

  # Replay the committed crash inputs first: each must now pass.
  mapfile -t old < <(find "$regressions" -type f ! -name '*.md' 2>/dev/null | sort)
  if [ ${#old[@]} -gt 0 ]; then
    if ! "$exe" -timeout="$timeout_s" "${old[@]}" >"$build/$t.regressions.log" 2>&1; then
      echo "fuzz: $t: a committed regression input fails again:"; tail -n 40 "$build/$t.regressions.log"
      status=1; continue
    fi
  fi

  echo "fuzz: $t for ${seconds}s (per-input timeout ${timeout_s}s)"
  set +e
  "$exe" -max_total_time="$seconds" -timeout="$timeout_s" -rss_limit_mb=2048 -max_len=8192 \
    -print_final_stats=1 -artifact_prefix="$artifacts" "$work" "$seeds" >"$log" 2>&1
  rc=$?
  set -e
  execs="$(grep -Eo 'stat::number_of_executed_units: *[0-9]+' "$log" | grep -Eo '[0-9]+$' || echo '?')"
  cov="$(grep -Eo 'cov: [0-9]+' "$log" | tail -n 1 || true)"
  if [ $rc -ne 0 ] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:|terminate called|uncaught exception' "$log"; then
    echo "fuzz: $t FAILED (exit $rc) after $execs runs; input in $artifacts"
    grep -nE 'ERROR|runtime error|terminate called|what\(\)|SUMMARY|Test unit written' "$log" | head -n 20
    tail -n 60 "$log"
    status=1
  else
    echo "fuzz: $t ok: $execs runs, $cov, corpus $(find "$work" -type f | wc -l) files"
  fi
done
exit $status
