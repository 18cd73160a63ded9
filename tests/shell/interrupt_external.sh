#!/usr/bin/env bash
# External estimator programs and the bench's consent and signals:
#   - a scenario naming one is refused without --allow-external, before anything is written,
#     naming the method, the program and the flag; run --resume needs the flag again;
#   - SIGINT/SIGTERM of `accelbench run` stops the running programs and their children (each in
#     a process group of its own, which no terminal or kill of the bench reaches): exit 130, the
#     programs gone within seconds, no trial recorded as failed by the interrupt;
#   - the resumed study runs the interrupted trials again and completes without failures.
set -euo pipefail
source "${ACCELBENCH_SOURCE_DIR:?}/tests/shell/lib/interrupt_lib.sh"

fixture="$src/tests/shell/fixtures/external_sleep_once.sh"
flag="$tmp/sleep.flag"
pids="$tmp/pids"
cat >"$tmp/ext.yaml" <<YAML
name: external_interrupt
seed: 5
schedule: {preset: dodecahedron_20, dwell_s: 3.0, transition_s: 1.0}
sensor: {sample_rate_hz: 100, noise: {noise_density_ug_rthz: 1000}}
calibration:
  methods: [known_pose, external:sleeper]
  external:
    - {name: sleeper, command: "sh '$fixture' '$flag' '$pids' {readings} {schedule} {out}"}
  external_timeout_s: 120
montecarlo: {trials: 6}
YAML

# No consent: refused before anything is written.
set +e
"$exe" run "$tmp/ext.yaml" --threads 2 --no-plots --quiet --out "$tmp/refused" >"$tmp/refused.log" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$tmp/refused.log"; fail "without --allow-external: exit $rc, expected 1"; }
grep -q "'external:sleeper' runs 'sh'" "$tmp/refused.log" || { cat "$tmp/refused.log"; fail "refusal does not name the method and program"; }
grep -q -- "--allow-external" "$tmp/refused.log" || fail "refusal does not say how to allow it"
[ ! -e "$tmp/refused" ] || fail "refused run wrote $(ls -A "$tmp/refused")"
[ ! -e "$pids" ] || fail "the program ran without consent"

for sig in INT TERM; do
  out="$tmp/run_$sig"
  : >"$flag"
  rm -f "$pids"
  "$exe" run "$tmp/ext.yaml" --threads 2 --no-plots --quiet --allow-external --out "$out" >"$tmp/$sig.log" 2>&1 &
  pid=$!
  wait_for_file "$pids" "$pid" 120
  kill -"$sig" "$pid"
  wait_exit "$pid" 30
  [ "$rc" = 130 ] || { cat "$tmp/$sig.log"; fail "SIG$sig: exit $rc, expected 130"; }
  # Every program and sleeper that started is gone within 5 s of the bench's exit.
  for p in $(cat "$pids"); do
    t=0
    while kill -0 "$p" 2>/dev/null; do
      sleep 0.05; t=$((t + 1))
      [ $t -le 100 ] || { kill -KILL "$p" 2>/dev/null; fail "SIG$sig: process $p of an external estimator outlived the bench"; }
    done
  done
  [ "$(jq -r .complete "$out/summary.json")" = false ] || fail "SIG$sig: summary not marked complete: false"
  n="$(check_trials_csv "$out")"
  [ "$n" -lt 6 ] || fail "SIG$sig: the run was not interrupted"
  [ "$(jq -r '.methods["external:sleeper"].failures' "$out/summary.json")" = 0 ] ||
    fail "SIG$sig: the interrupt was recorded as a failure: $(jq -c '.methods["external:sleeper"].failure_reasons' "$out/summary.json")"
  echo "SIG$sig: exit 130, $(wc -w <"$pids") external processes stopped, $n trials kept"
done

# Resume: consent again, then the interrupted trials run (the flag gone: no sleep) and succeed.
rm -f "$flag"
out="$tmp/run_TERM"
set +e
"$exe" run --resume "$out" --quiet --no-plots >"$tmp/resume_refused.log" 2>&1
rc=$?
set -e
[ "$rc" = 1 ] || { cat "$tmp/resume_refused.log"; fail "--resume without --allow-external: exit $rc, expected 1"; }
grep -q -- "--allow-external" "$tmp/resume_refused.log" || fail "--resume refusal does not say how to allow it"
"$exe" run --resume "$out" --quiet --no-plots --allow-external >"$tmp/resume.log" 2>&1 || { cat "$tmp/resume.log"; fail "resume failed"; }
[ "$(jq -r .complete "$out/summary.json")" = true ] || fail "resumed study not complete"
[ "$(check_trials_csv "$out")" = 6 ] || fail "resumed study does not hold 6 trials"
[ "$(jq -r '.methods["external:sleeper"].failures' "$out/summary.json")" = 0 ] ||
  fail "resumed study has failures: $(jq -c '.methods["external:sleeper"].failure_reasons' "$out/summary.json")"
echo ok
