#!/usr/bin/env bash
# FD calibration validated in SUMO (issue: Ceres and FD calibration).
# Calibrates on the bundled day 0 (data/sample), then labels two held-out
# days of experiments/accuracy.sh with the calibrated FD and with the
# paper's fixed values, and validates both against ground truth. Needs the
# days of experiments/accuracy.sh in ACC (default /tmp/d2tsc_accuracy); the
# default-FD estimates are recomputed when missing. About 4 minutes.
set -euo pipefail
cd "$(dirname "$0")/.."
acc=${1:-/tmp/d2tsc_accuracy}
out=${2:-/tmp/d2tsc_fd}
d2tsc=build/apps/d2tsc
mkdir -p "$out"
inputs() { echo "--intersection $1/intersection.json --counts $1/counts.csv --flows $1/flows.csv --timing $1/timing.csv"; }
$d2tsc calibrate $(inputs data/sample) --out "$out/cal" | tee "$out/calibrate.log"
for d in 1 2; do
  [ -f "$acc/day$d/timing.csv" ] || $d2tsc simulate --scenario "$acc/scenario" --day $d --controller balance --out "$acc/day$d" > /dev/null
  [ -f "$out/default/day$d/rewards.csv" ] || $d2tsc infer $(inputs "$acc/day$d") --out "$out/default/day$d" > "$out/default_day$d.log"
  [ -f "$out/calibrated/day$d/rewards.csv" ] || $d2tsc infer $(inputs "$acc/day$d") --fd "$out/cal/fd_lanes.json" --out "$out/calibrated/day$d" > "$out/calibrated_day$d.log"
done
for v in default calibrated; do
  echo "== $v FD"
  $d2tsc validate --estimates "$out/$v/day1" --truth "$acc/day1" --estimates "$out/$v/day2" --truth "$acc/day2" --out "$out/$v/validation" | tee "$out/$v/validation.txt"
done
