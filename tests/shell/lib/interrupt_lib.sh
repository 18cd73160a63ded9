# Helpers of the interruption tests (tests/shell/interrupt_*.sh, resume_*.sh). Sourced, not run.
# Every wait polls with a hard limit; nothing sleeps blindly.
exe="${ACCELBENCH_EXE:?ACCELBENCH_EXE not set}"
src="${ACCELBENCH_SOURCE_DIR:?ACCELBENCH_SOURCE_DIR not set}"
command -v jq >/dev/null 2>&1 || { echo "jq not installed: skip"; exit 77; }
scenario="$src/scenarios/seed_3d_dodecahedron.yaml"
# Long enough to take a while, cheap enough for a sanitizer build: the paper's 20 poses with
# short dwells (the detector still finds every pose: 2 s dwell, 0.5 s window, 1 s minimum).
quick=(--set schedule.dwell_s=2.0 --set schedule.transition_s=1.0)

tmp="$(mktemp -d)"
trap 'for p in $(jobs -p); do kill -KILL "$p" 2>/dev/null || true; done; rm -rf "$tmp"' EXIT

fail() { echo "FAIL: $*" >&2; exit 1; }

# Data rows of trials.csv (0 when absent).
rows_of() { [ -f "$1/trials.csv" ] && echo $(( $(wc -l <"$1/trials.csv") - 1 )) || echo 0; }

# wait_for_rows DIR PID N LIMIT_S: until DIR/trials.csv has more than N data rows; fails if the
# process ends first or the limit passes.
wait_for_rows() {
  local dir="$1" pid="$2" n="$3" limit="$4" t=0
  while [ "$(rows_of "$dir")" -le "$n" ]; do
    kill -0 "$pid" 2>/dev/null || fail "process $pid ended before trials.csv grew past $n rows"
    sleep 0.05; t=$((t + 1))
    [ $t -le $((limit * 20)) ] || fail "trials.csv did not grow past $n rows in ${limit}s"
  done
}

# wait_for_file PATH PID LIMIT_S
wait_for_file() {
  local path="$1" pid="$2" limit="$3" t=0
  while [ ! -f "$path" ]; do
    kill -0 "$pid" 2>/dev/null || fail "process $pid ended before $path appeared"
    sleep 0.05; t=$((t + 1))
    [ $t -le $((limit * 20)) ] || fail "$path did not appear in ${limit}s"
  done
}

# wait_exit PID LIMIT_S: sets rc to the exit status (fails, killing it, if it does not end in
# time). Not in a $(...) subshell: only this shell can wait for its own child.
wait_exit() {
  local pid="$1" limit="$2" t=0
  while kill -0 "$pid" 2>/dev/null && [ "$(ps -o stat= -p "$pid" 2>/dev/null | cut -c1)" != Z ]; do
    sleep 0.05; t=$((t + 1))
    if [ $t -gt $((limit * 20)) ]; then kill -KILL "$pid" 2>/dev/null; fail "process $pid did not end ${limit}s after the signal"; fi
  done
  rc=0; wait "$pid" || rc=$?
}

# check_trials_csv DIR: every line complete (ends in a newline), trial ids a contiguous prefix
# 0..n-1 in order; prints n.
check_trials_csv() {
  local f="$1/trials.csv"
  [ -f "$f" ] || fail "$f missing"
  [ "$(tail -c 1 "$f" | od -An -c | tr -d ' ')" = '\n' ] || fail "$f ends in a truncated line"
  awk -F, 'BEGIN { last = -1; expect = 0 }
           NR == 1 { next }
           $1 != last { if ($1 != expect) { printf "trial %s where %d was expected\n", $1, expect; bad = 1; exit 1 }
                        last = $1; expect++ }
           END { if (!bad) print expect }' "$f" || fail "$f: trial ids not a contiguous prefix"
}

# Summary without its timing keys (what must match byte for byte between runs).
untimed() { jq -S 'del(.threads, .wall_s, .trials_per_second, .timing)' "$1"; }
