#!/usr/bin/env bash
# The fast test suite under AddressSanitizer and UndefinedBehaviorSanitizer:
#   scripts/sanitize.sh [BUILD_DIR]          (default build-sanitize)
# Builds everything with -DLPM_SANITIZE=ON at -O1 (sanitized code at -O2 takes twice as long to
# compile on the 2-core CI machine for no more findings) and runs `ctest -LE slow` there; any
# sanitizer report fails its test (UBSan made fatal, ASan's leak check on).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-sanitize}
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS="-O1" -DLPM_SANITIZE=ON -DLPM_BUILD_BENCH=OFF >/dev/null
cmake --build "$build" -j "$(nproc)"
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LPM_MUTATIONS=400  # of tests/app/test_mutations.py's 2,500: each sanitized check starts in 0.25 s
OMP_NUM_THREADS=1 OMP_WAIT_POLICY=PASSIVE ctest --test-dir "$build" -LE slow --output-on-failure -j "$(nproc)"
