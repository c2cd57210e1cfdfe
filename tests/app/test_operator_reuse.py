#!/usr/bin/python3
"""scheme.operator_reuse (particle form, native stepper): the geometry of a step (neighbour lists,
images, WLS operators) kept while no particle has moved more than the bound (in local spacings)
since it was built. Checks, each of which fails if the option is broken or silently off:

- the 1D Gaussian pulse (problems/gaussian_pulse_1d.toml) at h = 0.005 and 0.0025 with bound
  0.02: some steps reuse and some rebuild (the bound is what decides), L1(P) within 1.25 of the
  rebuilt run at each spacing (measured 1.005 and 1.085: the stale operators' error is first
  order in the time between builds, so it grows relative to the second-order error as h falls;
  the margin covers the coarse run's 0.5 % and the fine one's 8.5 %) and still falling with h by
  at least a factor 0.6 (measured 0.27; second order would be 0.25);
- the liquid disk at small amplitude (amplitude 10, linear acoustics as the reference, h = 0.025,
  one crossing): its particles move far less than 0.1 spacing, so every step after the first
  reuses, and L1(P) is no worse than the rebuilt run's (measured 0.0543 against 0.0655: 0.83);
- the same disk on two threads: the same bits as on one (the reuse decision is a max reduction);
- the option refused where it does not apply (conservative form; ARKODE): exit 2, key named.

scheme.stencil_reuse (the lists, images and stencil points kept, the weights refitted every step):
- the pulse at h = 0.005 and 0.0025 with bound 0.3: most steps keep their stencils, and L1(P) is
  the rebuilt run's within 1 % (measured the same to 1e-12: a 1D chain's one-sided stencils are
  the same points whenever they are chosen, so only the fit's round-off differs) and falls with h
  at second order (bound 0.3; measured 0.25);
- the disk at amplitude 10 (one crossing): all steps after the first keep their stencils, L1(P)
  no worse than rebuilt (measured 0.0544 against 0.0655: the rebuilt stencils' membership
  flickers with the flow's 1e-3-spacing displacements, docs/accuracy.md), and the same bits on
  two threads;
- refused together with operator_reuse, with the conservative form and under ARKODE.

    test_operator_reuse.py LPM REPO
"""
import glob
import json
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

lpm, root = sys.argv[1], sys.argv[2]
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


def run(problem, out, sets, threads=1):
    cmd = [lpm, "run", os.path.join(root, "problems", problem), "--output", out, "--set", "output.progress_seconds=0"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": str(threads)})
    if r.returncode != 0:
        sys.exit(f"{problem} {sets}: lpm exited {r.returncode}: {r.stderr[-400:]}")
    return json.load(open(os.path.join(out, "summary.json")))


def check_disk(tmp, disk, key, e_rebuilt, what):
    """The disk with `key` = 0.1 on one and two threads: every step after the first reuses, L1(P) is
    no worse than rebuilding, and both thread counts give the same bits. Returns the one-thread summary."""
    one = run("liquid_disk_2d.toml", os.path.join(tmp, f"{key}_1"), disk + [f"scheme.{key}=0.1"])
    run("liquid_disk_2d.toml", os.path.join(tmp, f"{key}_2"), disk + [f"scheme.{key}=0.1"], threads=2)
    e = one["errors"]["pressure"]["L1"]
    n = one[key]["reused_steps"]
    print(f"disk: L1(P) rebuilt {e_rebuilt:.5e}, {what} {e:.5e} ({n} of {one['steps']} steps)")
    check(n == one["steps"] - 1, f"disk, {key}: {n} of {one['steps']} steps reused (want all but the first)")
    check(e <= e_rebuilt, f"disk, {key}: L1(P) raised from {e_rebuilt:.5e} to {e:.5e}")
    for a in sorted(glob.glob(os.path.join(tmp, f"{key}_1", "snapshot_*.h5"))):
        with h5py.File(a) as f, h5py.File(a.replace(f"{key}_1", f"{key}_2")) as g:
            for k in f["particles"]:
                check(np.array_equal(f["particles"][k][()], g["particles"][k][()]),
                      f"disk, {key}: {os.path.basename(a)} {k} differs between one and two threads")
    return one


def check_refused(key, extras):
    """`lpm check` of the particle-form disk with `key` = 0.1 and each of `extras` exits 2 naming the key."""
    for extra in extras:
        r = subprocess.run([lpm, "check", os.path.join(root, "problems", "liquid_disk_2d.toml"), "--set",
                            'scheme.form="particle"', "--set", f"scheme.{key}=0.1", "--set", extra],
                           capture_output=True, text=True)
        check(r.returncode == 2 and key in r.stderr,
              f"{key} with {extra}: lpm check exited {r.returncode} ({r.stderr.strip()[-200:]}), want 2 naming {key}")


with tempfile.TemporaryDirectory() as tmp:
    errors = {}
    for h in (0.005, 0.0025):
        for bound in (0.0, 0.02):
            s = run("gaussian_pulse_1d.toml", os.path.join(tmp, f"pulse_{h}_{bound}"),
                    [f"particles.spacing={h}", f"scheme.operator_reuse={bound}"])
            reused = s["operator_reuse"]["reused_steps"]
            errors[h, bound] = s["errors"]["pressure"]["L1"]
            if bound == 0.0:
                check(reused == 0, f"pulse h = {h}: {reused} steps reused with the bound 0")
            else:
                check(0 < reused < s["steps"], f"pulse h = {h}: {reused} of {s['steps']} steps reused (want some, not all)")
        ratio = errors[h, 0.02] / errors[h, 0.0]
        print(f"pulse h = {h}: L1(P) rebuilt {errors[h, 0.0]:.5e}, reused {errors[h, 0.02]:.5e} (ratio {ratio:.3f})")
        check(ratio <= 1.25, f"pulse h = {h}: reuse raised L1(P) by {ratio:.3f} (bound 1.25)")
    fall = errors[0.0025, 0.02] / errors[0.005, 0.02]
    check(fall <= 0.6, f"pulse with reuse: L1(P) fell by {fall:.3f} only from h = 0.005 to 0.0025 (bound 0.6)")

    disk = ["particles.spacing=0.025", 'scheme.form="particle"', "fluid.0.initial.amplitude=10.0",
            "reference.kind=exact", "time.end_time=0.00976", "output.interval=1"]
    rebuilt = run("liquid_disk_2d.toml", os.path.join(tmp, "disk_0"), disk)
    e0 = rebuilt["errors"]["pressure"]["L1"]
    check_disk(tmp, disk, "operator_reuse", e0, "reused")
    check_refused("operator_reuse", ['scheme.form="conservative"', 'time.integrator="arkode"'])

    # scheme.stencil_reuse
    for h in (0.005, 0.0025):
        for bound in (0.0, 0.3):
            s = run("gaussian_pulse_1d.toml", os.path.join(tmp, f"spulse_{h}_{bound}"),
                    [f"particles.spacing={h}", f"scheme.stencil_reuse={bound}"])
            kept = s["stencil_reuse"]["reused_steps"]
            errors[h, "stencils", bound] = s["errors"]["pressure"]["L1"]
            check(s["stencil_reuse"]["refit_failures"] == 0, f"pulse h = {h}: refits failed")
            if bound == 0.0:
                check(kept == 0, f"pulse h = {h}: {kept} steps kept their stencils with the bound 0")
            else:
                check(s["steps"] // 2 < kept < s["steps"], f"pulse h = {h}: {kept} of {s['steps']} steps kept their stencils")
        ratio = errors[h, "stencils", 0.3] / errors[h, "stencils", 0.0]
        print(f"pulse h = {h}: L1(P) rebuilt {errors[h, 'stencils', 0.0]:.5e}, stencils kept {errors[h, 'stencils', 0.3]:.5e}")
        check(abs(ratio - 1.0) <= 0.01, f"pulse h = {h}: kept stencils changed L1(P) by {ratio:.4f} (bound 1 %)")
    fall = errors[0.0025, "stencils", 0.3] / errors[0.005, "stencils", 0.3]
    check(fall <= 0.3, f"pulse with kept stencils: L1(P) fell by {fall:.3f} only from h = 0.005 to 0.0025 (bound 0.3)")

    check_disk(tmp, disk, "stencil_reuse", e0, "stencils kept")
    check_refused("stencil_reuse", ['scheme.form="conservative"', 'time.integrator="arkode"', "scheme.operator_reuse=0.1"])

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
