#!/usr/bin/env bash
# libFuzzer runs of the fuzz targets (tests/fuzz), with AddressSanitizer and
# UndefinedBehaviorSanitizer, built with clang in build-fuzz/.
# Usage: experiments/fuzz.sh [RUNS_PER_TARGET] (default 400000: 1.2 million
# inputs in all). New inputs that reach new code are kept in
# build-fuzz/corpus/TARGET; the seed corpus in tests/fuzz/corpus is read,
# not written. A finding stops the run with the crashing input saved as
# build-fuzz/crash-*.
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-400000}
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER=clang++ -DD2TSC_FUZZ=ON -DD2TSC_BUILD_TESTS=OFF \
  -DD2TSC_BUILD_BENCHMARKS=OFF -DD2TSC_ARCH= > build-fuzz.log 2>&1 ||
  { tail -30 build-fuzz.log; exit 1; }
cmake --build build-fuzz -j"$(nproc)" --target csv_reader_fuzzer \
  intersection_fuzzer detector_log_fuzzer >> build-fuzz.log 2>&1 ||
  { tail -30 build-fuzz.log; exit 1; }
for t in csv_reader intersection detector_log; do
  mkdir -p build-fuzz/corpus/$t
  start=$(date +%s)
  (cd build-fuzz && ./tests/fuzz/${t}_fuzzer -runs="$runs" -max_len=8192 \
     -print_final_stats=1 corpus/$t ../tests/fuzz/corpus/$t) \
     > build-fuzz/$t.log 2>&1 || { tail -40 build-fuzz/$t.log; exit 1; }
  echo "$t: $runs inputs in $(( $(date +%s) - start )) s, no finding;" \
    "$(grep -o 'cov: [0-9]*' build-fuzz/$t.log | tail -1)," \
    "corpus $(ls build-fuzz/corpus/$t | wc -l) inputs"
done
