#!/usr/bin/env bash
# Installs what is missing, builds Release into build/, and runs the main job on the default
# scenario: a Monte Carlo study of the paper's 20-position case against the Cramér–Rao bound.
#   ./scripts/demo.sh [SCENARIO] [OUT_DIR] [TRIALS]
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/common.sh"
cd "$ACCELBENCH_ROOT"
mkdir -p build
accelbench_build build -DACCELBENCH_BUILD_TESTS=OFF -DACCELBENCH_BUILD_BENCH=OFF
exe="$ACCELBENCH_ROOT/build/app/accelbench"
SCENARIO="${1:-scenarios/seed_3d_dodecahedron.yaml}"
OUT="${2:-results/demo}"
TRIALS="${3:-500}"
threads="$(nproc 2>/dev/null || echo 2)"
echo "demo: $("$exe" --version), scenario $SCENARIO, $TRIALS trials on $threads threads"
# --force: a rerun with other arguments replaces the demo's earlier study in OUT (only run's own
# files there are removed)
"$exe" run "$SCENARIO" --trials "$TRIALS" --threads "$threads" --force --out "$OUT"
echo "demo: results in $OUT (summary.json, trials.csv, hist_*.png, tilt.png)"
