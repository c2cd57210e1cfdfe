#!/bin/bash
# Both time.pair_cfl rules on the shipped 2D/3D flux-form problems, one thread: steps, CPU seconds
# (user + system, /usr/bin/time), L1 errors, energy change (docs/performance.md, round 3).
#   LPM=build/src/app/lpm bench/pair_cfl.sh [OUTPUT_DIR]
set -euo pipefail
lpm=${LPM:-build/src/app/lpm}
root=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-/tmp/pair_cfl}
mkdir -p "$out"
run() {
  local name=$1; shift
  for rule in distance spacing; do
    local d="$out/${name}_$rule"
    OMP_NUM_THREADS=1 /usr/bin/time -f "%U %S" -o "$d.time" "$lpm" run "$root/problems/$name.toml" "$@" \
      --set time.pair_cfl=$rule --output "$d" --overwrite >/dev/null 2>&1
    /usr/bin/python3 - "$name" "$rule" "$d" <<'PY'
import json, sys
name, rule, d = sys.argv[1:]
s = json.load(open(d + "/summary.json"))
cpu = sum(map(float, open(d + ".time").read().split()))
e = s.get("errors") or {}
print(name, rule, s["status"], s["steps"], f"{cpu:.2f}", " ".join(f"{k}={v['L1']:.4e}" for k, v in sorted(e.items())),
      "E", f"{s['conservation']['energy']['relative_change']:.1e}")
PY
  done
}
run sod_2d --set particles.spacing=0.0025
run sod_2d
run sod_3d
run noh_2d
run sedov_2d
run liquid_disk_2d
run vacuum_ball_3d
run sod_2d_diagonal
