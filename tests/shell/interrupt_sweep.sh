#!/usr/bin/env bash
# SIGINT and SIGTERM during `accelbench sweep`: exit 130, the point finished before the signal
# keeps its complete results, the point in progress has a valid summary marked
# "complete": false with every finished trial in its trials.csv, no later point starts, and
# no temporary file is left behind.
set -euo pipefail
source "${ACCELBENCH_SOURCE_DIR:?}/tests/shell/lib/interrupt_lib.sh"

for sig in INT TERM; do
  out="$tmp/sweep_$sig"
  # 3 points of 2000 trials: the signal comes while the second point runs
  "$exe" sweep "$scenario" "${quick[@]}" --vary sensor.noise.noise_density_ug_rthz=500:2000:3:log \
    --trials 2000 --threads 2 --no-plots --quiet --out "$out" >"$tmp/$sig.log" 2>&1 &
  pid=$!
  wait_for_rows "$out/points/001" "$pid" 100 600
  kill -"$sig" "$pid"
  wait_exit "$pid" 120
  [ "$rc" = 130 ] || { cat "$tmp/$sig.log"; fail "SIG$sig: exit $rc, expected 130"; }
  first="$out/points/000/summary.json" second="$out/points/001/summary.json"
  [ "$(jq -r .complete "$first")" = true ] || fail "SIG$sig: the finished point lost its complete summary"
  [ "$(jq -r .trials "$first")" = 2000 ] || fail "SIG$sig: the finished point counts $(jq -r .trials "$first") trials"
  [ "$(check_trials_csv "$out/points/000")" = 2000 ] || fail "SIG$sig: the finished point's trials.csv is not whole"
  jq -e . "$second" >/dev/null || fail "SIG$sig: $second is not valid JSON"
  [ "$(jq -r .complete "$second")" = false ] || fail "SIG$sig: the interrupted point is not marked complete: false"
  n="$(check_trials_csv "$out/points/001")"
  [ "$n" -gt 0 ] && [ "$n" -lt 2000 ] || fail "SIG$sig: the interrupted point holds $n trials"
  [ "$(jq -r .trials "$second")" = "$n" ] || fail "SIG$sig: $second counts $(jq -r .trials "$second") trials, its trials.csv holds $n"
  [ ! -e "$out/points/002" ] || [ ! -e "$out/points/002/summary.json" ] || fail "SIG$sig: a point after the interrupted one ran"
  find "$out" -name '*.tmp.*' | grep -q . && fail "SIG$sig: temporary files left: $(find "$out" -name '*.tmp.*')"
  echo "SIG$sig: point 0 complete (2000 trials), point 1 interrupted at $n trials with complete=false"
done
echo ok
