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
#   STEPS        gradient steps per learner [10000]; CQL_STEPS [2500]: a
#                CQL step costs 7.6 SQL steps (BENCHMARKS.md)
#   LEARNERS     ["sql sql_official iql td3bc cql bc sql_truth sql_no_pooling"]
#   CYCLES       the plan search's cycles ["60 80 100 120 150 180"]
#   JOBS         processes at once [2]
# Writes OUT/table1.md (the table, paired differences with 95% intervals)
# and OUT/table1.csv (every run). Estimated from the stage costs measured
# so far (not yet run at the defaults): the search 6 min, 30 historical
# days 4 min plus 14 min of infer, training 35 min, the closed loop 40 min
# (46 controllers x 7 days), on 2 cores. A tiny run (2 days, 1 h windows,
# 200 steps) takes 2 min: HIST_DAYS="201 202" SEARCH_DAYS=201
# EVAL_DAYS="301 302" BEGIN=7 END=8 SEEDS="1 2" STEPS=200 CQL_STEPS=200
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
cql_steps=${CQL_STEPS:-2500}
learners=${LEARNERS:-sql sql_official iql td3bc cql bc sql_truth sql_no_pooling}
cycles=${CYCLES:-60 80 100 120 150 180}
jobs=${JOBS:-2}
d2tsc=$PWD/build/apps/d2tsc
window="--begin $begin --hours $end"
mkdir -p "$out"
log() { echo "[$(date +%H:%M:%S)] $*" | tee -a "$out/table1.log"; }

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
  "[ -f $out/hist/day{}/truth_intervals.csv ] || $d2tsc simulate --scenario $out/scenario --day {} $window --controller max-pressure-tod --plans $plans --out $out/hist/day{} > $out/hist/sim{}.log 2>&1"
for d in $hist; do echo "$d"; done | xargs -P "$jobs" -I{} sh -c \
  "[ -f $out/hist/est{}/rewards.csv ] || $d2tsc infer --intersection $out/hist/day{}/intersection.json --counts $out/hist/day{}/counts.csv --flows $out/hist/day{}/flows.csv --timing $out/hist/day{}/timing.csv --out $out/hist/est{} --threads 1 > $out/hist/infer{}.log 2>&1"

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
  'l=$0 s=$1 n=$2; shift 2; dir='"$out"'/policies/policy_${l}_s$s; grep -qx "  \"step\": $n" $dir/trainer_state.json 2>/dev/null || '"$d2tsc"' train "$@" --steps $n --seed $s --resume --checkpoint-every 5000 --log-every 1000 --out $dir > $dir.log 2>&1'

# 5. The closed loop on the held-out days, one evaluate per controller so
# that a finished one is never run again.
evaluate() {  # NAME ARGS...
  local name=$1
  shift
  [ -f "$out/eval/$name/evaluation.csv" ] && return
  $d2tsc evaluate "$@" --scenario "$out/scenario" --days $eval_days $window \
    --jobs "$jobs" --out "$out/eval/$name" > "$out/eval/$name.log" 2>&1
}
mkdir -p "$out/eval"
log "evaluation on days $eval_days"
evaluate fixed --baseline fixed
evaluate webster --baseline webster --controller-options "--saturation-flow $sat"
evaluate balance --baseline balance --controller-options "--max-cycle-step 30"
evaluate max-pressure --baseline max-pressure
evaluate tod --baseline tod max-pressure-tod --plans "$plans"
for l in $learners; do for s in $seeds; do
  evaluate "${l}_s$s" --policy "$out/policies/policy_${l}_s$s" --baseline
done; done

# 6. The table: mean and sd over days and seeds, and the paired difference
# against the best conventional controller (per day, averaged over seeds,
# t interval over days).
/usr/bin/python3 - "$out" <<'PY'
import glob, math, re, sys
import pandas as pd
out = sys.argv[1]
rows = []
for f in glob.glob(f"{out}/eval/*/evaluation.csv"):
    e = pd.read_csv(f)
    e["controller"] = e.controller.str.replace(r"^policy_", "", regex=True)
    rows.append(e)
e = pd.concat(rows)
e["seed"] = e.controller.str.extract(r"_s(\d+)$")[0].fillna(0).astype(int)
e["name"] = e.controller.str.replace(r"_s\d+$", "", regex=True)
e.to_csv(f"{out}/table1.csv", index=False)
conv = ["fixed", "webster", "balance", "max-pressure", "tod", "max-pressure-tod"]
by_day = e.groupby(["name", "day"])[["total_delay_veh_s", "total_queue_m"]].mean()
best = min((n for n in conv if n in by_day.index.get_level_values(0)),
           key=lambda n: by_day.loc[n].total_delay_veh_s.mean())
T = {1: 12.71, 2: 4.30, 3: 3.18, 4: 2.78, 5: 2.57, 6: 2.45, 7: 2.36, 8: 2.31,
     9: 2.26, 10: 2.23}
lines = [f"Best conventional controller: {best}.", "",
         "| controller | runs | total delay (veh s) | sd | total queue (m) | sd | "
         f"vs {best}, paired [95%] |", "|---|---|---|---|---|---|---|"]
ref = by_day.loc[best].total_delay_veh_s
table = []
for n, g in e.groupby("name"):
    d = (by_day.loc[n].total_delay_veh_s / ref - 1) * 100
    k = len(d)
    h = T.get(k - 1, 1.96) * d.std() / math.sqrt(k) if k > 1 else float("nan")
    table.append((g.total_delay_veh_s.mean(), n, len(g), g.total_delay_veh_s.std(),
                  g.total_queue_m.mean(), g.total_queue_m.std(), d.mean(), h))
for m, n, k, sd, q, qsd, dm, h in sorted(table):
    num = lambda v: f"{v:,.0f}".replace(",", " ")
    lines.append(f"| {n} | {k} | {num(m)} | {num(sd)} | {num(q)} | {num(qsd)} | "
                 f"{dm:+.1f}% [{dm - h:+.1f}, {dm + h:+.1f}] |")
open(f"{out}/table1.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
log "done: $out/table1.md"
