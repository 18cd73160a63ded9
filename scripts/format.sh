#!/usr/bin/env bash
# clang-format over the project's C++ (.clang-format: Google style, 110 columns).
#   ./scripts/format.sh           reformat in place
#   ./scripts/format.sh --check   list the files that differ and fail (the CI stage)
# The version is pinned: another clang-format formats some constructs differently.
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/common.sh"
cd "$ACCELBENCH_ROOT"
"$ACCELBENCH_ROOT/scripts/deps.sh" clang-format-14 >/dev/null
cf=clang-format-14
mapfile -t files < <(git ls-files -- 'model/*' 'sim/*' 'calib/*' 'study/*' 'app/*' 'tests/*' 'bench/*' |
  grep -E '\.(cpp|hpp|h)$')
if [ "${1:-}" = "--check" ]; then
  bad=()
  for f in "${files[@]}"; do
    "$cf" --style=file "$f" | cmp -s - "$f" || bad+=("$f")
  done
  if [ ${#bad[@]} -gt 0 ]; then
    echo "format: ${#bad[@]} of ${#files[@]} files differ from clang-format (run ./scripts/format.sh):"
    printf '  %s\n' "${bad[@]}"
    exit 1
  fi
  echo "format: ${#files[@]} files formatted"
else
  # Only the files that differ are rewritten: an unchanged file keeps its mtime (no rebuild).
  n=0
  for f in "${files[@]}"; do
    if ! "$cf" --style=file "$f" | cmp -s - "$f"; then
      "$cf" --style=file -i "$f"
      n=$((n + 1))
    fi
  done
  echo "format: reformatted $n of ${#files[@]} files"
fi
