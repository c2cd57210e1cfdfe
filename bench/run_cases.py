#!/usr/bin/env python3
"""Runs the speed issue's benchmark cases through `lpm run` and writes their figures as JSON.

Each case is a shipped problem file with a few `--set` overrides (spacing, a short end time so a
case takes a fixed number of steps, no snapshots); the figures come from the run's summary.json:
particle updates per second (particles x steps / loop time), loop components and peak memory
(getrusage of the child, ru_maxrss; also net of the footprint of `lpm info`, the libraries alone). Usage:

    /usr/bin/python3 bench/run_cases.py [--lpm build/src/app/lpm] [--threads 1] [--cases a,b]
                                        [--output bench/results.json]

Then `scripts/bench_table.py bench/results.json` prints the table against the issue's targets.
"""
import argparse
import json
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time

# name -> (problem file, --set overrides, what it measures)
CASES = {
    "disk_2d_particle": ("problems/liquid_disk_2d.toml",
                         ["particles.spacing=0.0056", "scheme.form=\"particle\"", "time.end_time=2.7e-4", "output.interval=1e9"],
                         "2D disk, particle form, limited BW, 1.2e5 particles, ~20 steps"),
    # The opt-in reuse of the particle form's geometry (scheme.operator_reuse): answers differ
    # (docs/performance.md, round 6); the disk's particles move far less than the bound here.
    "disk_2d_particle_reuse": ("problems/liquid_disk_2d.toml",
                               ["particles.spacing=0.0056", "scheme.form=\"particle\"", "time.end_time=2.7e-4",
                                "output.interval=1e9", "scheme.operator_reuse=0.1"],
                               "2D disk, particle form, operator_reuse = 0.1, 1.2e5 particles, ~20 steps"),
    # The opt-in kept stencils with refitted weights (scheme.stencil_reuse): answers differ
    # (docs/performance.md, round 7).
    "disk_2d_particle_stencils": ("problems/liquid_disk_2d.toml",
                                  ["particles.spacing=0.0056", "scheme.form=\"particle\"", "time.end_time=2.7e-4",
                                   "output.interval=1e9", "scheme.stencil_reuse=0.1"],
                                  "2D disk, particle form, stencil_reuse = 0.1, 1.2e5 particles, ~20 steps"),
    "disk_2d_flux": ("problems/liquid_disk_2d.toml",
                     ["particles.spacing=0.0056", "time.end_time=2.7e-4", "output.interval=1e9"],
                     "2D disk, pairwise flux form, 1.2e5 particles, ~20 steps"),
    # The shipped ball is the flux form with its surface closure (issue 17); this case is the particle form.
    "ball_3d_particle": ("problems/vacuum_ball_3d.toml",
                         ["particles.spacing=0.035", "scheme.form=\"particle\"", "scheme.surface_closure=false",
                          "time.end_time=0.045", "output.times=[]"],
                         "3D vacuum ball, particle form, 9.8e4 particles"),
    "ball_3d_flux": ("problems/vacuum_ball_3d.toml",
                     ["particles.spacing=0.035", "scheme.form=\"conservative\"", "time.end_time=0.045",
                      "output.times=[]"],
                     "3D vacuum ball, pairwise flux form, 9.8e4 particles"),
    "sod_2d_full": ("problems/sod_2d.toml", ["particles.spacing=0.0025", "output.times=[]"],
                    "2D Sod, 16,000 unknowns, whole run to t = 0.2"),
    # The opt-in one-stage step (time.pair_step = "hancock"): the same cases, answers differ
    # (docs/performance.md, round 4).
    "disk_2d_flux_hancock": ("problems/liquid_disk_2d.toml",
                             ["particles.spacing=0.0056", "time.end_time=2.7e-4", "output.interval=1e9",
                              "time.pair_step=\"hancock\""],
                             "2D disk, flux form, Hancock step, 1.2e5 particles, ~20 steps"),
    "ball_3d_flux_hancock": ("problems/vacuum_ball_3d.toml",
                             ["particles.spacing=0.035", "scheme.form=\"conservative\"", "time.end_time=0.045",
                              "output.times=[]", "time.pair_step=\"hancock\""],
                             "3D vacuum ball, flux form, Hancock step, 9.8e4 particles"),
    "sod_2d_full_hancock": ("problems/sod_2d.toml",
                            ["particles.spacing=0.0025", "output.times=[]", "time.pair_step=\"hancock\"",
                             "time.pair_cfl=\"spacing\""],
                            "2D Sod, 16,000 unknowns, whole run, Hancock step and pair_cfl = spacing"),
    "disk_2d_flux_small": ("problems/liquid_disk_2d.toml",
                           ["particles.spacing=0.0177", "time.end_time=8.6e-4", "output.interval=1e9"],
                           "2D disk, flux form, 1.2e4 particles (size scaling, small end)"),
    "disk_2d_flux_large": ("problems/liquid_disk_2d.toml",
                           ["particles.spacing=0.00177", "time.end_time=2.6e-5", "output.interval=1e9"],
                           "2D disk, flux form, 1.2e6 particles (size scaling, large end)"),
}
# No snapshots (the disk files give an interval, the others a list of times; each case clears its own).
QUIET = ["output.initial_snapshot=false", "output.progress_seconds=0", "output.surface_every=1000000"]


def run_case(lpm, name, threads):
    path, sets, what = CASES[name]
    out = tempfile.mkdtemp(prefix=f"lpm_bench_{name}_")
    cmd = [lpm, "run", path, "--output", out]
    for s in sets + QUIET:
        cmd += ["--set", s]
    env = dict(os.environ, OMP_NUM_THREADS=str(threads), OMP_WAIT_POLICY="PASSIVE")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.time()
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True)
    wall = time.time() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        sys.stderr.write(proc.stdout + proc.stderr)
        raise SystemExit(f"{name}: lpm exited {proc.returncode}")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    # ru_maxrss of RUSAGE_CHILDREN is the largest child so far: run cases in separate processes
    # (this script does, one at a time), so the first run of each invocation is exact and later
    # ones are exact when they are the largest; peak_kib_per_particle is reported per case anyway.
    comps = {k: v.get("seconds") for k, v in summary.get("components", {}).items() if isinstance(v, dict)}
    # The process's own footprint (libraries, HDF5) without particles: `lpm info` in a fresh child.
    base = subprocess.run([sys.executable, "-c", "import resource,subprocess,sys; subprocess.run(sys.argv[1:], "
                           "capture_output=True); print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss)",
                           lpm, "info"], capture_output=True, text=True)
    baseline_kib = int(base.stdout.strip() or 0)
    return {
        "case": name, "what": what, "command": " ".join(cmd), "threads": threads,
        "particles": summary["particles"], "steps": summary["steps"],
        "particle_updates_per_second": summary["particle_updates_per_second"],
        "wall_seconds": summary["wall_seconds"], "cpu_seconds": (after.ru_utime + after.ru_stime) -
        (before.ru_utime + before.ru_stime), "elapsed_seconds": wall,
        "peak_rss_kib": after.ru_maxrss,
        "peak_kib_per_particle": after.ru_maxrss / max(1, summary["particles"]),
        "baseline_rss_kib": baseline_kib,
        "net_kib_per_particle": (after.ru_maxrss - baseline_kib) / max(1, summary["particles"]),
        "components_seconds": comps, "status": summary.get("status"),
        "errors": summary.get("errors"),
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--lpm", default="build/src/app/lpm")
    ap.add_argument("--threads", default="1", help="comma-separated thread counts")
    ap.add_argument("--cases", default=",".join(k for k in CASES if not k.endswith("_large")))
    ap.add_argument("--output", default="bench/results.json")
    ap.add_argument("--repeat", type=int, default=1,
                    help="runs per case, the one with the least CPU time kept (the session box is a shared VM: "
                         "single runs of identical code varied by up to 30 %%)")
    args = ap.parse_args()
    results = []
    for name in args.cases.split(","):
        for t in args.threads.split(","):
            runs = []
            for _ in range(args.repeat):
                # A fresh interpreter per case keeps ru_maxrss that case's own peak.
                r = subprocess.run([sys.executable, __file__, "--single", name, t, args.lpm], capture_output=True,
                                   text=True)
                if r.returncode != 0:
                    sys.stderr.write(r.stderr)
                    raise SystemExit(r.returncode)
                runs.append(json.loads(r.stdout))
            best = min(runs, key=lambda run: run["cpu_seconds"])
            best["repeats_cpu_seconds"] = [run["cpu_seconds"] for run in runs]
            results.append(best)
            print(f"{name} threads={t}: {results[-1]['particle_updates_per_second']:.3g}/s, "
                  f"{results[-1]['peak_kib_per_particle']:.2f} KiB/particle "
                  f"({results[-1]['net_kib_per_particle']:.2f} net of lpm's own footprint)", flush=True)
    doc = {"machine": {"cpu": platform.processor() or platform.machine(), "node": platform.node(),
                       "cpus": os.cpu_count()}, "date": time.strftime("%Y-%m-%d %H:%M"), "results": results}
    with open(args.output, "w") as f:
        json.dump(doc, f, indent=1)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    if len(sys.argv) == 5 and sys.argv[1] == "--single":
        print(json.dumps(run_case(sys.argv[4], sys.argv[2], int(sys.argv[3]))))
    else:
        main()
