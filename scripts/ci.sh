#!/usr/bin/env bash
# CI: every stage on a clean clone, in order of what they guard:
#   format    clang-format 14 over the project's C++ (scripts/format.sh --check)
#   release   the README's test command (Release build, whole suite through ctest)
#   sanitize  the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer
#   tsan      the tests labelled tsan (the suites that exercise threads) under ThreadSanitizer
#   fuzz      each libFuzzer target for FUZZ_SECONDS (default 60) from its seed corpus
# Each stage's wall time is printed; the first failing stage fails the run.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
stage() {
  local name="$1"; shift
  local t0=$SECONDS
  echo "=== ci: $name"
  "$@"
  echo "=== ci: $name passed in $((SECONDS - t0)) s"
}
stage format ./scripts/format.sh --check
stage release ./scripts/test.sh
stage sanitize ./scripts/test.sh --sanitize
stage tsan ./scripts/test.sh --tsan
stage fuzz ./scripts/test.sh --fuzz
echo "=== ci: all stages passed in ${SECONDS} s"
