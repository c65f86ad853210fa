#!/usr/bin/env bash
# The paper's Table 1 on our intersection (issue 15): historical days under
# the best conventional controller, labelled by d2tsc infer (never by
# ground truth); every learner trained with several seeds on them; every
# policy and conventional controller in the SUMO closed loop on held-out
# days with paired demand. Resumable: each stage skips what is already on
# disk, so a killed run picks up where it stopped.
#
#   experiments/table1.sh OUT
#
# Environment (defaults in brackets):
#   HIST_DAYS    historical days ["201 ... 230"]
#   SEARCH_DAYS  days of the best-fixed-plan search ["201 202 203 204"]
#   EVAL_DAYS    held-out days ["301 ... 307"]
#   BEGIN END    the simulated window, h [6 20]
#   SEEDS        training seeds ["1 2 3 4 5"]
#   STEPS        gradient steps per learner [10000]; CQL_STEPS [STEPS]: a
#                CQL step at its defaults costs 2.5 SQL steps (RESULTS.md)
#   LEARNERS     ["sql sql_official iql td3bc cql bc sql_truth sql_no_pooling"]
#   CYCLES       the plan search's cycles ["60 80 100 120 150 180"]
#   JOBS         processes at once [2]
#   D2TSC        the binary [build/apps/d2tsc]
# Writes OUT/table1.md (the table, paired differences with 95% intervals)
# and OUT/table1.csv (every run), with plots (table1_report.py). At the
# defaults on 2 cores with nothing else running (2026-12-18, BENCHMARKS.md
# "Table 1 from nothing"): the search 9.3 min, 30 historical days 11.4
# min, training 36.5 min, the closed loop 35.3 min; 1 h 32 min in all. The
# long version, whole days and twice the steps (BEGIN=0 END=24
# STEPS=20000), is about 2 h 20 min by the measured rates. A tiny run (2
# days, 1 h windows, 200 steps) takes 2 min: HIST_DAYS="201 202"
# SEARCH_DAYS=201 EVAL_DAYS="301 302" BEGIN=7 END=8 SEEDS="1 2" STEPS=200
# CQL_STEPS=200
# LEARNERS="sql bc sql_truth" CYCLES="80 120".
set -euo pipefail
cd "$(dirname "$0")/.."
out=$(realpath -m "$1")
seq_days() { seq -s ' ' "$1" "$2"; }
hist=${HIST_DAYS:-$(seq_days 201 230)}
search=${SEARCH_DAYS:-201 202 203 204}
eval_days=${EVAL_DAYS:-$(seq_days 301 307)}
begin=${BEGIN:-6}
end=${END:-20}
seeds=${SEEDS:-1 2 3 4 5}
steps=${STEPS:-10000}
cql_steps=${CQL_STEPS:-$steps}
learners=${LEARNERS:-sql sql_official iql td3bc cql bc sql_truth sql_no_pooling}
cycles=${CYCLES:-60 80 100 120 150 180}
jobs=${JOBS:-2}
d2tsc=${D2TSC:-$PWD/build/apps/d2tsc}
window="--begin $begin --hours $end"
mkdir -p "$out"
log() { echo "[$(date +%H:%M:%S)] $*" | tee -a "$out/table1.log"; }
fail() { log "FAILED: $*"; exit 1; }

# 1. The scenario and the best fixed plan per period (search days only).
[ -f "$out/scenario/net.net.xml" ] || $d2tsc scenario --out "$out/scenario" > /dev/null
log "plan search on days $search"
CYCLES="$cycles" JOBS=$jobs D2TSC=$d2tsc experiments/best_fixed_plans.sh \
  "$out/scenario" "$out/search" "$search" "$begin" "$end" > "$out/search.log"
plans=$out/search/plans.csv

# 2. Historical days under the best conventional controller of
# BENCHMARKS.md (max-pressure on the searched cycles), labelled by infer.
log "historical days: $(echo $hist | wc -w)"
mkdir -p "$out/hist"
for d in $hist; do echo "$d"; done | xargs -P "$jobs" -I{} sh -c \
  "[ -f $out/hist/day{}/truth_intervals.csv ] || $d2tsc simulate --scenario $out/scenario --day {} $window --controller max-pressure-tod --plans $plans --out $out/hist/day{} > $out/hist/sim{}.log 2>&1" ||
  fail "a historical day's simulation failed: $out/hist/sim*.log"
for d in $hist; do echo "$d"; done | xargs -P "$jobs" -I{} sh -c \
  "[ -f $out/hist/est{}/rewards.csv ] || $d2tsc infer --intersection $out/hist/day{}/intersection.json --counts $out/hist/day{}/counts.csv --flows $out/hist/day{}/flows.csv --timing $out/hist/day{}/timing.csv --out $out/hist/est{} --threads 1 > $out/hist/infer{}.log 2>&1" ||
  fail "a historical day's infer failed: $out/hist/infer*.log"

# The site's saturation flow for Webster, from the estimates: the median
# fitted v_s of lane-cycles whose queue reached 40 m.
sat=$(/usr/bin/python3 - "$out/hist" $hist <<'PY'
import sys
import pandas as pd
root, days = sys.argv[1], sys.argv[2:]
e = pd.concat([pd.read_csv(f"{root}/est{d}/lane_cycles.csv") for d in days])
print(f"{e[e.max_queue_m_q50 >= 40].v_s_veh_s_q50.median():.3f}")
PY
)
log "saturation flow from the estimates: $sat veh/s"

# 3. The datasets: inferred rewards, the ground-truth control, no pooling.
dataset() {  # NAME EXTRA
  [ -f "$out/$1/dataset.json" ] && return
  local args=""
  for d in $hist; do
    args="$args --data $out/hist/day$d --day $d"
    [ "$2" = "--truth-rewards" ] || args="$args --estimates $out/hist/est$d"
  done
  # shellcheck disable=SC2086
  $d2tsc dataset $args $2 --out "$out/$1" > "$out/$1.log"
}
dataset ds ""
dataset ds_truth --truth-rewards
dataset ds_no_pooling --no-phase-pooling

# 4. Training: every learner x seed, resumable (train --resume).
train_args() {  # LEARNER -> dataset and options
  case $1 in
    sql) echo "--algo sql --dataset $out/ds" ;;
    sql_official) echo "--algo sql --official-weight --dataset $out/ds" ;;
    sql_truth) echo "--algo sql --dataset $out/ds_truth" ;;
    sql_no_pooling) echo "--algo sql --dataset $out/ds_no_pooling" ;;
    cql) echo "--algo cql --dataset $out/ds" ;;
    *) echo "--algo $1 --dataset $out/ds" ;;
  esac
}
log "training: $learners x seeds $seeds"
mkdir -p "$out/policies"
for l in $learners; do for s in $seeds; do
  n=$steps
  [ "$l" = cql ] && n=$cql_steps
  echo "$l $s $n $(train_args "$l")"
done; done | xargs -P "$jobs" -L 1 sh -c \
  'l=$0 s=$1 n=$2; shift 2; dir='"$out"'/policies/policy_${l}_s$s; grep -qx "  \"step\": $n" $dir/trainer_state.json 2>/dev/null || '"$d2tsc"' train "$@" --steps $n --seed $s --resume --checkpoint-every 5000 --log-every 1000 --out $dir > $dir.log 2>&1' ||
  fail "a training failed: $out/policies/*.log"

# 5. The closed loop on the held-out days, one evaluate per group of
# controllers, so that a finished group is never run again.
. experiments/closed_loop.sh
evaluate() {  # NAME ARGS...
  closed_loop_evaluate "$out/eval" "$1" "$out/scenario" "$eval_days" "${@:2}" ||
    fail "evaluate $1: $out/eval/$1.log"
}
mkdir -p "$out/eval"
log "evaluation on days $eval_days"
# Webster and balance run the site's saturation flow and, as an engineer
# sets a site's maximum cycle, the longest cycle of the searched plans
# (balance's cycle step does not concern Webster). Controllers go in pairs
# so that both cores stay busy to the last day.
longest=$(awk -F, 'NR > 1 && $2 > m { m = $2 } END { print m }' "$plans")
site="--saturation-flow $sat --max-cycle $longest"
evaluate fixed --baseline fixed max-pressure
evaluate webster --baseline webster balance \
  --controller-options "$site --max-cycle-step 30"
evaluate tod --baseline tod max-pressure-tod --plans "$plans"
# Seed by seed, every learner at once: a run stopped early has every
# learner on the seeds it finished.
for s in $seeds; do
  policies=""
  for l in $learners; do policies="$policies --policy $out/policies/policy_${l}_s$s"; done
  # shellcheck disable=SC2086
  evaluate "seed$s" $policies --baseline
done

# 6. The table and plots (experiments/table1_report.py): mean and sd over
# days and seeds, and the paired difference against the best conventional
# controller (per day, averaged over seeds, t interval over days).
log "report"
/usr/bin/python3 experiments/table1_report.py "$out"
log "done"
