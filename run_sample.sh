#!/usr/bin/env bash
# The main job on the bundled day: label it (d2tsc infer), validate the
# estimates against the SUMO ground truth, and write the HTML audit report.
set -euo pipefail
cd "$(dirname "$0")"
data=data/sample
out=${1:-out/sample}
build/apps/d2tsc infer --intersection "$data/intersection.json" --counts "$data/counts.csv" \
  --flows "$data/flows.csv" --timing "$data/timing.csv" --out "$out/estimates"
build/apps/d2tsc validate --estimates "$out/estimates" --truth "$data" --out "$out/validation"
build/apps/d2tsc report --estimates "$out/estimates" --truth "$data" --out "$out/report.html"
echo "metrics: $out/validation/metrics.csv"
echo "report:  $out/report.html"
