#!/usr/bin/python3
"""The 1D shock tubes at equal unknowns: lpm's particles beside the PLM-HLLC-RK3 grid solver of
src/reference (the fine-grid reference solver, run at as many cells as the run has particles),
both against the exact Riemann solution. One Markdown table on stdout.

  grid_comparison.py [--lpm PATH] [--problems sod_1d,lax_1d,...] [--spacings 0.0025,0.00125,0.000625]

Each problem runs as shipped at each spacing (`lpm run`, L1(rho) and loop seconds from its
summary.json: volume-weighted over the particles). The grid solution at N = the run's particle
count comes from `lpm reference --set reference.kind=grid --set reference.grid_cells=N`, the
exact one from `--set reference.kind=exact`, both sampled at 20,000 equally spaced points, and
the grid's L1(rho) is the mean |rho_grid - rho_exact| over them (the same integral over the
domain divided by its length). The grid's cost is the wall time of its `lpm reference` call
(process start included, about 0.05 s). Exit 1 when a run fails.
"""
import argparse
import csv
import json
import os
import pathlib
import subprocess
import sys
import tempfile
import time

REPO = pathlib.Path(__file__).resolve().parent.parent
PROBLEMS = "sod_1d,lax_1d,toro1_1d,toro2_1d,toro3_1d,toro4_1d,toro5_1d"


def density(path):
    with open(path) as f:
        rows = [r for r in csv.reader(line for line in f if not line.startswith("#"))]
    head = rows[0]
    k = head.index("density")
    return [float(r[k]) for r in rows[1:]]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lpm", default=str(REPO / "build" / "src" / "app" / "lpm"))
    ap.add_argument("--problems", default=PROBLEMS)
    ap.add_argument("--spacings", default="0.0025,0.00125,0.000625")
    a = ap.parse_args()
    env = dict(os.environ, OMP_NUM_THREADS="1")
    print("| problem | particles = cells | lpm L1(rho) | grid L1(rho) | lpm / grid | lpm loop s | grid s |")
    print("|---|---:|---:|---:|---:|---:|---:|")
    failed = False
    with tempfile.TemporaryDirectory() as tmp:
        for name in a.problems.split(","):
            problem = str(REPO / "problems" / f"{name}.toml")
            for h in a.spacings.split(","):
                out = os.path.join(tmp, f"{name}_{h}")
                r = subprocess.run([a.lpm, "run", problem, "--output", out, "--set", f"particles.spacing={h}",
                                    "--set", "output.progress_seconds=0"], capture_output=True, text=True, env=env)
                if r.returncode != 0:
                    print(f"| {name} | h = {h}: lpm exited {r.returncode} | | | | | |")
                    failed = True
                    continue
                s = json.load(open(os.path.join(out, "summary.json")))
                n = s["particles"]
                lp = s["errors"]["density"]["L1"]
                loop = sum(v for k, v in s["timings"].items() if k not in ("output", "reference_and_errors"))
                files = {}
                start = time.time()
                for kind, extra in (("grid", ["--set", f"reference.grid_cells={n}"]), ("exact", [])):
                    files[kind] = os.path.join(tmp, f"{name}_{h}_{kind}.csv")
                    rr = subprocess.run([a.lpm, "reference", problem, "--set", f"reference.kind={kind}", *extra,
                                         "--points", "20000", "--output", files[kind]], capture_output=True, text=True,
                                        env=env)
                    if rr.returncode != 0:
                        sys.exit(f"{name}: lpm reference ({kind}) exited {rr.returncode}: {rr.stderr}")
                    if kind == "grid":
                        grid_seconds = time.time() - start
                g, e = density(files["grid"]), density(files["exact"])
                grid = sum(abs(x - y) for x, y in zip(g, e)) / len(g)
                print(f"| {name} | {n} | {lp:.3e} | {grid:.3e} | {lp / grid:.2f} | {loop:.3f} | {grid_seconds:.3f} |",
                      flush=True)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
