#!/usr/bin/env bash
# Fuzzes the problem-file reader and the checkpoint reader with libFuzzer (clang from Debian):
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [BUILD_DIR] [--hdf5]       (defaults 60, build-fuzz)
# Builds the targets of fuzz/ with ASan and UBSan in BUILD_DIR, then runs fuzz_problem and
# fuzz_checkpoint each for the given time from its seed corpus (the shipped problems/ for
# fuzz_problem, fuzz/corpus/checkpoint for the checkpoint targets); new inputs go to
# BUILD_DIR/corpus, not into the repository. Exit 0 when no input crashed,
# hung (10 s), leaked or exhausted 2 GiB; the offending input is kept in BUILD_DIR/artifacts.
# --hdf5 runs fuzz_checkpoint_hdf5 instead, the probe of HDF5 itself behind a valid checksum
# (fuzz/fuzz_checkpoint.cpp), and reports what it finds. Exit 77 (a skip for CTest) without clang.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${2:-build-fuzz}
targets=(problem checkpoint)
[[ "${3:-}" == "--hdf5" ]] && targets=(checkpoint_hdf5)
if ! command -v clang++ >/dev/null; then
  echo "SKIP: clang++ not found (apt-get install clang)"
  exit 77
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DLPM_FUZZ=ON -DLPM_BUILD_TESTS=OFF -DLPM_BUILD_BENCH=OFF -DLPM_OPENMP=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}" >/dev/null
mkdir -p "$build/artifacts"
export LSAN_OPTIONS="suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0"
status=0
for target in "${targets[@]}"; do
  corpus="fuzz/corpus/checkpoint"
  [[ $target == problem ]] && corpus="problems"
  work="$build/corpus/$target"
  mkdir -p "$work"
  echo "fuzz_$target: $seconds s from $(ls "$corpus" | wc -l) corpus inputs"
  if ! "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/artifacts/$target-" "$work" "$corpus" 2>"$build/fuzz_$target.log"; then
    echo "fuzz_$target FAILED: see $build/fuzz_$target.log and $build/artifacts"
    grep -E "ERROR|SUMMARY|#[0-9]+ 0x" "$build/fuzz_$target.log" | head -20
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::new_units_added" "$build/fuzz_$target.log" | sort -u || true
done
exit $status
