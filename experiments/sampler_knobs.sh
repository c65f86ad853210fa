#!/usr/bin/env bash
# Sampler settings on the training days: labels the six training days of
# experiments/accuracy.sh (seed 1, days 1-6) with `d2tsc infer --threads 1`
# and the given flags, two days at a time. It prints the CPU seconds, the
# lane-cycles whose chains ran on after failed diagnostics, and the
# lane-cycles still flagged rhat and low_ess (BENCHMARKS.md, "Sampler knobs"),
# then validates the six days pooled ($out/validation.txt) and prints the
# model's rows per regime and the 5-min totals (ACCURACY.md's tables).
# Only the training days: a setting is chosen on them, and the test days
# are run once with the chosen one.
# Usage: experiments/sampler_knobs.sh NAME [infer flags...]
#   ACCURACY_DIR (default /tmp/d2tsc_accuracy): accuracy.sh's output
#   D2TSC (default build/apps/d2tsc)
#   outputs go to $ACCURACY_DIR/knobs/NAME/<day>
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 1 ] || { echo "usage: $0 NAME [infer flags...]" >&2; exit 2; }
name=$1
shift
root=${ACCURACY_DIR:-/tmp/d2tsc_accuracy}
d2tsc=$(realpath "${D2TSC:-build/apps/d2tsc}")
out="$root/knobs/$name"
days=$(ls -d "$root"/train/s1_d*[0-9] 2>/dev/null) ||
  { echo "$0: no training days under $root/train (run experiments/accuracy.sh)" >&2; exit 1; }
mkdir -p "$out"
export d2tsc out
printf '%s\n' $days | xargs -P 2 -I{} bash -c '
  set -eo pipefail
  dir="$1"; shift; day=$(basename "$dir")
  /usr/bin/time -f "%U %S" -o "$out/$day.time" "$d2tsc" infer \
    --intersection "$dir/intersection.json" --counts "$dir/counts.csv" \
    --flows "$dir/flows.csv" --timing "$dir/timing.csv" --threads 1 "$@" \
    --out "$out/$day" > "$out/$day.log" 2>&1' _ {} "$@"
cpu=$(cat "$out"/*.time | awk '{s += $1 + $2} END {printf "%.0f", s}')
grep -h -o 'fitted [0-9]*\|low_ess [0-9]*\|rhat [0-9]*\|diagnostics [0-9]*' \
  "$out"/*.log |
  awk -v name="$name" -v cpu="$cpu" '{a[$1] += $2}
    END {printf "%s: CPU %s s; lane-cycles %d, rerun %d (%.1f%%); flagged rhat %d, low_ess %d\n",
         name, cpu, a["fitted"], a["diagnostics"],
         100 * a["diagnostics"] / a["fitted"], a["rhat"], a["low_ess"]}'
args=()
for dir in $days; do
  day=$(basename "$dir")
  args+=(--estimates "$out/$day" --truth "$dir"
         --label "$(echo "$day" | cut -d_ -f3)_$(echo "$day" | cut -d_ -f4)")
done
"$d2tsc" validate "${args[@]}" --out "$out/validation" > "$out/validation.txt"
grep -E '^(regime|overall) ' "$out/validation.txt" | grep ' model '
