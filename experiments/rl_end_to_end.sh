#!/usr/bin/env bash
# Short end-to-end run of the offline RL pipeline (issue: offline RL):
# simulate historical days under conventional controllers, label them with
# d2tsc infer (estimated rewards, never ground truth), build the dataset,
# train every learner a few thousand steps, and evaluate each policy in the
# SUMO closed loop on held-out days next to the fixed and conventional
# controllers. Results go to OUT (default /tmp/d2tsc_rl); BENCHMARKS.md
# records a run. About 70 minutes on 2 cores, CQL most of it.
#
#   experiments/rl_end_to_end.sh [OUT] [STEPS]
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/d2tsc_rl}
steps=${2:-10000}
d2tsc=$PWD/build/apps/d2tsc
mkdir -p "$out"
[ -f "$out/scenario/net.net.xml" ] || $d2tsc scenario --out "$out/scenario" > /dev/null

# Historical days: the balance controller on odd days, Webster on even days,
# so the dataset holds more than one behaviour policy. Days 7 and 8 are held
# out for evaluation and never simulated here.
train_days="1 2 3 4 5 6"
controller_of() { if [ $(($1 % 2)) -eq 1 ]; then echo balance; else echo webster; fi; }
for d in $train_days; do echo "$d $(controller_of "$d")"; done |
  xargs -P 2 -L 1 sh -c \
    "[ -f $out/day\$0/truth_intervals.csv ] || $d2tsc simulate --scenario $out/scenario --day \$0 --controller \$1 --out $out/day\$0 > $out/day\$0.sim.log"
printf '%s\n' $train_days | xargs -P 2 -I{} sh -c \
  "[ -f $out/est/day{}/rewards.csv ] || $d2tsc infer --intersection $out/day{}/intersection.json --counts $out/day{}/counts.csv --flows $out/day{}/flows.csv --timing $out/day{}/timing.csv --out $out/est/day{} --threads 1 > $out/infer_day{}.log 2>&1"

args=""
for d in $train_days; do args="$args --data $out/day$d --estimates $out/est/day$d --day $d"; done
$d2tsc dataset $args --out "$out/dataset" | tee "$out/dataset.txt"

# One thread per training process: two at a time on the two cores.
algos="sql bc iql td3bc cql"
printf '%s\n' $algos | xargs -P 2 -I{} sh -c \
  "[ -f $out/policy_{}/config.json ] && grep -qx '  \"step\": $steps' $out/policy_{}/trainer_state.json 2>/dev/null || $d2tsc train --algo {} --dataset $out/dataset --steps $steps --seed 1 --out $out/policy_{} --log-every 1000 --checkpoint-every $steps > $out/train_{}.log 2>&1"
for a in $algos; do echo "== train $a"; tail -2 "$out/train_$a.log"; done

pols=""
for a in $algos; do pols="$pols --policy $out/policy_$a"; done
$d2tsc evaluate $pols --baseline fixed webster balance --scenario "$out/scenario" \
  --days 7 8 --out "$out/evaluation" | tee "$out/evaluation.txt"
