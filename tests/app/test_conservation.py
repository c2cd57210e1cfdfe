#!/usr/bin/python3
"""Total mass and energy over every shipped shock and free-surface problem (summary.json's
"conservation"), run to its end time at coarse spacings so that the whole set takes seconds.

Bounds, and why:
- mass: the particles' masses are fixed, so the total is the same bits (0).
- energy, conservative forms (1D mass-coordinate fluxes, 2D/3D pairwise fluxes) with walls, free
  surfaces at zero vacuum pressure or periodic sides: each face's exchange cancels exactly between
  its two particles and walls and free surfaces do no work, so only the rounding of the sums is
  left: 1e-12 relative (measured up to 1.1e-14 over a few hundred steps).
- energy, particle form: it is not conservative. The radial 1D ball is the one shipped particle-form
  free-surface problem that cannot use the flux form (that form is planar only); its drift is
  bounded at its measured size (-3.1 % at h = 0.01 to t = 0.5) with 20 % room, as a regression
  bound, not a property of the method (issue 17 tracks it).
Problems with outflow sides are not here: energy leaves through them (Toro 1's inflowing left state
does P u t = 0.15 of work by t = 0.2, and its total rises by 14.9 %).

  test_conservation.py LPM REPO
"""
import json
import os
import subprocess
import sys
import tempfile

lpm, root = sys.argv[1], sys.argv[2]

# problem -> (--set overrides at coarse spacing, relative energy bound)
ROUND_OFF = 1e-12
CASES = {
    "sod_1d": ([], ROUND_OFF),
    "toro3_1d": ([], ROUND_OFF),
    "toro4_1d": ([], ROUND_OFF),
    "stiffened_shock_tube_1d": ([], ROUND_OFF),
    "water_shock_tube_1d": ([], ROUND_OFF),
    "mercury_shock_tube_1d": ([], ROUND_OFF),
    "vacuum_expansion_1d": ([], ROUND_OFF),
    "sod_2d": (["particles.spacing=0.02"], ROUND_OFF),
    "sod_2d_diagonal": (["particles.spacing=0.05"], ROUND_OFF),
    "sod_3d": (["particles.spacing=0.04"], ROUND_OFF),
    "noh_2d": (["particles.spacing=0.04"], ROUND_OFF),
    "sedov_2d": (["particles.spacing=0.04"], ROUND_OFF),
    "liquid_disk_2d": (["particles.spacing=0.05"], ROUND_OFF),
    "rotating_liquid_disk_2d": (["particles.spacing=0.1", "time.end_time=0.1", "output.times=[0.1]"], ROUND_OFF),
    "vacuum_ball_3d": (["particles.spacing=0.2"], ROUND_OFF),
    "kelvin_helmholtz_2d": (["particles.spacing=0.03125", "time.end_time=0.5"], ROUND_OFF),
    "vacuum_ball_spherical_1d": (["particles.spacing=0.01"], 0.031 * 1.2),
}

failures = []
with tempfile.TemporaryDirectory() as tmp:
    for name, (sets, bound) in CASES.items():
        out = os.path.join(tmp, name)
        cmd = [lpm, "run", os.path.join(root, "problems", name + ".toml"), "--output", out,
               "--set", "output.progress_seconds=0", "--set", "reference.kind=none"]
        for s in sets:
            cmd += ["--set", s]
        r = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, OMP_NUM_THREADS="1"))
        if r.returncode != 0:
            failures.append(f"{name}: lpm exited {r.returncode}: {r.stderr[-300:]}")
            continue
        c = json.load(open(os.path.join(out, "summary.json")))["conservation"]
        mass, energy = c["mass"]["relative_change"], c["energy"]["relative_change"]
        ok = mass == 0.0 and energy is not None and abs(energy) <= bound
        print(f"{name:28s} mass {mass:.1e}  energy {energy:+.3e}  (bound {bound:.1e})  {'ok' if ok else 'FAIL'}")
        if not ok:
            failures.append(f"{name}: mass change {mass}, energy change {energy} beyond {bound}")

for f in failures:
    print("FAIL:", f)
sys.exit(1 if failures else 0)
