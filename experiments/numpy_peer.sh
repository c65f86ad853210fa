#!/usr/bin/env bash
# The peer benchmark of issue 19 (BENCHMARKS.md, "Against a NumPy peer"):
# d2tsc infer against experiments/numpy_peer.py, the same sampler and
# summaries written in vectorised NumPy, on the same day in one session.
#  1. infer labels the day once with --dump-fit-inputs (what every
#     lane-cycle's MH fit was given), and numpy_peer.py --check compares its
#     port of the density and the queue model with the C++ at the dump's
#     check points (it fails the run beyond 1e-9 relative);
#  2. interleaved REPS times: infer --threads 1, the peer with 1 worker,
#     infer --threads 2, the peer with 2 workers (wall times); and once
#     infer --method ceres (the MAP alone), whose time is the part of
#     infer's work the peer is given rather than does;
#  3. the medians, the ratios, the CPU's vector width, and how the peer's
#     posterior means agree with infer's.
# Usage: experiments/numpy_peer.sh [DAY_DIR] [OUT] [REPS] [avx2]
# (default: the bundled SUMO day, /tmp/d2tsc_numpy_peer, 3). With avx2, on
# an AVX-512 machine, both run as on an AVX2 one: infer's kernels through
# D2TSC_SIMD_TARGET=AVX2 (the rest of the build is x86-64-v3 already), and
# NumPy's through NPY_DISABLE_CPU_FEATURES (OpenBLAS follows
# OPENBLAS_CORETYPE, as the machine sets it).
set -euo pipefail
cd "$(dirname "$0")/.."
day=${1:-data/sample}
out=${2:-/tmp/d2tsc_numpy_peer}
reps=${3:-3}
if [ "${4:-}" = avx2 ]; then
  export D2TSC_SIMD_TARGET=AVX2
  export NPY_DISABLE_CPU_FEATURES="AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL"
fi
d2tsc=${D2TSC:-$PWD/build/apps/d2tsc}
python=/usr/bin/python3  # Debian's, with numpy and scipy
mkdir -p "$out"
inputs=(--intersection "$day/intersection.json" --counts "$day/counts.csv"
        --flows "$day/flows.csv" --timing "$day/timing.csv")

now() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", b - a }'; }
ratio() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.2f", a / b }'; }

$d2tsc infer "${inputs[@]}" --out "$out/dump_run" --threads 2 \
  --dump-fit-inputs "$out/fit_inputs.jsonl" > "$out/dump_run.log" 2>&1
$python experiments/numpy_peer.py "$out/fit_inputs.jsonl" --check

declare -A times
for ((r = 1; r <= reps; r++)); do
  for t in 1 2; do
    s=$(now)
    $d2tsc infer "${inputs[@]}" --out "$out/infer_t$t" --threads $t \
      > "$out/infer_t$t.log" 2>&1
    times[infer$t]+="$(elapsed "$s" "$(now)") "
    s=$(now)
    $python experiments/numpy_peer.py "$out/fit_inputs.jsonl" --workers $t \
      --out "$out/peer_w$t.csv" > "$out/peer_w$t.log"
    times[peer$t]+="$(elapsed "$s" "$(now)") "
    echo "rep $r, $t: infer $(echo "${times[infer$t]}" | awk '{print $NF}') s," \
      "peer $(echo "${times[peer$t]}" | awk '{print $NF}') s"
  done
done
s=$(now)
$d2tsc infer "${inputs[@]}" --out "$out/ceres_t1" --threads 1 --method ceres \
  > "$out/ceres_t1.log" 2>&1
ceres=$(elapsed "$s" "$(now)")

median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }
width=scalar
grep -q avx2 /proc/cpuinfo && width="AVX2 (256-bit)"
grep -q avx512f /proc/cpuinfo && width="AVX-512 (512-bit)"
[ "${4:-}" = avx2 ] && width="$width, run as AVX2 (256-bit)"
echo "CPU: $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | xargs), $(nproc) cores, widest vectors $width"
for t in 1 2; do
  i=$(echo "${times[infer$t]}" | median)
  p=$(echo "${times[peer$t]}" | median)
  echo "threads/workers $t: infer median $i s, peer median $p s, peer/infer $(ratio "$p" "$i")"
done
i1=$(echo "${times[infer1]}" | median)
p1=$(echo "${times[peer1]}" | median)
echo "infer --method ceres --threads 1 (the inputs the peer is given): $ceres s;" \
  "peer/(infer - that) at 1 thread: $(ratio "$p1" "$(awk -v a="$i1" -v b="$ceres" 'BEGIN { print a - b }')")"
$python - "$out/peer_w1.csv" "$out/infer_t1/lane_cycles.csv" <<'EOF'
import sys
import numpy as np
import pandas as pd
peer = pd.read_csv(sys.argv[1])
cpp = pd.read_csv(sys.argv[2])
cpp = cpp[cpp["status"] == "ok"].rename(columns={"cycle_start_s": "start_s"})
m = peer.merge(cpp, on=["lane", "start_s"])
print(f"agreement, peer against infer --threads 1, {len(m)} lane-cycles"
      " (differences in posterior sds; two runs of ESS about 1000 differ by"
      " about 0.05 sd in their means):")
for name, pc, cc, sd in (
        ("v_n mean", "v_n_mean", "v_n_veh_s_mean", "v_n_veh_s_sd"),
        ("r_0 mean", "xi0_mean", "r0_veh_mean", "r0_veh_sd"),
        ("delay mean", "delay_mean", "delay_veh_s_mean", "delay_veh_s_sd"),
        ("delay q95", "delay_q95", "delay_veh_s_q95", "delay_veh_s_sd"),
        ("max queue q50", "max_queue_q50", "max_queue_m_q50",
         "max_queue_m_sd")):
    z = (m[pc] - m[cc]) / np.maximum(m[sd], 1e-12)
    print(f"  {name}: mean {z.mean():+.3f} sd, |d| <= 0.1 sd"
          f" {(z.abs() <= 0.1).mean():.1%}, <= 0.25 sd"
          f" {(z.abs() <= 0.25).mean():.1%}")
EOF
