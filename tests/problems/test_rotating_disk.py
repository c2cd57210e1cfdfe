#!/usr/bin/python3
"""The slowly rotating liquid disk (problems/rotating_liquid_disk_2d.toml: stiffened gas, rigid
rotation at flow Mach 0.005, free surface, t = 0.6 = 0.098 of a revolution) against its exact
rotation (summary.json's errors, L1 volume means; velocity error |u - Omega x (-y, x)|).

Measured (2026-12-25, docs/implicit.md "Rotating liquid disk"), shipped scheme (native stepper,
pairwise flux form, limited slopes), hexagonal lattices; "symmetric": a particle at the centre,
so that the lattice disk has the hexagon's 6-fold symmetry (h = 2/20, 2/24, 2/29, 2/38):

    h              particles  steps   L1(u)     L1(P)
    0.1  (2/20)       361      2485   2.007e-3  2.318e-2   symmetric
    0.0833 (2/24)     511      2985   1.286e-3  2.226e-2   symmetric
    0.0690 (2/29)     757      3606   1.033e-3  1.277e-2   symmetric
    0.0526 (2/38)    1285      4739   1.557e-3  1.736e-2   symmetric
    0.07              736      3567   7.322e-3  1.626e-2
    0.05 (shipped)   1449      4992   4.890e-3  8.215e-3
    0.025            5800     10006   2.841e-3  2.637e-3

Neither error converges monotonically at these spacings (L1(u) orders between -3.6 and +2.4 from
one spacing to the next). L1(u) is carried by large-scale, divergence-free surface modes (interior
velocity error a smooth linear-quadratic field, azimuthal numbers 1-4 on the asymmetric lattices,
0 and 6 on the symmetric ones), growing linearly in time from t = 0, that the lattice's jagged
surface forces; a rigidly rotating free surface without surface tension is itself unstable
(Rayleigh-Taylor in the centrifugal field: omega^2 + 2 Omega omega + m Omega^2 = 0, growth
Omega sqrt(m - 1)), and the size of these modes follows how the lattice fits the circle at each
spacing, not h. L1(P) sits in the surface layer. So the asserts are bounds on the measured levels
with stated margins, at the two cheapest symmetric lattices (2/20, 2/24), not an order:

- explicit (shipped): L1(u) < 5e-3, 0.5 % of max |u| = Omega R, 2.5 times the larger of the two
  measured (2.0e-3); every lattice measured stays below 7.4e-3. A rotation that spins down or is
  lost (L1(u) 0.68 at rest), a balance off by a factor (1 % of the centripetal acceleration
  unbalanced gives 6e-3 by t = 0.6 on its own), or the particle form (which loses the disk:
  L1(u) 4.75 at h = 0.1) fail it. L1(P) < 5e-2, 2.2 times the measured 2.3e-2 (a tenth of the
  pressure range 0.525);
- implicit: IMEX (ARK324L2SA, KLU) at CFL 50 with unlimited Beam-Warming slopes (Newton does not
  converge on the limited ones), h = 0.1: at most 1/20 of the steps of explicit SSP_RK3 at CFL
  0.5 on the same spatial scheme (measured 25 against 2481: the CFL ratio is 100, the margin is
  for retried steps), and its L1(u) within 10 % of the explicit run's (measured 1.775e-3 against
  1.774e-3: at CFL 50 the time error is below 1e-3 of the spatial error), KLU used, Newton
  iterations counted.

    test_rotating_disk.py LPM REPO
"""
import json
import os
import subprocess
import sys
import tempfile

lpm, root = sys.argv[1], sys.argv[2]
problem = os.path.join(root, "problems", "rotating_liquid_disk_2d.toml")
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)


def run(out, sets):
    cmd = [lpm, "run", problem, "--output", out, "--set", "output.progress_seconds=0"]
    for s in sets:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ, "OMP_NUM_THREADS": "1"})
    if r.returncode != 0:
        sys.exit(f"{sets}: lpm exited {r.returncode}: {r.stderr[-600:]}")
    return json.load(open(os.path.join(out, "summary.json")))


U_BOUND, P_BOUND = 5e-3, 5e-2
with tempfile.TemporaryDirectory() as tmp:
    for h in (2 / 20, 2 / 24):
        s = run(os.path.join(tmp, f"explicit_{h:.4f}"), [f"particles.spacing={h!r}"])
        eu, ep = s["errors"]["velocity"]["L1"], s["errors"]["pressure"]["L1"]
        print(f"explicit h = {h:.4f}: {s['particles']} particles, {s['steps']} steps, L1(u) {eu:.4e}, L1(P) {ep:.4e}")
        check(s["reference"] == "exact_rotating_disk", f"h = {h:.4f}: reference {s['reference']}")
        check(eu < U_BOUND, f"explicit h = {h:.4f}: L1(u) {eu:.4e} >= {U_BOUND}")
        check(ep < P_BOUND, f"explicit h = {h:.4f}: L1(P) {ep:.4e} >= {P_BOUND}")

    same = ["particles.spacing=0.1", 'time.integrator="arkode"', 'scheme.method="beam_warming"']
    erk = run(os.path.join(tmp, "erk"), same)
    imex = run(os.path.join(tmp, "imex"), same + ['time.stepper="ark_imex"', "time.cfl=50",
                                                  "time.newton_iterations=10"])
    e_erk, e_imex = erk["errors"]["velocity"]["L1"], imex["errors"]["velocity"]["L1"]
    a = imex["arkode"]
    print(f"SSP_RK3 CFL 0.5: {erk['steps']} steps, L1(u) {e_erk:.4e}; IMEX CFL 50: {imex['steps']} steps, "
          f"L1(u) {e_imex:.4e}, Newton {a['newton_iterations']}, KLU {a['klu_factorisation_seconds']:.2f} s")
    check(a["linear_solver"] == "klu" and a["newton_iterations"] > 0, f"IMEX run: {a['linear_solver']}, "
          f"{a['newton_iterations']} Newton iterations")
    check(imex["steps"] * 20 <= erk["steps"], f"IMEX took {imex['steps']} steps against {erk['steps']} explicit")
    check(e_imex <= 1.1 * e_erk, f"IMEX L1(u) {e_imex:.4e} against explicit {e_erk:.4e} (bound 1.1x)")

if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("ok")
