#!/usr/bin/env bash
# FD calibration validated in SUMO: calibrate on a training day with the
# test days held out (calibrate --holdout: the count fit under the prior and
# the calibrated FD there), then label the held-out days with the calibrated
# FD and with intersection.json's, under the default model and the paper's,
# and validate all four against ground truth. Days come from
# experiments/accuracy.sh (ACC, default /tmp/d2tsc_accuracy): training day
# s1_d4_balance_1.3 (the heaviest, where queues reach the range's end),
# held-out test days s2_d13_balance_1.3 and s2_d17_fixed_1.2. About 6
# minutes on 2 cores.
# Usage: experiments/fd_calibration.sh [ACC] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
acc=${1:-/tmp/d2tsc_accuracy}
out=${2:-/tmp/d2tsc_fd}
d2tsc=$PWD/build/apps/d2tsc
train=$acc/train/s1_d4_balance_1.3
tests="$acc/test/s2_d13_balance_1.3 $acc/test/s2_d17_fixed_1.2"
for d in $train $tests; do
  [ -f "$d/truth_lane_cycles.csv" ] || { echo "missing $d: run experiments/accuracy.sh first" >&2; exit 1; }
done
mkdir -p "$out"
inputs() { echo "--intersection $1/intersection.json --counts $1/counts.csv --flows $1/flows.csv --timing $1/timing.csv"; }
holdout=""
for t in $tests; do holdout="$holdout --holdout $t"; done
$d2tsc calibrate $(inputs "$train") $holdout --out "$out/cal" | tee "$out/calibrate.log"
for model in newell paper; do
  for fd in default calibrated; do
    args=() validate=()
    mkdir -p "$out/$model/$fd"
    [ $fd = calibrated ] && args=(--fd "$out/cal/fd_lanes.json")
    for t in $tests; do
      e=$out/$model/$fd/$(basename "$t")
      [ -f "$e/run.json" ] || $d2tsc infer $(inputs "$t") --model $model "${args[@]}" --out "$e" > "$e.log" 2>&1 || { cat "$e.log"; exit 1; }
      validate+=(--estimates "$e" --truth "$t")
    done
    echo "== $model model, $fd FD"
    $d2tsc validate "${validate[@]}" --out "$out/$model/$fd/validation" | grep -E "^overall|^regime" | tee "$out/$model/$fd/validation.txt"
  done
done
