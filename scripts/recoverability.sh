#!/usr/bin/env bash
# Writes docs/recoverability.md: for every injected term of the sensor model, the study that
# recovers it and its measured efficiency and 95 % coverage, or why no schedule can.
#
#   scripts/recoverability.sh [--exe build/app/accelbench] [--trials 2000] [--threads 2]
#                             [--work DIR] [--out docs/recoverability.md]
#
# The rows are scripts/recoverability.tsv (term, field, scenario, method, parameters, overrides,
# reason). Each distinct (scenario, method, overrides) is one `accelbench run` (seed 1, no
# plots) whose summary.json the row's figures are read from with jq. A row whose scenario file
# or method does not exist, or whose study gives no truth or bound for its parameters, is
# written "not yet recovered: <why>", never with a number. Every value of the table reaches
# the executable as one argument (no eval, no word splitting of file contents).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
exe="$root/build/app/accelbench"
trials=2000
threads=2
work=""
reuse=0  # --reuse: keep a study of --work whose complete summary.json is there (its directory is named by the study)
out="$root/docs/recoverability.md"
rows="$root/scripts/recoverability.tsv"
while [ $# -gt 0 ]; do
  case "$1" in
    --exe) exe="$2"; shift 2 ;;
    --trials) trials="$2"; shift 2 ;;
    --threads) threads="$2"; shift 2 ;;
    --work) work="$2"; shift 2 ;;
    --reuse) reuse=1; shift ;;
    --out) out="$2"; shift 2 ;;
    --rows) rows="$2"; shift 2 ;;
    *) echo "recoverability: unknown option '$1'" >&2; exit 2 ;;
  esac
done
case "$trials" in '' | *[!0-9]*) echo "recoverability: --trials '$trials': expected a positive integer" >&2; exit 2 ;; esac
case "$threads" in '' | *[!0-9]*) echo "recoverability: --threads '$threads': expected a positive integer" >&2; exit 2 ;; esac
[ -x "$exe" ] || { echo "recoverability: no executable at $exe (build first, or --exe)" >&2; exit 2; }
command -v jq >/dev/null || { echo "recoverability: needs jq (scripts/deps.sh installs it)" >&2; exit 2; }
if [ -z "$work" ]; then
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
fi
mkdir -p "$work"
cd "$root"

# Allowances of the figures at T trials: coverage ± 1.96 √(0.95·0.05/T); efficiency (an rmse
# over T errors against a bound) ± 1.96/√(2T).
cov_allow="$(awk -v t="$trials" 'BEGIN { printf "%.3f", 1.96 * sqrt(0.95 * 0.05 / t) }')"
eff_allow="$(awk -v t="$trials" 'BEGIN { printf "%.3f", 1.96 / sqrt(2 * t) }')"

# study_dir KEY: the directory of one study, run once.
declare -A ran=() run_error=() run_seconds=()
run_study() {  # scenario method overrides -> sets $study (directory) or run_error[$key]
  local scenario="$1" method="$2" overrides="$3"
  local key="$scenario|$method|$overrides"
  # Named by a hash of the study itself, so --reuse can only find the same study.
  study="$work/study_$(printf '%s|%s' "$key" "$trials" | sha256sum | cut -c1-16)"
  if [ -n "${ran[$key]:-}" ]; then
    study="${ran[$key]}"
    return
  fi
  ran[$key]="$study"
  local args=(run "scenarios/$scenario.yaml" --method "$method" --trials "$trials" --threads "$threads"
    --seed 1 --no-plots --quiet --force --out "$study")
  if [ "$overrides" != "-" ]; then
    local rest="$overrides" one
    while [ -n "$rest" ]; do
      one="${rest%% ; *}"
      [ "$one" = "$rest" ] && rest="" || rest="${rest#* ; }"
      args+=(--set "$one")
    done
  fi
  local t0 t1
  t0="$(date +%s)"
  if [ "$reuse" = 1 ] && [ "$(jq -r .complete "$study/summary.json" 2>/dev/null)" = true ]; then
    run_seconds[$key]=0
    return
  fi
  if ! "$exe" "${args[@]}" >"$study.log" 2>&1; then
    run_error[$key]="$(grep -m1 -iE 'error|unknown' "$study.log" || head -n1 "$study.log")"
  fi
  t1="$(date +%s)"
  run_seconds[$key]=$((t1 - t0))
  echo "recoverability: $scenario / $method ($trials trials): $((t1 - t0)) s" >&2
}

# One parameter's figures: "eff cov n" (null for none) from summary.json.
figures() {  # summary method parameter
  jq -r --arg m "$2" --arg p "$3" \
    '.methods[$m].parameters[$p] // empty | "\(.efficiency) \(.coverage95) \(.n) \(.truth_mean) \(.rmse)"' "$1"
}

fmt3() { awk -v x="$1" 'BEGIN { if (x == "null" || x == "") print "none"; else printf "%.3f", x }'; }

table="$work/table.md"
: >"$table"
total_s=0
# quote CHECK: what an estimator says, from its result of one simulated trial of the scenario.
quote() {  # scenario/method
  local sc="${1%%/*}" m="${1#*/}" d="$work/check_${1//\//_}"
  [ -f "scenarios/$sc.yaml" ] || { echo "(no scenario $sc)"; return; }
  "$exe" simulate "scenarios/$sc.yaml" --trial 0 --force --out "$d/sim" >/dev/null 2>&1 &&
    "$exe" calibrate --data "$d/sim/imu.csv" --schedule "$d/sim/schedule.csv" --method "$m" --no-plots --force \
      --out "$d/cal" >/dev/null 2>&1 ||
    { echo "(calibrate $m failed)"; return; }
  jq -r '(.notes + [.observability.reason]) | map(select(. != null and . != "")) | join("; ")' "$d/cal/$m.json"
}

while IFS=$'\t' read -r term field scenario method params overrides reason check; do
  case "$term" in '' | '#'*) continue ;; esac
  cell_study="–"
  cell_fig=""
  if [ "$scenario" = "-" ]; then
    case "$reason" in
      "no estimator"*) cell_fig="not yet recovered: $reason" ;;
      *) cell_fig="not recoverable: $reason" ;;
    esac
    if [ "${check:--}" != "-" ]; then
      cell_fig="$cell_fig. \`${check%%/*}\` / \`${check#*/}\` says: \"$(quote "$check")\""
    fi
  elif [ ! -f "scenarios/$scenario.yaml" ]; then
    cell_study="\`$scenario\` / \`$method\`"
    cell_fig="not yet recovered: no scenario $scenario in scenarios/"
  else
    run_study "$scenario" "$method" "$overrides"
    key="$scenario|$method|$overrides"
    cell_study="\`$scenario\` / \`$method\`"
    [ "$overrides" != "-" ] && cell_study="$cell_study with \`${overrides// ; /\`, \`}\`"
    if [ -n "${run_error[$key]:-}" ]; then
      cell_fig="not yet recovered: the study does not run: ${run_error[$key]}"
    else
      parts=()
      missing=()
      IFS=',' read -r -a plist <<<"$params"
      for p in "${plist[@]}"; do
        read -r eff cov n truth rmse <<<"$(figures "$study/summary.json" "$method" "$p")" || true
        if [ -z "${n:-}" ]; then
          missing+=("$p (not in the estimate)")
        elif [ "$truth" = "null" ]; then
          missing+=("$p (no truth: no truth family for $method)")
        elif [ "$eff" = "null" ] && [ "$reason" = "-" ]; then
          missing+=("$p (no bound)")
        else
          if [ "$eff" = "null" ]; then  # no bound: the relative rmse instead
            parts+=("$p rmse/truth $(awk -v r="$rmse" -v t="$truth" 'BEGIN { printf "%.3f", r / t }') / $(fmt3 "$cov")")
          else
            parts+=("$p $(fmt3 "$eff") / $(fmt3 "$cov")")
          fi
        fi
        unset eff cov n truth rmse
      done
      if [ ${#parts[@]} -gt 0 ]; then
        cell_fig="$(IFS=';'; echo "${parts[*]}" | sed 's/;/; /g')"
      fi
      if [ ${#missing[@]} -gt 0 ]; then
        [ -n "$cell_fig" ] && cell_fig="$cell_fig; "
        cell_fig="${cell_fig}not yet recovered: $(IFS=';'; echo "${missing[*]}" | sed 's/;/; /g')"
      fi
      [ "$reason" != "-" ] && cell_fig="$cell_fig ($reason)"
    fi
  fi
  printf '| %s | `%s` | %s | %s |\n' "$term" "$field" "$cell_study" "${cell_fig//|/\\|}" >>"$table"
done <"$rows"
for k in "${!run_seconds[@]}"; do total_s=$((total_s + run_seconds[$k])); done

{
  echo "# Recoverability of the sensor model's terms"
  echo
  echo "Generated by \`scripts/recoverability.sh\` (rows: \`scripts/recoverability.tsv\`) from real studies:"
  echo "each \`accelbench run SCENARIO --method M --trials $trials --threads $threads --seed 1\`, figures from"
  echo "its \`summary.json\`. Do not edit by hand; re-run the script."
  echo
  echo "Figures per parameter: efficiency (rmse / Cramér–Rao sd; 1 is the bound) / coverage95 (share"
  echo "of trials with |error| ≤ 1.96 × the estimator's own standard error). At $trials trials the"
  echo "sampling allowance is ± $eff_allow on the efficiency and ± $cov_allow on the coverage"
  echo "(0.95 ± $cov_allow). Where no bound is claimed the figure is rmse/truth instead of the"
  echo "efficiency. \"not yet recovered\" says what is missing in this version; \"not"
  echo "recoverable\" says why no schedule of this bench can."
  echo
  echo "| term | field | scenario / method | efficiency / coverage95 per parameter |"
  echo "|---|---|---|---|"
  cat "$table"
  echo
  echo "The studies took $total_s s in all (${#ran[@]} studies, $threads threads)."
} >"$out"
echo "recoverability: wrote $out ($total_s s of studies)" >&2
