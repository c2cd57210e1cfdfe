#!/usr/bin/env bash
# Fuzzes the problem-file reader and the checkpoint reader with libFuzzer (clang from Debian):
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [BUILD_DIR]        (defaults 60, build-fuzz)
# Builds the two targets with ASan and UBSan in BUILD_DIR, then runs each for the given time on a
# copy of its committed corpus (fuzz/corpus/<target>; new inputs go to BUILD_DIR/corpus, not into
# the repository: merge them with `fuzz_X -merge=1 fuzz/corpus/X BUILD_DIR/corpus/X` when wanted).
# Exit 0 when no input crashed, hung (10 s) or exhausted 2 GiB; the offending input is kept in
# BUILD_DIR/artifacts. Exit 77 (a skip for CTest) without clang.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
build=${2:-build-fuzz}
if ! command -v clang++ >/dev/null; then
  echo "SKIP: clang++ not found (apt-get install clang)"
  exit 77
fi
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
  -DLPM_FUZZ=ON -DLPM_BUILD_TESTS=OFF -DLPM_BUILD_BENCH=OFF -DLPM_OPENMP=OFF >/dev/null
cmake --build "$build" -j "$(nproc)" --target fuzz_problem fuzz_checkpoint >/dev/null
mkdir -p "$build/artifacts"
status=0
for target in problem checkpoint; do
  work="$build/corpus/$target"
  mkdir -p "$work"
  echo "fuzz_$target: $seconds s from $(ls fuzz/corpus/$target | wc -l) corpus inputs"
  if ! "$build/fuzz/fuzz_$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
       -artifact_prefix="$build/artifacts/$target-" "$work" "fuzz/corpus/$target" 2>"$build/fuzz_$target.log"; then
    echo "fuzz_$target FAILED: see $build/fuzz_$target.log and $build/artifacts"
    tail -40 "$build/fuzz_$target.log"
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::new_units_added" "$build/fuzz_$target.log" || true
done
exit $status
