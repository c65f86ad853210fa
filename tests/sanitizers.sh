#!/usr/bin/env bash
# The estimation library's unit tests and the bounded fuzz runs (20 000
# mutations per target) under AddressSanitizer and
# UndefinedBehaviorSanitizer, in build-asan/. Part of README's test command;
# the long libFuzzer runs are experiments/fuzz.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
targets="estimation_test csv_reader_fuzzer intersection_fuzzer detector_log_fuzzer"
cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DD2TSC_SANITIZE=ON -DD2TSC_BUILD_BENCHMARKS=OFF > build-asan.log 2>&1 ||
  { tail -30 build-asan.log; exit 1; }
# shellcheck disable=SC2086
cmake --build build-asan -j"$(nproc)" --target $targets >> build-asan.log 2>&1 ||
  { tail -50 build-asan.log; exit 1; }
export ASAN_OPTIONS=abort_on_error=1:detect_leaks=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
build-asan/estimation/estimation_test --gtest_brief=1
for t in csv_reader intersection detector_log; do
  build-asan/tests/fuzz/${t}_fuzzer -runs=20000 tests/fuzz/corpus/$t
done
echo "sanitizers: estimation unit tests and fuzz runs clean under ASan+UBSan"
