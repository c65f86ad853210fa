#!/usr/bin/env bash
# Batch labelling at scale (issue 16, BENCHMARKS.md "Batch labelling"):
# DAYS model-generated 24-h intersection-days (d2tsc synth, seeds 1001...,
# the defaults otherwise) labelled by `d2tsc label` at the defaults, three
# ways, interleaved REPS times (--redo refits every shard):
#   threads2: one process, --threads 2
#   ranks2:   mpirun -n 2, --threads 1 per rank
#   threads1: one process, --threads 1 (the per-core rate)
# Prints each run's wall time and lane-cycles per second, the medians, the
# ratio of 2 ranks to 2 threads, and a city-year projection; checks that
# every run's lane_cycles.csv is byte-identical to the first.
# Usage: experiments/label_scaling.sh [OUT] [DAYS] [REPS]
# (default /tmp/d2tsc_label_scaling 10 2: about 10 minutes on 2 cores).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-/tmp/d2tsc_label_scaling}
days=${2:-10}
reps=${3:-2}
d2tsc=${D2TSC:-$PWD/build/apps/d2tsc}
mkdir -p "$out"
manifest=$out/manifest.csv
echo "intersection,counts,flows,timing,out" > "$manifest"
for ((i = 0; i < days; i++)); do
  seed=$((1001 + i))
  [ -f "$out/day$seed/timing.csv" ] ||
    $d2tsc synth --out "$out/day$seed" --seed $seed > /dev/null
  echo "day$seed/intersection.json,day$seed/counts.csv,day$seed/flows.csv,day$seed/timing.csv,labels/day$seed" >> "$manifest"
done
mpirun=(env OMPI_MCA_plm_rsh_agent= mpirun --oversubscribe -n 2)  # no ssh needed
[ "$(id -u)" -eq 0 ] && mpirun+=(--allow-run-as-root)

run() {  # name, command...
  local name=$1
  shift
  local start end
  start=$(date +%s.%N)
  "$@" --manifest "$manifest" --redo > "$out/$name.log" 2>&1
  end=$(date +%s.%N)
  local lc
  lc=$(sed -n 's/.*fitted \([0-9]*\) of.*/\1/p' "$out/$name.log")
  local s
  s=$(echo "$end - $start" | bc -l)
  printf '%s %.1f %d\n' "$name" "$s" "$lc" >> "$out/times.txt"
  printf '%-9s %7.1f s  %8d lane-cycles  %6.0f per s\n' "$name" "$s" "$lc" \
    "$(echo "$lc / $s" | bc -l)"
  cat "$out"/labels/day*/lane_cycles.csv | grep -v '^#' | md5sum | cut -d' ' -f1 \
    >> "$out/digests.txt"
}

: > "$out/times.txt"
: > "$out/digests.txt"
echo "$(nproc) cores: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2)"
echo "vector width: $(grep -o -m1 -w -E 'avx512f|avx2' /proc/cpuinfo | sort -u | tail -1)"
for ((r = 0; r < reps; r++)); do
  run threads2 "$d2tsc" label --threads 2
  run ranks2 "${mpirun[@]}" "$d2tsc" label --threads 1
  run threads1 "$d2tsc" label --threads 1
done
if [ "$(sort -u "$out/digests.txt" | wc -l)" -ne 1 ]; then
  echo "label_scaling: outputs differ between runs" >&2
  exit 1
fi
python3 - "$out/times.txt" <<'PY'
import statistics, sys
runs = {}
for line in open(sys.argv[1]):
    name, s, lc = line.split()
    runs.setdefault(name, []).append((float(s), int(lc)))
med = {k: statistics.median(s for s, _ in v) for k, v in runs.items()}
lc = runs["threads2"][0][1]
print("medians: " + ", ".join(f"{k} {v:.1f} s" for k, v in med.items()))
per_core = lc / med["threads1"]
print(f"lane-cycles per second per core: {per_core:.0f} (1 thread); "
      f"{lc / med['threads2'] / 2:.0f} (2 threads); "
      f"{lc / med['ranks2'] / 2:.0f} (2 ranks)")
print(f"2 ranks / 2 threads wall time: {med['ranks2'] / med['threads2']:.3f}")
print(f"2 threads speed-up over 1: {med['threads1'] / med['threads2']:.2f}x")
days = len(open(sys.argv[1].replace('times.txt', 'manifest.csv')).readlines()) - 1
per_day = lc / days
print(f"lane-cycles per intersection-day: {per_day:.0f}")
print(f"100 intersection-days on this machine (2 threads): "
      f"{100 * per_day / (lc / med['threads2']) / 60:.1f} min")
year = 1000 * 365 * per_day
for nodes, cores in ((1, 32), (10, 32), (100, 32)):
    h = year / (per_core * nodes * cores) / 3600
    print(f"city-year (1000 intersections x 365 days, {year / 1e9:.2f} G "
          f"lane-cycles) on {nodes} node(s) x {cores} cores: {h:.0f} h")
PY
