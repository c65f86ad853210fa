#!/usr/bin/env bash
# The closed-loop learning curve behind table1.sh's step count (issue 15):
# one learner trained on a table1 run's dataset in stages (train --resume
# gives the same networks as one uninterrupted run), each stage's policy run
# in SUMO on validation days that are neither the dataset's days nor
# table1's held-out test days, next to the best conventional controller on
# the same days. Resumable.
#
#   experiments/learning_curve.sh TABLE1_OUT OUT
#
# Environment (defaults in brackets):
#   ALGO       the learner, a table1 learner name [sql]
#   STAGES     gradient steps at which a policy is evaluated
#              ["1000 2500 5000 10000 20000"]
#   SEEDS      training seeds ["1 2 3"]
#   DAYS       validation days ["231 232 233"]
#   BEGIN END  the simulated window, h [6 20], as table1.sh
#   JOBS       processes at once [2]
#   D2TSC      the binary [build/apps/d2tsc]
#   TRAIN_ARGS more train options, for tuning a learner on the validation
#              days [""], e.g. TRAIN_ARGS="--cql-penalty 20" (RESULTS.md)
# Writes OUT/learning_curve.csv (stage, seed, day, total delay) and
# OUT/learning_curve.md (per stage: mean delay, and the paired difference
# against max-pressure-tod with a 95% t interval over days).
set -uo pipefail
cd "$(dirname "$0")/.."
t1=$(realpath "$1")
out=$(realpath -m "$2")
algo=${ALGO:-sql}
stages=${STAGES:-1000 2500 5000 10000 20000}
seeds=${SEEDS:-1 2 3}
days=${DAYS:-231 232 233}
window="--begin ${BEGIN:-6} --hours ${END:-20}"
jobs=${JOBS:-2}
d2tsc=${D2TSC:-$PWD/build/apps/d2tsc}
case $algo in
  sql_official) args="--algo sql --official-weight --dataset $t1/ds" ;;
  sql_truth) args="--algo sql --dataset $t1/ds_truth" ;;
  sql_no_pooling) args="--algo sql --dataset $t1/ds_no_pooling" ;;
  *) args="--algo $algo --dataset $t1/ds" ;;
esac
args="$args ${TRAIN_ARGS:-}"
mkdir -p "$out"
log() { echo "[$(date +%H:%M:%S)] $*" | tee -a "$out/learning_curve.log"; }

log "training $algo ${TRAIN_ARGS:-}, seeds $seeds, stages $stages"
for s in $seeds; do echo "$s"; done | xargs -P "$jobs" -I{} sh -c '
  for n in '"$stages"'; do
    snap='"$out"'/'"$algo"'_s{}_n$n
    [ -f $snap/trainer_state.json ] && continue
    '"$d2tsc train $args"' --steps $n --seed {} --resume --log-every 500 \
      --out '"$out"'/train_s{} >> '"$out"'/train_s{}.log 2>&1 || exit 1
    cp -r '"$out"'/train_s{} $snap
  done' || { log "a training failed: $out/train_s*.log"; exit 1; }

. experiments/closed_loop.sh
evaluate() {  # NAME ARGS...
  closed_loop_evaluate "$out/eval" "$1" "$t1/scenario" "$days" "${@:2}" ||
    log "evaluate $1 failed: $out/eval/$1.log"
}
mkdir -p "$out/eval"
log "evaluation on days $days"
evaluate reference --baseline max-pressure-tod --plans "$t1/search/plans.csv"
for n in $stages; do
  policies=""
  for s in $seeds; do policies="$policies --policy $out/${algo}_s${s}_n$n"; done
  # shellcheck disable=SC2086
  evaluate "n$n" $policies --baseline
done

/usr/bin/python3 - "$out" "$algo" <<'PY'
import glob, math, sys
import pandas as pd
from scipy import stats
out, algo = sys.argv[1], sys.argv[2]
rows = []
for f in glob.glob(f"{out}/eval/*/evaluation.csv"):
    rows.append(pd.read_csv(f, comment="#"))
e = pd.concat(rows)
e = e[e.exit_code == 0]
ref = e[e.controller == "max-pressure-tod"].set_index("day").total_delay_veh_s
p = e[e.controller.str.contains(r"_n\d+$")].copy()
p["stage"] = p.controller.str.extract(r"_n(\d+)$")[0].astype(int)
p["seed"] = p.controller.str.extract(r"_s(\d+)_n")[0].astype(int)
p[["stage", "seed", "day", "total_delay_veh_s"]].sort_values(
    ["stage", "seed", "day"]).to_csv(f"{out}/learning_curve.csv", index=False)
lines = [f"{algo}: closed-loop total delay by gradient steps, against "
         "max-pressure-tod on the same days", "",
         "| steps | runs | total delay (veh s) | vs max-pressure-tod, paired [95%] |",
         "|---|---|---|---|"]
for n, g in p.groupby("stage"):
    d = (g.groupby("day").total_delay_veh_s.mean() / ref - 1).dropna() * 100
    k = len(d)
    h = stats.t.ppf(0.975, k - 1) * d.std() / math.sqrt(k) if k > 1 else math.nan
    delay = f"{g.total_delay_veh_s.mean():,.0f}".replace(",", " ")
    lines.append(f"| {n} | {len(g)} | {delay} | "
                 f"{d.mean():+.1f}% [{d.mean() - h:+.1f}, {d.mean() + h:+.1f}] |")
open(f"{out}/learning_curve.md", "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
log "done"
