#!/usr/bin/python3
"""Checks of scripts/compare_time_schemes.py and scripts/plot_dt.py (run by CTest).

  check_time_schemes.py units SCRIPTS
  check_time_schemes.py study SCRIPTS SHARED_DIR PER_RUN_DIR
  check_time_schemes.py failing SCRIPTS LPM PROBLEM CONFIGS DIR -- STUDY_ARGS...
  check_time_schemes.py plot_dt SCRIPTS STUDY_DIR

SCRIPTS is the scripts/ folder. SHARED_DIR and PER_RUN_DIR are the outputs of the same tiny study
with --reference auto and --reference per-run. Exits 0 when every check holds, 1 otherwise.
"""

import csv
import json
import math
import pathlib
import struct
import subprocess
import sys
import tempfile

import numpy as np

TINY_CONFIGS = ["native_upwind", "erk_o2_SSP_RK3", "erk_o3_DP_rtol1e-5"]


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def png_size(path):
    """(width, height) of a PNG; AssertionError if path is not one."""
    data = pathlib.Path(path).read_bytes()
    check(data[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG")
    return struct.unpack(">II", data[16:24])


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def number(text):
    return float(text) if text else None


def units(scripts):
    sys.path.insert(0, str(scripts))
    import compare_time_schemes as cts

    rows = [{"error": e, "loop_seconds": c} for e, c in
            [(1e-2, 1.0), (5e-3, 2.0), (6e-3, 3.0), (1e-3, 0.5), (None, 0.1), (2e-4, 4.0), (2e-4, 5.0)]]
    # (1e-3, 0.5) beats the first three; the missing error and the equal-error, dearer run are off.
    check(cts.pareto_front(rows, "loop_seconds") == [3, 5], f"pareto front {cts.pareto_front(rows, 'loop_seconds')}")
    check(cts.cheapest(rows, 5e-3, "loop_seconds") is rows[3], "cheapest at 5e-3")
    check(cts.cheapest(rows, 1e-4, "loop_seconds") is None, "nothing reaches 1e-4")
    check(cts.default_levels([3e-4, 0.04]) == [2e-2, 1e-2, 5e-3, 2e-3, 1e-3, 5e-4],
          f"levels {cts.default_levels([3e-4, 0.04])}")
    check(len(cts.default_levels([1e-9, 1.0])) <= 8, "at most 8 levels")
    # The cell-centre interpolation wraps round a periodic box: midway between the last and first.
    ref = (np.array([0.5, 1.5, 2.5, 3.5]), np.array([1.0, 2.0, 3.0, 5.0]), np.zeros(4), np.zeros(4), True, "grid")
    rho = cts.interpolate(ref, np.array([0.0, 1.0, 3.75, 4.0]))[0]
    check(np.allclose(rho, [3.0, 1.5, 4.0, 3.0]), f"periodic interpolation {rho}")
    rho = cts.interpolate(ref[:4] + (False, "grid"), np.array([0.0, 3.75]))[0]
    check(np.allclose(rho, [1.0, 5.0]), f"clamped interpolation {rho}")
    with tempfile.TemporaryDirectory() as tmp:
        path = pathlib.Path(tmp) / "configs.txt"
        path.write_text("# comment\n\nfixed  time.integrator=arkode time.table=RK4\n")
        configs = cts.read_configs(path)
        check([(c.name, c.sets) for c in configs] == [("fixed", ["time.integrator=arkode", "time.table=RK4"])],
              f"configs {configs}")
        for text in ("a time.rtol\n", "time.rtol=1e-3\n", "a x=1\na y=2\n", "# nothing\n"):
            path.write_text(text)
            try:
                cts.read_configs(path)
                check(False, f"configs {text!r} must be rejected")
            except ValueError:
                pass


def on_front(rows, key, i):
    """Row i is not beaten by another row: none at most as dear and strictly more accurate (or
    as accurate and strictly cheaper)."""
    ci, ei = number(rows[i][key]), number(rows[i]["error"])
    for j, r in enumerate(rows):
        cj, ej = number(r[key]), number(r["error"])
        if j != i and cj is not None and ej is not None and ej > 0 and cj > 0:
            if (cj <= ci and ej < ei) or (cj < ci and ej <= ei):
                return False
    return True


def study(shared_dir, per_run_dir):
    shared = read_rows(shared_dir / "work_precision.csv")
    per_run = read_rows(per_run_dir / "work_precision.csv")
    check([r["config"] for r in shared] == TINY_CONFIGS, f"configs {[r['config'] for r in shared]}")
    for r in shared:
        check(r["status"] == "ok", f"{r['config']}: {r['status']}")
        check(0 < number(r["error"]) < 0.05, f"{r['config']}: error {r['error']}")  # pulse amplitude is 2
        check(r["reference"].endswith("(shared)"), f"{r['config']}: reference {r['reference']}")
        check(number(r["loop_seconds"]) < number(r["wall_seconds"]), f"{r['config']}: loop not within wall")
    for s, p in zip(shared, per_run):
        # Same samples, same weights, same interpolation: only summation order differs.
        check(math.isclose(number(s["error"]), number(p["error"]), rel_tol=1e-10),
              f"{s['config']}: shared-reference error {s['error']} != lpm's {p['error']}")
        check(not p["reference"].endswith("(shared)"), "per-run reference expected")
    by_name = {r["config"]: r for r in shared}
    ssp = by_name["erk_o2_SSP_RK3"]
    # SSP_RK3 has three stages and no FSAL; ARKODE 6.x evaluates the RHS once more at the start.
    sundials = json.loads((shared_dir / "runs" / "erk_o2_SSP_RK3" / "summary.json").read_text())["arkode"]["sundials_version"]
    start = 1 if int(sundials.split(".")[0]) < 7 else 0
    check(int(ssp["rhs_evaluations"]) == 3 * int(ssp["steps"]) + start,
          f"SSP_RK3 rhs {ssp['rhs_evaluations']} (SUNDIALS {sundials})")
    check((ssp["table"], ssp["mode"], ssp["spatial_order"]) == ("SSP_RK3", "cfl_fixed", "2"), "SSP_RK3 columns")
    dp = by_name["erk_o3_DP_rtol1e-5"]
    check(dp["mode"] == "adaptive" and dp["table"] == "DORMAND_PRINCE_7_4_5", "DP columns")
    for key, column in (("loop_seconds", "pareto_time"), ("rhs_evaluations", "pareto_rhs")):
        for i, r in enumerate(shared):
            check((r[column] == "True") == on_front(shared, key, i), f"{r['config']}: {column} = {r[column]}")
    width, height = png_size(shared_dir / "work_precision.png")
    check(width > height > 200, f"two-panel plot expected, got {width}x{height}")


def failing(scripts, lpm, problem, configs, out_dir, study_args):
    command = [sys.executable, str(scripts / "compare_time_schemes.py"), str(problem), "--configs", str(configs),
               "--output-dir", str(out_dir), "--lpm", str(lpm)] + study_args
    result = subprocess.run(command, capture_output=True, text=True)
    check("Traceback" not in result.stderr, f"the script crashed:\n{result.stderr}")
    check(result.returncode == 1, f"exit code {result.returncode}, expected 1\n{result.stderr}")
    rows = read_rows(out_dir / "work_precision.csv")
    check([r["config"] for r in rows] == ["erk_o2_SSP_RK2", "erk_unknown_table"], "failing study rows")
    check(rows[0]["status"] == "ok", f"good row: {rows[0]['status']}")
    check(rows[1]["status"].startswith("failed (exit 2") and "NO_SUCH_TABLE" in rows[1]["status"],
          f"bad row: {rows[1]['status']}")
    check("erk_unknown_table" in result.stdout and "failed" in result.stdout, "failed row missing from the table")
    png_size(out_dir / "work_precision.png")


def plot_dt(scripts, study_dir):
    runs = study_dir / "runs"
    png = study_dir / "dt.png"
    png.unlink(missing_ok=True)
    script = [sys.executable, str(scripts / "plot_dt.py")]
    result = subprocess.run(script + [str(runs / "erk_o3_DP_rtol1e-5"), str(runs / "erk_o2_SSP_RK3"), "-o", str(png)],
                            capture_output=True, text=True)
    check(result.returncode == 0, f"plot_dt exit {result.returncode}: {result.stderr}")
    png_size(png)
    # A native run has no dt_history.csv: skipped, reported, exit 1, the others still drawn.
    partial = study_dir / "dt_partial.png"
    partial.unlink(missing_ok=True)
    result = subprocess.run(script + [str(runs / "erk_o3_DP_rtol1e-5"), str(runs / "native_upwind"), "-o", str(partial)],
                            capture_output=True, text=True)
    check(result.returncode == 1 and "native_upwind" in result.stderr and "Traceback" not in result.stderr,
          f"plot_dt with a native run: exit {result.returncode}: {result.stderr}")
    png_size(partial)


def main(argv):
    mode, scripts = argv[1], pathlib.Path(argv[2])
    if mode == "units":
        units(scripts)
    elif mode == "study":
        study(pathlib.Path(argv[3]), pathlib.Path(argv[4]))
    elif mode == "failing":
        separator = argv.index("--")
        lpm, problem, configs, out_dir = argv[3:separator]
        failing(scripts, lpm, problem, configs, pathlib.Path(out_dir), argv[separator + 1:])
    elif mode == "plot_dt":
        plot_dt(scripts, pathlib.Path(argv[3]))
    else:
        print(__doc__, file=sys.stderr)
        return 2
    print(f"check_time_schemes {mode}: ok")
    return 0


if __name__ == "__main__":
    try:
        sys.exit(main(sys.argv))
    except AssertionError as error:
        print(f"check_time_schemes: FAILED: {error}", file=sys.stderr)
        sys.exit(1)
