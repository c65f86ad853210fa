#!/usr/bin/env bash
# Accuracy of the reward inference against SUMO ground truth (ACCURACY.md),
# on two sets of days that share nothing but the scenario:
#   train: seed 1, days 1-6, the days defaults were tuned on;
#   test:  seeds 2 and 3, days 11-27, never looked at while tuning.
# Each set mixes the three controllers and demand scales 0.8-1.3. Every day
# is labelled with the default model (newell) and the paper's (--model
# paper); `d2tsc validate` pools each set and gives every metric overall,
# per regime and per controller_scale label, next to the naive estimator.
# Usage: experiments/accuracy.sh [OUT] (default /tmp/d2tsc_accuracy).
# About 40 minutes on 2 cores: 20 simulated days, 40 labelled ones.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/d2tsc_accuracy}
d2tsc=$PWD/build/apps/d2tsc
mkdir -p "$out/train" "$out/test"
[ -f "$out/scenario/net.net.xml" ] ||
  $d2tsc scenario --out "$out/scenario" > /dev/null

# set seed day controller demand_scale
days="train 1 1 balance 1.0
train 1 2 webster 1.15
train 1 3 fixed 0.8
train 1 4 balance 1.3
train 1 5 webster 0.9
train 1 6 fixed 1.0
test 2 11 balance 0.8
test 2 12 balance 1.0
test 2 13 balance 1.3
test 2 14 webster 0.9
test 2 15 webster 1.15
test 2 16 fixed 1.0
test 2 17 fixed 1.2
test 3 21 balance 1.1
test 3 22 webster 1.0
test 3 23 webster 1.3
test 3 24 fixed 0.85
test 3 25 fixed 1.15
test 3 26 balance 0.9
test 3 27 webster 0.8"

# One simulation per process (libsumo), two at a time.
echo "$days" | xargs -P 2 -L 1 sh -c '
  dir='"$out"'/$0/s$1_d$2_$3_$4
  [ -f $dir/truth_intervals.csv ] ||
    '"$d2tsc"' simulate --scenario '"$out"'/scenario --seed $1 --day $2 \
      --controller $3 --demand-scale $4 --out $dir > $dir.sim.log'

for model in newell paper; do
  echo "$days" | xargs -P 2 -L 1 sh -c '
    dir='"$out"'/$0/s$1_d$2_$3_$4
    [ -f $dir/est_'"$model"'/rewards.csv ] ||
      '"$d2tsc"' infer --intersection $dir/intersection.json \
        --counts $dir/counts.csv --flows $dir/flows.csv \
        --timing $dir/timing.csv --model '"$model"' --threads 1 \
        --out $dir/est_'"$model"' > $dir/est_'"$model"'.log 2>&1'
  for set in train test; do
    args=""
    for dir in "$out/$set"/*/; do
      name=$(basename "$dir")
      args="$args --estimates ${dir}est_$model --truth $dir"
      args="$args --label $(echo "$name" | cut -d_ -f3)_$(echo "$name" | cut -d_ -f4)"
    done
    echo "== $set, --model $model"
    # The training days also refit the interval calibration
    # (estimation/uncertainty/interval_calibration_default.cc holds the
    # one this wrote); the test days never do.
    fit=""
    [ "$set$model" = trainnewell ] &&
      fit="--fit-intervals $out/interval_calibration.json"
    $d2tsc validate $args $fit --out "$out/validation_${set}_$model" |
      tee "$out/validation_${set}_$model.txt"
    # The same against the old truth definition (the farthest halted
    # vehicle), to see what the definition changes.
    $d2tsc validate $args --truth-queue max_halted_m \
      --out "$out/validation_${set}_${model}_halted" \
      > "$out/validation_${set}_${model}_halted.txt"
  done
done
