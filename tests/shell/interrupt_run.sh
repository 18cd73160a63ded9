#!/usr/bin/env bash
# SIGINT and SIGTERM during `accelbench run`: the trials in flight finish, every finished trial
# is on disk (trials.csv a complete, contiguous prefix), summary.json is valid JSON marked
# "complete": false and counts exactly those trials, and the exit status is 130.
set -euo pipefail
source "${ACCELBENCH_SOURCE_DIR:?}/tests/shell/lib/interrupt_lib.sh"

for sig in INT TERM; do
  out="$tmp/run_$sig"
  "$exe" run "$scenario" "${quick[@]}" --trials 1000000 --threads 2 --no-plots --quiet --out "$out" \
    >"$tmp/$sig.log" 2>&1 &
  pid=$!
  wait_for_rows "$out" "$pid" 200 300
  kill -"$sig" "$pid"
  wait_exit "$pid" 120
  [ "$rc" = 130 ] || { cat "$tmp/$sig.log"; fail "SIG$sig: exit $rc, expected 130"; }
  grep -q "interrupted" "$tmp/$sig.log" || fail "SIG$sig: no 'interrupted' message"
  jq -e . "$out/summary.json" >/dev/null || fail "SIG$sig: summary.json is not valid JSON"
  [ "$(jq -r .complete "$out/summary.json")" = false ] || fail "SIG$sig: summary not marked complete: false"
  n="$(check_trials_csv "$out")"
  [ "$n" -gt 0 ] || fail "SIG$sig: no trial on disk"
  [ "$(jq -r .trials "$out/summary.json")" = "$n" ] || fail "SIG$sig: summary counts $(jq -r .trials "$out/summary.json") trials, trials.csv holds $n"
  [ "$(jq -r .trial_end "$out/summary.json")" = "$n" ] || fail "SIG$sig: trial_end != $n"
  [ "$n" -lt 1000000 ] || fail "SIG$sig: the run was not interrupted"
  ls "$out" | grep -q '\.tmp\.' && fail "SIG$sig: temporary file left behind: $(ls "$out")"
  echo "SIG$sig: $n trials on disk, summary complete=false"
done
echo ok
