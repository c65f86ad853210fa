#!/usr/bin/env bash
# Accuracy of the reward inference on 7 simulated days under the balance
# controller, and its sensitivity to the GP length scale and the
# jam-density and shockwave hyperparameters (issue: validation). Results go
# to OUT (default /tmp/d2tsc_accuracy); BENCHMARKS.md records a run.
# Takes about half an hour on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/d2tsc_accuracy}
d2tsc=build/apps/d2tsc
mkdir -p "$out"
[ -f "$out/scenario/net.net.xml" ] || $d2tsc scenario --out "$out/scenario" > /dev/null
days="1 2 3 4 5 6 7"
# Two days at a time: libsumo runs one simulation per process.
printf '%s\n' $days | xargs -P 2 -I{} sh -c \
  "[ -f $out/day{}/truth_intervals.csv ] || $d2tsc simulate --scenario $out/scenario --day {} --controller balance --out $out/day{} > $out/day{}.sim.log"

# variant name and extra infer options
variants=(
  "default|"
  "lambda5|--gp-length-scale 5"
  "lambda20|--gp-length-scale 20"
  "spacing7|--jam-spacing 7.0"
  "spacing8|--jam-spacing 8.0"
  "tS20|--starting-wave-time 20"
  "tS30|--starting-wave-time 30"
  "ceres|--method ceres"
)
for v in "${variants[@]}"; do
  name=${v%%|*}
  opts=${v#*|}
  mkdir -p "$out/$name"
  printf '%s\n' $days | xargs -P 2 -I{} sh -c \
    "[ -f $out/$name/day{}/rewards.csv ] || $d2tsc infer --intersection $out/day{}/intersection.json --counts $out/day{}/counts.csv --flows $out/day{}/flows.csv --timing $out/day{}/timing.csv --out $out/$name/day{} --threads 1 $opts > $out/$name/day{}.log 2>&1"
  args=""
  for d in $days; do args="$args --estimates $out/$name/day$d --truth $out/day$d"; done
  echo "== $name ($opts)"
  $d2tsc validate $args --out "$out/$name/validation" | tee "$out/$name/validation.txt"
done
