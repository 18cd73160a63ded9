#!/usr/bin/env bash
# Builds the libFuzzer targets in the clang ASan + UBSan build (build-asan/, scripts/common.sh;
# already built when the sanitizer stage ran first) and runs each for a
# bounded time from its committed seed corpus (tests/fuzz/corpus/<target>/), after replaying
# the committed crash inputs (tests/fuzz/regressions/<target>/).
#   FUZZ_SECONDS   time per target (default 60)
#   FUZZ_TIMEOUT   per-input time limit in seconds, beyond which an input counts as a hang (default 10)
#   FUZZ_TARGETS   targets to run (default: fuzz_scenario fuzz_readers fuzz_expressions fuzz_writers)
# Fails on any crash, hang, sanitizer report, leak, out-of-memory or uncaught exception;
# the offending input is left in build-fuzz/artifacts/<target>/.
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/common.sh"
ROOT="$ACCELBENCH_ROOT"
cd "$ROOT"

seconds="${FUZZ_SECONDS:-60}"
timeout_s="${FUZZ_TIMEOUT:-10}"
targets=(${FUZZ_TARGETS:-fuzz_scenario fuzz_readers fuzz_expressions fuzz_writers})
build="$ACCELBENCH_ASAN_BUILD"   # shared with the sanitizer stage (common.sh)
work_root="$ROOT/build-fuzz"     # corpora grown by the runs and failing inputs
jobs="$(nproc 2>/dev/null || echo 2)"

accelbench_configure_asan
echo "build: fuzz targets in $build (-j$jobs)"
cmake --build "$build" --target "${targets[@]}" -j"$jobs"

export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:allocator_may_return_null=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
status=0
for t in "${targets[@]}"; do
  exe="$build/tests/fuzz/$t"
  seeds="$ROOT/tests/fuzz/corpus/$t"
  regressions="$ROOT/tests/fuzz/regressions/$t"
  work="$work_root/corpus/$t"          # grows during the run; the committed seeds stay as they are
  artifacts="$work_root/artifacts/$t/"
  mkdir -p "$work" "$artifacts"
  log="$work_root/$t.log"

  # Replay the committed crash inputs first: each must now pass.
  mapfile -t old < <(find "$regressions" -type f ! -name '*.md' 2>/dev/null | sort)
  if [ ${#old[@]} -gt 0 ]; then
    if ! "$exe" -timeout="$timeout_s" "${old[@]}" >"$work_root/$t.regressions.log" 2>&1; then
      echo "fuzz: $t: a committed regression input fails again:"; tail -n 40 "$work_root/$t.regressions.log"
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
