#!/usr/bin/env bash
# `accelbench run --resume DIR` after SIGINT and after SIGKILL: the resumed run ends with the
# summary.json of an uninterrupted run, byte for byte apart from the timing keys, and the same
# trials.csv. SIGKILL never leaves a file that parses as a complete summary.
set -euo pipefail
source "${ACCELBENCH_SOURCE_DIR:?}/tests/shell/lib/interrupt_lib.sh"
N="${RESUME_TRIALS:-3000}"
common=("$scenario" "${quick[@]}" --trials "$N" --no-plots --quiet)

"$exe" run "${common[@]}" --threads 2 --out "$tmp/ref" >"$tmp/ref.log" 2>&1 || { cat "$tmp/ref.log"; fail "reference run failed"; }
[ "$(jq -r .complete "$tmp/ref/summary.json")" = true ] || fail "reference summary not complete"
untimed "$tmp/ref/summary.json" >"$tmp/ref.json"

# interrupt_then_resume NAME SIGNAL: a one-thread run stopped by SIGNAL after its first trials,
# then resumed (with another thread count) to the end.
interrupt_then_resume() {
  local name="$1" sig="$2" out="$tmp/$1"
  "$exe" run "${common[@]}" --threads 1 --out "$out" >"$tmp/$name.log" 2>&1 &
  local pid=$!
  wait_for_rows "$out" "$pid" 100 300
  kill -"$sig" "$pid"
  wait_exit "$pid" 120
  if [ "$sig" = KILL ]; then
    [ "$rc" = 137 ] || fail "$name: exit $rc after SIGKILL"
    # Whatever is on disk: no JSON file that parses as a complete summary.
    for j in "$out"/*.json "$out"/*.tmp.*; do
      [ -e "$j" ] || continue
      if jq -e '.complete == true' "$j" >/dev/null 2>&1; then fail "$name: $j parses as complete after SIGKILL"; fi
    done
  else
    [ "$rc" = 130 ] || { cat "$tmp/$name.log"; fail "$name: exit $rc, expected 130"; }
    [ "$(jq -r .complete "$out/summary.json")" = false ] || fail "$name: partial summary not marked incomplete"
  fi
  local done_before; done_before="$(rows_of "$out")"
  [ "$done_before" -gt 0 ] || fail "$name: nothing written before the signal"
  "$exe" run --resume "$out" --threads 2 --quiet --no-plots >"$tmp/$name.resume.log" 2>&1 \
    || { cat "$tmp/$name.resume.log"; fail "$name: run --resume failed"; }
  grep -qi "resum" "$tmp/$name.resume.log" || fail "$name: resume does not say where it continued"
  [ "$(jq -r .complete "$out/summary.json")" = true ] || fail "$name: resumed summary not complete"
  untimed "$out/summary.json" >"$tmp/$name.json"
  diff -u "$tmp/ref.json" "$tmp/$name.json" >"$tmp/$name.diff" || { head -n 40 "$tmp/$name.diff"; fail "$name: resumed summary differs from the uninterrupted one"; }
  cmp "$tmp/ref/trials.csv" "$out/trials.csv" || fail "$name: resumed trials.csv differs from the uninterrupted one"
  echo "$name: resumed after $done_before rows; summary and trials.csv equal to the uninterrupted run"
}

interrupt_then_resume sigint INT
interrupt_then_resume sigkill KILL

# Resuming a complete run changes nothing; resuming a directory without a run is an error.
cp "$tmp/ref/summary.json" "$tmp/ref.before.json"
"$exe" run --resume "$tmp/ref" --quiet --no-plots >"$tmp/again.log" 2>&1 || { cat "$tmp/again.log"; fail "resume of a complete run failed"; }
cmp "$tmp/ref.before.json" "$tmp/ref/summary.json" || fail "resume of a complete run rewrote its summary"
mkdir -p "$tmp/empty"
if "$exe" run --resume "$tmp/empty" --quiet >"$tmp/empty.log" 2>&1; then fail "resume of an empty directory succeeded"; fi
grep -q "summary.json" "$tmp/empty.log" || { cat "$tmp/empty.log"; fail "resume error does not name summary.json"; }
echo ok
