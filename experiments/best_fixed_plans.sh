#!/usr/bin/env bash
# The best fixed plan per time-of-day period, found by search on training
# days (issue 15: the fixed baseline a field engineer would have tuned).
# Every cycle of CYCLES runs the whole window on every training day, twice:
# with greens shared by the phases' lane counts (the fixed plan's rule) and
# by Webster's critical flow ratios of the period (from the training days'
# flows). For each period the cycle and rule with the least total delay over
# the training days win. Writes OUT/plans.csv for `--controller tod --plans`
# and OUT/search.csv (every candidate's delay per period).
#
#   experiments/best_fixed_plans.sh SCENARIO OUT "DAYS" [BEGIN_H END_H]
#
# Environment: CYCLES (default "60 80 100 120 140 160 180"), PERIODS (period
# starts in h, default "0 6 10 15 19"), SEED (1), JOBS (2), D2TSC
# (build/apps/d2tsc). Cost: 2 x |CYCLES| x |DAYS| simulations of the window.
set -euo pipefail
cd "$(dirname "$0")/.."
scenario=$1
out=$2
days=$3
begin=${4:-0}
end=${5:-24}
cycles=${CYCLES:-60 80 100 120 140 160 180}
periods=${PERIODS:-0 6 10 15 19}
seed=${SEED:-1}
jobs=${JOBS:-2}
d2tsc=${D2TSC:-$PWD/build/apps/d2tsc}
mkdir -p "$out"
phases=$(/usr/bin/python3 -c "import json,sys; print(','.join(p['id'] for p in json.load(open(sys.argv[1]))['phases']))" "$scenario/intersection.json")

# Pass 1: the lane-count splits at every cycle.
lane_splits=$(/usr/bin/python3 -c "import json,sys; print(','.join(str(len(p['lanes'])) for p in json.load(open(sys.argv[1]))['phases']))" "$scenario/intersection.json")
for c in $cycles; do
  printf 'begin_h,cycle_s,%s\n0,%s,%s\n' "$phases" "$c" "$lane_splits" > "$out/lanes_c$c.csv"
done
simulate_all() {  # RULE: runs every cycle x day with OUT/RULE_cC.csv
  for c in $cycles; do for d in $days; do echo "$1 $c $d"; done; done |
    xargs -P "$jobs" -L 1 sh -c \
      "[ -f $out/\$0_c\$1/day\$2/truth_intervals.csv ] || $d2tsc simulate --scenario $scenario --day \$2 --seed $seed --begin $begin --hours $end --controller tod --plans $out/\$0_c\$1.csv --out $out/\$0_c\$1/day\$2 > $out/\$0_c\$1_day\$2.log 2>&1"
}
simulate_all lanes

# Pass 2: Webster's splits, y_p = the largest mean flow ratio over the
# phase's lanes in the period, from the training days' flows (pass 1 at
# 120 s, or the first cycle).
ref=$(for c in $cycles; do echo "$c"; done | grep -x 120 || echo "${cycles%% *}")
/usr/bin/python3 - "$scenario/intersection.json" "$out" "$ref" "$days" "$periods" "$cycles" <<'PY'
import json, sys
import pandas as pd
inter, out, ref, days, periods, cycles = sys.argv[1:]
x = json.load(open(inter))
periods = [float(p) for p in periods.split()]
flows = pd.concat([pd.read_csv(f"{out}/lanes_c{ref}/day{d}/flows.csv")
                   for d in days.split()])
flows["period"] = pd.cut(flows.interval_start_s / 3600, periods + [24], right=False,
                         labels=False)
mean = flows.groupby(["period", "lane"]).flow_veh.mean()
rows = {}
for k, _ in enumerate(periods):
    w = []
    for p in x["phases"]:
        y = [mean.get((k, l), 0.0) for l in p["lanes"]]
        w.append(max(y) if y else 0.0)
    rows[k] = w
for c in cycles.split():
    with open(f"{out}/webster_c{c}.csv", "w") as f:
        f.write("begin_h,cycle_s," + ",".join(p["id"] for p in x["phases"]) + "\n")
        for k, b in enumerate(periods):
            f.write(f"{b:g},{c}," + ",".join(f"{v:.3f}" for v in rows[k]) + "\n")
PY
simulate_all webster

# The winner per period.
/usr/bin/python3 - "$out" "$days" "$periods" "$cycles" "$phases" <<'PY'
import sys
import pandas as pd
out, days, periods, cycles, phases = sys.argv[1:]
periods = [float(p) for p in periods.split()]
rows = []
for rule in ["lanes", "webster"]:
    for c in cycles.split():
        for d in days.split():
            t = pd.read_csv(f"{out}/{rule}_c{c}/day{d}/truth_intervals.csv")
            t["period"] = pd.cut(t.interval_start_s / 3600, periods + [24],
                                 right=False, labels=False)
            for k, g in t.groupby("period"):
                rows.append({"rule": rule, "cycle_s": int(c), "day": int(d),
                             "period": int(k), "begin_h": periods[int(k)],
                             "total_delay_veh_s": g.total_delay_veh_s.sum(),
                             "served_veh": g.served_veh.sum()})
s = pd.DataFrame(rows)
s.to_csv(f"{out}/search.csv", index=False)
tot = s.groupby(["period", "begin_h", "rule", "cycle_s"], as_index=False)[
    ["total_delay_veh_s", "served_veh"]].sum()
best = tot.loc[tot.groupby("period").total_delay_veh_s.idxmin()]
with open(f"{out}/plans.csv", "w") as f:
    f.write("begin_h,cycle_s," + phases + "\n")
    for i, (_, b) in enumerate(best.sort_values("begin_h").iterrows()):
        src = pd.read_csv(f"{out}/{b.rule}_c{b.cycle_s}.csv")
        row = src[src.begin_h <= b.begin_h].iloc[-1]
        # A window that starts after 0 h: its first plan also holds before.
        begin = 0 if i == 0 else b.begin_h
        f.write(f"{begin:g},{b.cycle_s}," +
                ",".join(f"{row[p]:g}" for p in phases.split(",")) + "\n")
fixed = tot[(tot.rule == "lanes") & (tot.cycle_s == 120)].set_index("period")
for _, b in best.sort_values("begin_h").iterrows():
    ref = fixed.total_delay_veh_s.get(b.period, float("nan"))
    print(f"period from {b.begin_h:g} h: {b.rule} splits, cycle {b.cycle_s} s, "
          f"delay {b.total_delay_veh_s:.0f} veh s over the training days "
          f"(fixed 120 s: {ref:.0f}, {100 * (b.total_delay_veh_s / ref - 1):+.1f}%)")
print(f"plans: {out}/plans.csv")
PY
