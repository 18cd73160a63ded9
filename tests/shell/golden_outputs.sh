#!/usr/bin/env bash
# Byte-identity of the command outputs across refactors: runs a fixed set of commands and
# compares the sha256 of every deterministic output file with tests/golden/outputs.sha256.
#   golden_outputs.sh EXE             check (exit 1 on any difference, listing it)
#   golden_outputs.sh EXE --record    rewrite the hash file (a deliberate change of outputs)
# The hashes hold for a Release build on x86-64; they are recorded with the same build type.
#   (under ctest: EXE from $ACCELBENCH_EXE; skipped in sanitizer builds, which are -O1)
set -euo pipefail
exe="${1:-${ACCELBENCH_EXE:-}}"
[ -n "$exe" ] || { echo "usage: golden_outputs.sh EXE [--record]" >&2; exit 2; }
exe="$(cd "$(dirname "$exe")" && pwd)/$(basename "$exe")"
mode="${2:-check}"
if [ -n "${ACCELBENCH_BINARY_DIR:-}" ] && [ -f "$ACCELBENCH_BINARY_DIR/CMakeCache.txt" ]; then
  if grep -qE '^ACCELBENCH_SANITIZE:STRING=.+' "$ACCELBENCH_BINARY_DIR/CMakeCache.txt" ||
     grep -qE '^CMAKE_CXX_FLAGS_RELEASE:STRING=.*-O1' "$ACCELBENCH_BINARY_DIR/CMakeCache.txt"; then
    echo "golden: skipped (the hashes are of the -O3 Release build; this build is instrumented)"
    exit 77
  fi
fi
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
golden="$root/tests/golden/outputs.sha256"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
cd "$root"

run_quiet() { "$exe" "$@" >/dev/null 2>&1 || { echo "golden: command failed: accelbench $*" >&2; exit 1; }; }

# The three studies the redesign is held to, then every shipped scenario at a few trials.
for s in seed_3d_dodecahedron orientation_free_30 six_position; do
  run_quiet run "scenarios/$s.yaml" --trials 100 --seed 7 --threads 2 --no-plots --quiet --out "$work/run100_$s"
done
for f in scenarios/*.yaml; do
  s="$(basename "$f" .yaml)"
  [ "$s" = noise_sweep ] && continue
  run_quiet run "$f" --trials 6 --seed 3 --threads 2 --no-plots --quiet --out "$work/run6_$s"
done
# One trial simulated, then every command that reads it.
run_quiet simulate scenarios/seed_3d_dodecahedron.yaml --trial 4 --out "$work/sim"
run_quiet calibrate --data "$work/sim/imu.csv" --schedule "$work/sim/schedule.csv" --out "$work/cal"
run_quiet apply --calib "$work/cal/known_pose.json" --data "$work/sim/imu.csv" --out "$work/applied.csv"
run_quiet tilt --calib "$work/cal/known_pose.json" --data "$work/sim/imu.csv" --out "$work/tilt"
run_quiet allan --data "$work/sim/imu.csv" --longest-static --out "$work/allan"

cd "$work"
# Figures (png, svg) are left out: they embed gnuplot's version. JSON is hashed with this run's
# directory replaced by WORK and the wall-clock figures (wall_s, *_s of the timing block,
# trials per second, CPU per trial) removed: everything else in it is deterministic.
: >"$work/hashes"
while IFS= read -r f; do
  case "$f" in
    *.json) h="$(sed -E -e "s#$work#WORK#g" \
                 -e '/"(wall_s|simulate_truth_s|trial_loop_s|[a-z_]*trials_per_second|[a-z_]*_us_per_trial)":/d' "$f" | sha256sum)" ;;
    *) h="$(sed -e "s#$work#WORK#g" "$f" | sha256sum)" ;;
  esac
  echo "${h%% *}  $f" >>"$work/hashes"
done < <(find . -type f \( -name '*.csv' -o -name '*.json' -o -name '*.yaml' -o -name '*.dat' -o -name '*.gp' \) | LC_ALL=C sort)
if [ "$mode" = "--record" ]; then
  cp "$work/hashes" "$golden"
  echo "golden: recorded $(wc -l <"$golden") hashes"
  exit 0
fi
if diff -u "$golden" "$work/hashes"; then
  echo "golden: $(wc -l <"$golden") outputs byte-identical"
else
  echo "golden: outputs differ from tests/golden/outputs.sha256 (see the diff above)" >&2
  exit 1
fi
