#!/usr/bin/env bash
# Coverage of the posterior on model-generated days (ACCURACY.md, "Jams of
# different lanes err together" and "A narrower cleared-queue spike"): where
# the model is exact, the posterior alone is the right interval, so its
# 50% and 90% intervals should cover 40-60% and 85-95% of the truths (issue
# 12). One 24-h day per seed (d2tsc synth), labelled at the defaults with
# --realised-delay false (synth's count noise moves no vehicle) plus any
# INFER_ARGS, then validated. Prints, per seed, the posterior c90 / c50 of
# the lane-cycle max queue and delay and of the 5-min totals: all of them,
# those holding a true jam and the rest.
# Seeds 21-23 chose the defaults' jam coupling and cleared spike; 31-33
# were held out.
# Usage: experiments/synth_coverage.sh [OUT] [SEEDS...]
#   (default /tmp/d2tsc_synth_coverage 21 22 23 31 32 33: about 2 minutes
#   on 2 cores)
#   INFER_ARGS="--residual-zero-scale 0.05" experiments/synth_coverage.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/d2tsc_synth_coverage}
shift || true
seeds=${*:-21 22 23 31 32 33}
d2tsc=${D2TSC:-$PWD/build/apps/d2tsc}
mkdir -p "$out"
printf '%-5s %-12s %-12s %-12s %-12s %-12s\n' seed max_queue delay 5min 5min_jammed 5min_clear
for seed in $seeds; do
  day=$out/day$seed
  [ -f "$day/timing.csv" ] ||
    $d2tsc synth --out "$day" --seed "$seed" > /dev/null
  # shellcheck disable=SC2086
  $d2tsc infer --intersection "$day/intersection.json" \
    --counts "$day/counts.csv" --flows "$day/flows.csv" \
    --timing "$day/timing.csv" --realised-delay false ${INFER_ARGS:-} \
    --out "$day/est" > "$day/infer.log" 2>&1
  $d2tsc validate --estimates "$day/est" --truth "$day" --out "$day/val" \
    > "$day/val.log" 2>&1
  # metrics.csv: scope,group,quantity,estimator,...; posterior_cover50 and
  # posterior_cover90 are columns 15 and 16.
  awk -F, -v seed="$seed" '
    $1 !~ /^#/ && $4 == "model" {
      key = $1 ":" $2 ":" $3
      v[key] = sprintf("%.2f / %.2f", $16, $15)
    }
    END {
      printf "%-5s %-12s %-12s %-12s %-12s %-12s\n", seed,
        v["overall:all:max_queue_m"], v["overall:all:delay_veh_s"],
        v["overall:all:interval_delay_veh_s"],
        v["regime:jammed:interval_delay_veh_s"],
        v["regime:cleared:interval_delay_veh_s"]
    }' "$day/val/metrics.csv"
done
