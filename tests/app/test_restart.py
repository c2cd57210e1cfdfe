#!/usr/bin/python3
"""Checkpoint and restart (issue 18): a run stopped at a step and continued with
`lpm run PROBLEM --restart DIR/checkpoint.h5` ends with the uninterrupted run's snapshots, bit for
bit, for the native stepper in every form and dimension and for ARKODE at fixed and CFL steps;
adaptive ARKODE within its tolerance. Refusals: another problem, a damaged, truncated or foreign
file, another directory."""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

lpm, root = sys.argv[1], sys.argv[2]
failures = []
one_thread = dict(os.environ, OMP_NUM_THREADS="1")


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


def run(*args):
    return subprocess.run([lpm, *args], capture_output=True, text=True, env=one_thread)


def problem(name):
    return os.path.join(root, "problems", name)


def snapshots(d):
    return sorted(f for f in os.listdir(d) if f.startswith("snapshot_"))


def snapshot_times(d):
    times = {}
    for s in snapshots(d):
        with h5py.File(os.path.join(d, s)) as f:
            times[float(f.attrs["time"])] = s
    return times


def largest_difference(a_dir, b_dir, b_may_have_more=False):
    """The largest relative difference over every array of every snapshot of a_dir and b_dir's
    snapshot at the same time (0: the same bits), or None when a time or array is missing or
    misshapen, or b_dir has snapshots a_dir has not (unless b_may_have_more: an interrupted run
    keeps the snapshot of its stop)."""
    ta, tb = snapshot_times(a_dir), snapshot_times(b_dir)
    if not set(ta) <= set(tb) or (not b_may_have_more and set(ta) != set(tb)):
        return None
    worst = 0.0
    for t, s in ta.items():
        with h5py.File(os.path.join(a_dir, s)) as a, h5py.File(os.path.join(b_dir, tb[t])) as b:
            if a.attrs["step"] != b.attrs["step"] or set(a["particles"]) != set(b["particles"]):
                return None
            for k in a["particles"]:
                x, y = a["particles"][k][()], b["particles"][k][()]
                if x.shape != y.shape:
                    return None
                if not np.array_equal(x, y):
                    scale = max(np.abs(x).max(), 1e-300)
                    worst = max(worst, float(np.abs(x.astype(float) - y.astype(float)).max() / scale))
    return worst


def start_evaluation(summary):
    """ARKODE's evaluations of f at a start before the first step: 1 in SUNDIALS 6.x, 0 in 7.x."""
    return 1 if summary["arkode"]["sundials_version"].startswith("6.") else 0


def same_text(a_dir, b_dir, name):
    pa, pb = os.path.join(a_dir, name), os.path.join(b_dir, name)
    return os.path.exists(pa) == os.path.exists(pb) and (not os.path.exists(pa) or open(pa).read() == open(pb).read())


with tempfile.TemporaryDirectory() as tmp:
    # name, problem, --set overrides, the step the first part stops at (None: a third of the
    # run's), whether bits must agree
    cases = [
        ("sod_1d_flux", "sod_1d.toml", ["particles.spacing=0.005"], None, True),
        ("pulse_1d_particle", "gaussian_pulse_1d.toml", ["particles.spacing=0.01"], None, True),
        ("sod_2d_pairs", "sod_2d.toml", ["particles.spacing=0.02"], None, True),
        ("sod_2d_pairs_hancock", "sod_2d.toml", ["particles.spacing=0.02", "time.pair_step=hancock"], None, True),
        ("sound_2d_sweeps", "sound_wave_2d.toml", ["particles.spacing=0.05", "time.end_time=0.1", "output.times=[0.05, 0.1]"], 3, True),
        ("disk_2d_surface", "liquid_disk_2d.toml", ["particles.spacing=0.05", "time.end_time=0.004"], None, True),
        ("disk_2d_particle", "liquid_disk_2d.toml",
         ["particles.spacing=0.05", "time.end_time=0.004", "scheme.form=particle"], None, True),
        # scheme.operator_reuse: the restart builds the interrupted run's last geometry again
        # (the disk keeps its first build throughout; the pulse rebuilds about every other step).
        ("disk_2d_particle_reuse", "liquid_disk_2d.toml",
         ["particles.spacing=0.05", "time.end_time=0.004", "scheme.form=particle", "scheme.operator_reuse=0.1"], None, True),
        ("pulse_1d_particle_reuse", "gaussian_pulse_1d.toml",
         ["particles.spacing=0.01", "scheme.operator_reuse=0.05"], None, True),
        # scheme.stencil_reuse: the restart builds the last build's stencils again and refits them at
        # the restored positions (the disk keeps its first stencils; the pulse re-chooses them often).
        ("disk_2d_particle_stencils", "liquid_disk_2d.toml",
         ["particles.spacing=0.05", "time.end_time=0.004", "scheme.form=particle", "scheme.stencil_reuse=0.1"], None, True),
        ("pulse_1d_particle_stencils", "gaussian_pulse_1d.toml",
         ["particles.spacing=0.01", "scheme.stencil_reuse=0.05"], None, True),
        ("sod_3d_pairs", "sod_3d.toml", ["particles.spacing=0.04", "time.end_time=0.1", "output.times=[0.05, 0.1]"], 3, True),
        ("sod_2d_pairs_arkode", "sod_2d.toml", ["particles.spacing=0.02", "time.integrator=arkode"], None, True),
        ("sound_2d_particle_arkode", "sound_wave_2d.toml",
         ["particles.spacing=0.05", "time.end_time=0.1", "output.times=[0.05, 0.1]", "time.integrator=arkode"], None, True),
        ("sod_1d_arkode_cfl", "sod_1d.toml", ["particles.spacing=0.005", "time.integrator=arkode"], None, True),
        ("pulse_1d_arkode_fixed", "gaussian_pulse_1d.toml",
         ["particles.spacing=0.01", "time.integrator=arkode", "time.dt=2e-5"], None, True),
        ("pulse_1d_arkode_adaptive", "gaussian_pulse_1d.toml",
         ["particles.spacing=0.01", "time.integrator=arkode", "time.table=BOGACKI_SHAMPINE_4_2_3",
          "time.rtol=1e-6"], None, False),
    ]
    for name, file, sets, stop_at, bitwise in cases:
        args = [a for s in sets for a in ("--set", s)]
        whole, parts = os.path.join(tmp, name + "_whole"), os.path.join(tmp, name + "_parts")
        r = run("run", problem(file), "--output", whole, *args)
        check(r.returncode == 0, f"{name}: the uninterrupted run exits 0 ({r.stderr[-300:]})")
        if r.returncode != 0:
            continue
        steps = json.load(open(os.path.join(whole, "summary.json")))["steps"]
        stop_at = stop_at or max(1, steps // 3)
        # time.max_steps stops the run at a known step with its checkpoint; the restart may raise it.
        r = run("run", problem(file), "--output", parts, *args, "--set", f"time.max_steps={stop_at}")
        ckpt = os.path.join(parts, "checkpoint.h5")
        check(r.returncode == 1 and "time.max_steps" in r.stderr and os.path.exists(ckpt),
              f"{name}: stopped at step {stop_at} with a checkpoint ({r.returncode}: {r.stderr[-300:]})")
        if not os.path.exists(ckpt):
            continue
        with h5py.File(ckpt) as f:
            check(int(f["checkpoint"].attrs["step"]) == stop_at, f"{name}: the checkpoint is at step {stop_at}")
        # A snapshot the stopped run might have written after its checkpoint (here a stand-in)
        # belongs to the part a restart redoes: removed.
        stale = os.path.join(parts, "snapshot_00099.h5")
        shutil.copy(os.path.join(parts, "snapshot_00000.h5"), stale)
        r = run("run", problem(file), *args, "--restart", ckpt)
        check(r.returncode == 0, f"{name}: the restart exits 0 ({r.stderr[-300:]})")
        check(not os.path.exists(stale), f"{name}: the restart removed a snapshot later than its checkpoint")
        diff = largest_difference(whole, parts)
        sw, sp = (json.load(open(os.path.join(d, "summary.json"))) for d in (whole, parts))
        print(f"{name}: restart at step {stop_at}: largest relative difference {diff}, steps {sw['steps']} / {sp['steps']}")
        check(sp.get("restart", {}).get("step") == stop_at, f"{name}: summary.json restart.step")
        check(not os.path.exists(os.path.join(parts, "last_good.h5")), f"{name}: the restart removed the stopped run's last_good.h5")
        if bitwise:
            check(diff == 0.0, f"{name}: the restarted run's snapshots equal the uninterrupted run's bit for bit ({diff})")
            # ARKODE 6.x evaluates f once more when it starts again (7.x does not evaluate f at a
            # start); the native steppers count the same.
            extra = 1 if "arkode" in name and start_evaluation(sw) else 0
            check(sw["steps"] == sp["steps"] and sw["rhs_evaluations"] + extra == sp["rhs_evaluations"],
                  f"{name}: the same steps and rhs evaluations ({sw['steps']}, {sp['steps']}; "
                  f"{sw['rhs_evaluations']}, {sp['rhs_evaluations']})")
            for text in ("snapshots.xmf", "surface.csv", "dt_history.csv"):
                check(same_text(whole, parts, text), f"{name}: {text} equals the uninterrupted run's")
        else:
            # Adaptive steps: the controller's error history is not in the checkpoint, only the last
            # step size, so the steps after the restart differ; both runs keep the error within
            # rtol-sized bounds of each other (the pulse's solution is of order 1).
            check(diff is not None and diff < 1e-4, f"{name}: within the tolerance of the uninterrupted run ({diff})")

    # A stop (here the wall time) writes a checkpoint; the restart finishes the run.
    sets = ["--set", "particles.spacing=0.0075"]
    whole, d = os.path.join(tmp, "stopped_whole"), os.path.join(tmp, "stopped")
    run("run", problem("sod_2d.toml"), "--output", whole, *sets)
    r = run("run", problem("sod_2d.toml"), "--output", d, *sets, "--wall-time", "0.5")
    check(r.returncode == 3 and os.path.exists(os.path.join(d, "checkpoint.h5")) and "--restart" in r.stderr,
          f"a stopped run exits 3 with a checkpoint and says how to continue ({r.returncode}: {r.stderr[-300:]})")
    r = run("run", problem("sod_2d.toml"), *sets, "--restart", os.path.join(d, "checkpoint.h5"))
    check(r.returncode == 0 and largest_difference(whole, d, b_may_have_more=True) == 0.0,
          f"the restart of a stopped run ends as the uninterrupted run ({r.returncode}: {r.stderr[-300:]})")

    # SIGKILL: nothing can run, but every CSV row written so far is whole (flushed row by row).
    d = os.path.join(tmp, "killed")
    proc = subprocess.Popen([lpm, "run", problem("sod_2d.toml"), "--output", d, "--set", "particles.spacing=0.0075",
                             "--set", "time.integrator=arkode"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            env=one_thread)
    time.sleep(1.5)
    proc.kill()
    proc.wait()
    rows = open(os.path.join(d, "dt_history.csv")).read().split("\n") if os.path.exists(os.path.join(d, "dt_history.csv")) else []
    check(len(rows) > 2 and rows[-1] == "" and all(len(r.split(",")) == 4 for r in rows[:-1]),
          f"a killed ARKODE run leaves dt_history.csv with whole rows ({len(rows)} lines)")

    # Checkpoints on a schedule, and a finished run extended to a later time.
    d = os.path.join(tmp, "every")
    r = run("run", problem("sod_1d.toml"), "--output", d, "--set", "particles.spacing=0.005",
            "--set", "output.checkpoint_every=25", "--set", "time.end_time=0.1", "--set", "output.times=[0.1]")
    s = json.load(open(os.path.join(d, "summary.json")))
    check(r.returncode == 0 and s["checkpoint"]["step"] == s["steps"] and s["checkpoint"]["written"] == s["steps"] // 25 + 1,
          f"checkpoints every 25 steps and at the end ({s.get('checkpoint')}, {s['steps']} steps)")
    d2 = os.path.join(tmp, "every_arkode")
    r = run("run", problem("sod_1d.toml"), "--output", d2, "--set", "particles.spacing=0.005", "--set",
            "time.integrator=arkode", "--set", "output.checkpoint_every=7", "--set", "time.max_steps=30")
    with h5py.File(os.path.join(d2, "checkpoint.h5")) as f:
        steps, rhs = int(f["checkpoint"].attrs["step"]), int(f["checkpoint"].attrs["rhs_evaluations"])
    # Checkpoints every 7 steps, the last at time.max_steps; SSP_RK3 at a fixed CFL: 3 evaluations
    # a step and (SUNDIALS 6.x) one at the start.
    s = json.load(open(os.path.join(d2, "summary.json")))
    check(steps == 30 and rhs == 3 * 30 + start_evaluation(s) and s["checkpoint"]["written"] == 30 // 7 + 1,
          f"ARKODE checkpoints on a schedule, counting steps and evaluations ({steps}, {rhs}, {s.get('checkpoint')})")
    r = run("run", problem("sod_1d.toml"), "--set", "particles.spacing=0.005", "--restart", os.path.join(d, "checkpoint.h5"))
    s = json.load(open(os.path.join(d, "summary.json")))
    check(r.returncode == 0 and s["final_time"] == 0.2 and snapshots(d) == snapshots(os.path.join(tmp, "sod_1d_flux_whole")),
          f"a finished run extended by --restart with a later time.end_time ({r.returncode}: {r.stderr[-200:]})")

    d = os.path.join(tmp, "seconds")
    r = run("run", problem("sod_1d.toml"), "--output", d, "--set", "particles.spacing=0.005",
            "--set", "output.checkpoint_seconds=1e-6")
    s = json.load(open(os.path.join(d, "summary.json")))
    check(r.returncode == 0 and s["checkpoint"]["written"] >= s["steps"] // 2,
          f"output.checkpoint_seconds writes a checkpoint whenever that much wall time passed ({s.get('checkpoint')})")

    # Refusals: exit 2, the checkpoint's directory untouched.
    ckpt = os.path.join(tmp, "sod_2d_pairs_parts", "checkpoint.h5")
    before = {f: os.path.getmtime(os.path.join(os.path.dirname(ckpt), f)) for f in os.listdir(os.path.dirname(ckpt))}
    refusals = [
        ("another problem", [problem("sod_2d.toml"), "--set", "particles.spacing=0.02", "--set", "time.cfl=0.3"], "time.cfl"),
        ("another dimension", [problem("sod_1d.toml")], "1D"),
        ("another directory", [problem("sod_2d.toml"), "--set", "particles.spacing=0.02", "--output",
                               os.path.join(tmp, "elsewhere")], "checkpoint's directory"),
    ]
    for what, args, says in refusals:
        r = run("run", *args, "--restart", ckpt)
        check(r.returncode == 2 and says in r.stderr, f"--restart with {what} exits 2 naming it ({r.returncode}: {r.stderr[-300:]})")
    blob = open(ckpt, "rb").read()
    damaged = [("a flipped byte", blob[:5000] + bytes([blob[5000] ^ 1]) + blob[5001:], "checksum"),
               ("a truncated file", blob[: len(blob) // 2], "truncated"),
               ("a snapshot", open(os.path.join(os.path.dirname(ckpt), "snapshot_00001.h5"), "rb").read(), "header"),
               ("an empty file", b"", "header")]
    for what, content, says in damaged:
        d = os.path.join(tmp, "damaged")
        os.makedirs(d, exist_ok=True)
        open(os.path.join(d, "checkpoint.h5"), "wb").write(content)
        r = run("run", problem("sod_2d.toml"), "--set", "particles.spacing=0.02", "--restart", os.path.join(d, "checkpoint.h5"))
        check(r.returncode == 2 and says in r.stderr, f"--restart from {what} exits 2 saying so ({r.returncode}: {r.stderr[-300:]})")
    r = run("run", problem("sod_2d.toml"), "--restart", os.path.join(tmp, "none", "checkpoint.h5"))
    check(r.returncode == 2, f"--restart from a missing file exits 2 ({r.returncode})")
    after = {f: os.path.getmtime(os.path.join(os.path.dirname(ckpt), f)) for f in os.listdir(os.path.dirname(ckpt))}
    check(before == after, "refused restarts leave the checkpoint's directory untouched")

print(f"checks: {len(failures)} failed")
sys.exit(1 if failures else 0)
