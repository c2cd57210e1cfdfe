#!/usr/bin/python3
"""Checks of scripts/work_precision.py (run by CTest).

  check_work_precision.py units SCRIPTS
  check_work_precision.py study SCRIPTS LPM PROBLEM CONFIGS DIR -- STUDY_ARGS...
  check_work_precision.py radial SCRIPTS LPM PROBLEM PROBLEM_1D DIR -- STUDY_ARGS...

SCRIPTS is the scripts/ folder. study runs the ladder of STUDY_ARGS with CONFIGS (tests/scripts/
wp_configs.txt: two configurations that run and one that lpm rejects) and checks its output;
radial runs the disk against its 1D radial reference. Exits 0 when every check holds, 1 otherwise.
"""

import csv
import math
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent.parent / "timeschemes"))
from check_time_schemes import check, number, png_size  # noqa: E402

RUNNING = ["native_upwind", "erk_o2_SSP_RK3"]
SKIPPED = ["erk_unknown_table"]


def units(scripts):
    sys.path.insert(0, str(scripts))
    import compare_time_schemes as cts
    import work_precision as wp

    check(wp.three_levels([3e-4, 0.04]) == [2e-2, 2e-3, 5e-4], f"levels {wp.three_levels([3e-4, 0.04])}")
    # A narrow range (one 1-2-5 level in it): the ends and their geometric mean, rounded up to two digits.
    check(wp.three_levels([1e-3, 1.6e-3]) == [1.6e-3, 1.3e-3, 1e-3], f"narrow {wp.three_levels([1e-3, 1.6e-3])}")
    check(wp.three_levels([10.464, 64.815, 25.0]) == [65.0, 27.0, 11.0], f"disk {wp.three_levels([10.464, 64.815])}")
    check([wp.round_up(v) for v in (1.0e-3, 1.0382e-6, 0.0201)] == [1e-3, 1.1e-6, 0.021], "round_up")
    check(wp.three_levels([2e-3, 2e-3]) == [2e-3], f"one error {wp.three_levels([2e-3, 2e-3])}")
    check(wp.three_levels([None]) == [], "no levels without errors")
    texts = [cts.level_text(v) for v in (5 * 10.0**-6, 1.4e-3, 20.0)]
    check(texts == ["5e-06", "1.4e-03", "2e+01"], f"level texts {texts}")

    # Both fronts of a hand-made set: by loop seconds, (1e-3, 0.5 s) beats the first three rows;
    # by RHS evaluations the 300-evaluation row is dominated, the 40-evaluation row leads.
    rows = [{"error": e, "loop_seconds": c, "rhs_evaluations": n, "pareto_time": False, "pareto_rhs": False}
            for e, c, n in [(1e-2, 1.0, 100), (5e-3, 2.0, 300), (6e-3, 3.0, 40), (1e-3, 0.5, 200),
                            (None, 0.1, 10), (2e-4, 4.0, 250)]]
    cts.mark_pareto(rows)
    check([i for i, r in enumerate(rows) if r["pareto_time"]] == [3, 5], "pareto by time")
    check([i for i, r in enumerate(rows) if r["pareto_rhs"]] == [2, 3, 5], "pareto by rhs")

    # The radial profile P = 10 r, u_r = r, rho = 1 + r on [0, 2], clamped beyond r = 2.
    profile = (np.array([0.0, 1.0, 2.0]), np.array([1.0, 2.0, 3.0]), np.array([0.0, 1.0, 2.0]),
               np.array([0.0, 10.0, 20.0]))
    center = np.array([1.0, -1.0])
    offsets = np.array([[0.5, 0.0], [0.0, 1.5], [-1.2, -1.6], [3.0, 4.0]])
    r = np.linalg.norm(offsets, axis=1)
    rc = np.minimum(r, 2.0)
    u = offsets / r[:, None] * rc[:, None]
    V, m = 1.0 / (1.0 + rc), np.array([1.0, 2.0, 3.0, 4.0])
    errors = wp.radial_norms(offsets + center, u, V, m, 10.0 * rc, profile, center)
    check(all(errors[f][n] < 1e-12 for f in errors for n in errors[f]), f"exact profile: {errors}")
    P, u = 10.0 * rc, u.copy()
    P[1] += 1.0
    u[2] += 2.0 * np.array([1.6, -1.2]) / 2.0  # tangential, |du| = 2
    errors = wp.radial_norms(offsets + center, u, V, m, P, profile, center)
    w = m * V / np.sum(m * V)
    check(math.isclose(errors["pressure"]["L1"], w[1]) and math.isclose(errors["pressure"]["Linf"], 1.0),
          f"pressure offset on one particle: {errors['pressure']}")
    check(math.isclose(errors["velocity"]["L1"], 2.0 * w[2]) and errors["density"]["Linf"] < 1e-12,
          f"tangential velocity on one particle: {errors['velocity']}, {errors['density']}")

    with tempfile.TemporaryDirectory() as tmp:  # an empty list is not a ladder
        result = subprocess.run([sys.executable, str(scripts / "work_precision.py"), "x.toml", "--particles", ",",
                                 "--output-dir", tmp], capture_output=True, text=True)
        check(result.returncode == 2 and "Traceback" not in result.stderr, f"--particles ',': {result.returncode}")


def run_study(scripts, command):
    result = subprocess.run([sys.executable, str(scripts / "work_precision.py")] + command, capture_output=True,
                            text=True)
    check("Traceback" not in result.stderr, f"the script crashed:\n{result.stderr}")
    check(result.returncode == 0, f"exit code {result.returncode}\n{result.stdout}\n{result.stderr}")
    return result.stdout


def read_csv(out_dir, scripts):
    sys.path.insert(0, str(scripts))
    import work_precision as wp

    with open(out_dir / "work_precision.csv", newline="") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    check(tuple(reader.fieldnames) == wp.CSV_COLUMNS, f"columns {reader.fieldnames}")
    width, height = png_size(out_dir / "work_precision.png")
    check(width > height > 200, f"work_precision.png is {width}x{height}")
    return rows


def check_ladders(rows, configs):
    """Every run of configs ok with a finite error that falls with resolution; the Pareto front
    non-empty, exactly the rows no other beats, and monotone."""
    for config in configs:
        ladder = sorted((int(r["resolution"]), r) for r in rows if r["config"] == config)
        check(len(ladder) >= 2, f"{config}: {len(ladder)} resolutions")
        for n, r in ladder:
            check(r["status"] == "ok", f"{config} N={n}: {r['status']}")
            check(math.isfinite(number(r["error"])) and number(r["error"]) > 0, f"{config} N={n}: error {r['error']}")
            check(0 < number(r["loop_seconds"]) <= number(r["wall_seconds"]), f"{config} N={n}: loop within wall")
            check(int(r["particles"]) > 0 and int(r["steps"]) > 0, f"{config} N={n}: particles and steps")
        errors = [number(r["error"]) for _, r in ladder]
        check(all(b < a for a, b in zip(errors, errors[1:])), f"{config}: errors {errors} do not fall with N")
    costed = [(number(r["loop_seconds"]), number(r["error"]), r["pareto_time"] == "True") for r in rows if r["error"]]
    for c, e, on_front in costed:
        beaten = any((c2 <= c and e2 < e) or (c2 < c and e2 <= e) for c2, e2, _ in costed)
        check(on_front == (not beaten), f"row at {c} s, error {e}: pareto_time {on_front}, beaten {beaten}")
    front = sorted((c, e) for c, e, on_front in costed if on_front)
    check(front, "empty Pareto front")
    check(all(e1 < e0 and c1 > c0 for (c0, e0), (c1, e1) in zip(front, front[1:])), f"front not monotone: {front}")


def check_cheapest(stdout):
    notes = [line for line in stdout.splitlines() if line.startswith("- error <= ")]
    check(len(notes) == 3 and "Cheapest configuration" in stdout, f"three cheapest lines expected:\n{stdout}")
    check(all(" at N = " in line for line in notes), f"cheapest lines name no configuration:\n{notes}")


def study(scripts, lpm, problem, configs, out_dir, study_args):
    stdout = run_study(scripts, [str(problem), "--configs", str(configs), "--output-dir", str(out_dir),
                                 "--lpm", str(lpm)] + study_args)
    rows = read_csv(out_dir, scripts)
    check([r["config"] for r in rows] == (RUNNING + SKIPPED) * 2, f"rows {[r['config'] for r in rows]}")
    check(all(r["reference"].endswith("(shared)") for r in rows if r["config"] in RUNNING), "shared reference")
    for r in rows:
        if r["config"] in SKIPPED:
            check(r["status"].startswith("skipped (lpm check:") and "NO_SUCH_TABLE" in r["status"] and not r["error"],
                  f"skipped row: {r['status']}")
            check(r["pareto_time"] == "False", "a skipped row on the front")
    check(f"{SKIPPED[0]}: skipped" in stdout, "the skipped configuration is not reported")
    check("| N | config | particles |" in stdout, "no Markdown table")
    check_ladders(rows, RUNNING)
    check_cheapest(stdout)


def radial(scripts, lpm, problem, problem_1d, out_dir, study_args):
    stdout = run_study(scripts, [str(problem), "--radial-reference", str(problem_1d), "--output-dir", str(out_dir),
                                 "--lpm", str(lpm)] + study_args)
    rows = [r for r in read_csv(out_dir, scripts) if not r["status"].startswith("skipped")]
    check(rows and all(r["reference"].startswith("radial_") for r in rows), "radial reference rows")
    check((out_dir / "radial_reference" / "summary.json").is_file(), "no radial reference run")
    check_ladders(rows, sorted({r["config"] for r in rows}))
    check_cheapest(stdout)


def main(argv):
    mode, scripts = argv[1], pathlib.Path(argv[2])
    if mode == "units":
        units(scripts)
    elif mode in ("study", "radial"):
        separator = argv.index("--")
        lpm, problem, other, out_dir = argv[3:separator]
        (study if mode == "study" else radial)(scripts, lpm, problem, other, pathlib.Path(out_dir),
                                               argv[separator + 1:])
    else:
        print(__doc__, file=sys.stderr)
        return 2
    print(f"check_work_precision {mode}: ok")
    return 0


if __name__ == "__main__":
    try:
        code = main(sys.argv)
    except AssertionError as error:
        print(f"check_work_precision: FAILED: {error}", file=sys.stderr)
        code = 1
    sys.exit(code)
