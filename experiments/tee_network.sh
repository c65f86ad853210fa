#!/usr/bin/env bash
# Accuracy on the second bundled network (data/networks/tee, ACCURACY.md):
# a T-junction built from plain XML, run under its own signal program
# (three phases with clearances of their own, the left-turn lane green
# twice per cycle) and its own demand, recorded by `d2tsc record`. Nothing
# was tuned on this network: every day is a test day. Days: SUMO seeds
# 101-108, demand scales 0.8-1.3 of the configuration's, 3 hours each (an
# hour at base demand, a peak hour at 1.35x, an hour at 0.8x). Each day is
# labelled with the default model (newell) and the paper's; `d2tsc
# validate` pools the days.
# Usage: experiments/tee_network.sh [OUT] (default /tmp/d2tsc_tee).
# About 3 minutes on 2 cores.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/d2tsc_tee}
d2tsc=$PWD/build/apps/d2tsc
mkdir -p "$out/net"
cp data/networks/tee/* "$out/net/"
(cd "$out/net" && netconvert -n tee.nod.xml -e tee.edg.xml -x tee.con.xml \
  -i tee.tll.xml -o tee.net.xml > netconvert.log 2>&1)

# seed demand_scale
days="101 0.8
102 0.9
103 1.0
104 1.0
105 1.1
106 1.15
107 1.2
108 1.3"
echo "$days" | xargs -P 2 -L 1 sh -c '
  dir='"$out"'/s$0_x$1
  [ -f $dir/truth_intervals.csv ] ||
    '"$d2tsc"' record --sumocfg '"$out"'/net/tee.sumocfg --tls C --seed $0 \
      --demand-scale $1 --out $dir > $dir.record.log'
for model in newell paper; do
  echo "$days" | xargs -P 2 -L 1 sh -c '
    dir='"$out"'/s$0_x$1
    [ -f $dir/est_'"$model"'/rewards.csv ] ||
      '"$d2tsc"' infer --intersection $dir/intersection.json \
        --counts $dir/counts.csv --flows $dir/flows.csv \
        --timing $dir/timing.csv --model '"$model"' --threads 1 \
        --out $dir/est_'"$model"' > $dir/est_'"$model"'.log 2>&1'
  args=""
  for dir in "$out"/s*/; do
    name=$(basename "$dir")
    args="$args --estimates ${dir}est_$model --truth $dir --label x${name#*_x}"
  done
  echo "== tee, --model $model"
  $d2tsc validate $args --out "$out/validation_$model" |
    tee "$out/validation_$model.txt"
done
