#!/usr/bin/env bash
# The figures of docs/real-data.md: writes each class of the real-data corpus
# (tests/support/real_corpus.hpp), calibrates it with default options and keeps calibrate's
# intervals figure (readings with the detected static intervals shaded) as
# docs/figures/real-data/<class>.png, and the printed output as <class>.txt beside it.
#   ./scripts/real_data_figures.sh [BUILD_DIR]     (BUILD_DIR with tests built; default build)
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$root/build}"
exe="$build/app/accelbench"
tool="$build/tests/write_real_corpus"
[ -x "$exe" ] && [ -x "$tool" ] || { echo "build accelbench and write_real_corpus in $build first" >&2; exit 1; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
out="$root/docs/figures/real-data"
mkdir -p "$out"
"$tool" "$work/corpus" >/dev/null
for truth in "$work"/corpus/*.truth; do
  name="$(basename "$truth" .truth)"
  file="$(sed -n 's/^file //p' "$truth")"
  units="$(sed -n 's/^units //p' "$truth")"
  args=(calibrate --data "$work/corpus/$file" --out "$work/$name")
  [ "$units" = mps2 ] || args+=(--units "$units")
  "$exe" "${args[@]}" >"$work/$name.log" 2>&1 || true
  sed "s|$work/corpus/||g; s|$work/||g" "$work/$name.log" >"$out/$name.txt"
  if [ -f "$work/$name/intervals.png" ]; then
    cp "$work/$name/intervals.png" "$out/$name.png"
    echo "$out/$name.png"
  else
    echo "$name: no figure (see $out/$name.txt)" >&2
  fi
done
