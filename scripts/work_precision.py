#!/usr/bin/python3
"""Work-precision study: a resolution ladder x integrator configurations, error against loop time.

  work_precision.py PROBLEM.toml --particles N1,N2,... [--configs FILE|default] [--time T]
                    [--set key=value ...] [--output-dir DIR] [--lpm PATH] [--field pressure]
                    [--norm L1] [--levels E1,E2,E3] [--reference auto|per-run]
                    [--radial-reference PROBLEM_1D.toml [--radial-particles N]]

Every row is one (resolution, configuration): `lpm run PROBLEM --set ... --output
DIR/runs/N<N>/<NAME>/` with the --set values of the command line first, then particles.spacing =
L/N (L the domain length along x, N the particles along x), then the configuration's. --time T
sets time.end_time and the final output time to T. Configurations are those of
compare_time_schemes.py (one `NAME KEY=VALUE ...` a line in --configs FILE); --configs default is
native upwind, native beam_warming_limited, ARKODE SSP_RK3 with spatial order 2 limited, and ARKODE
SSP_RK3 with spatial order 3 (unlimited).

Each configuration is first checked with `lpm check`; one that lpm rejects (e.g. order 3 in the
2D/3D conservative form) is skipped: its rows have status "skipped (...)" with lpm's reason and no
error, listed before the table. ARKODE configurations integrate the problem's own form
(scheme.form: the particle form or the conservative one), as `--set time.integrator=arkode` does.

Errors: FIELD NORM of the final state. --reference auto (default) uses compare_time_schemes'
shared 1D grid reference when the problem's reference is a grid, else each run's own (exact
solutions). --radial-reference PROBLEM_1D.toml is for 2D/3D problems without a built-in reference
(the liquid disk): lpm runs PROBLEM_1D (a 1D cylindrical or spherical problem) once to the same end
time with --radial-particles particles (default 1600, spacing 0.000625 for the unit radius as in
tests/boundary/test_free_surface_problems.cpp), and every run's final snapshot is compared with
its profile, linearly interpolated (clamped) at each particle's distance r from the centre
(output.surface_center, else the first fluid's geometry centre, else the origin): pressure and
density at r, velocity as the vector u - u_r(r) r/|r|; norms weighted by particle volume m V.

Cost is the loop time (summary.json's timings without output and reference_and_errors); wall
seconds, steps, RHS evaluations and the particle count are recorded too. Prints a Markdown table
and the cheapest configuration (and resolution) reaching each of three error levels (--levels;
default the largest, middle and smallest of the 1-2-5 levels across the Pareto front's errors, or
its largest, middle and smallest error when fewer than three such levels fall in its range); writes DIR/work_precision.csv and
DIR/work_precision.png (error against loop seconds, log-log, one series per configuration joined
across resolutions, the Pareto front drawn and named). Default DIR: output/work_precision/<name>.
A failed run is a row, not a crash; the exit code is then 1. Bad arguments, an unusable lpm or a
failed radial reference run exit with 2.
"""

import argparse
import math
import pathlib
import subprocess
import sys

import numpy as np

import compare_time_schemes as cts
from convergence import comma_list, fmt, positive_int, read_problem_length, time_overrides
from lpm_snapshot import read_snapshot

CSV_COLUMNS = ("resolution", "spacing", "config", "family", "particles", "status", "field", "norm", "error",
               "loop_seconds", "wall_seconds", "steps", "rhs_evaluations", "rejected_steps", "integrator", "stepper",
               "table", "mode", "spatial_order", "pareto_time", "pareto_rhs", "reference", "note", "run_dir", "sets")
# (key named in lpm check's message, override that may make the configuration valid)
DEFAULT_RADIAL_PARTICLES = 1600
MESSAGE_CHARS = 160  # of lpm check's message in a skipped row (the lists of valid values are long)


def default_configs():
    arkode = ["time.integrator=arkode", "scheme.method=upwind", "time.stepper=erk", "time.table=SSP_RK3"]
    return [
        cts.Config("native_upwind", ["time.integrator=native", "scheme.method=upwind"]),
        cts.Config("native_bwl", ["time.integrator=native", "scheme.method=beam_warming_limited"]),
        cts.Config("erk_o2_limited_SSP_RK3", arkode + ["scheme.order=2", "scheme.limited=true"]),
        cts.Config("erk_o3_SSP_RK3", arkode + ["scheme.order=3"]),
    ]


def three_levels(errors):
    """Three error levels across errors (the Pareto front's): the largest, middle and smallest of
    compare_time_schemes' 1-2-5 levels when there are at least three, else the largest error, the
    geometric mean of the largest and smallest, and the smallest, each rounded up to two
    significant digits (so that the run giving it reaches it). Fewer only when all errors are
    equal (one level) or there are none."""
    levels = cts.default_levels(errors)
    if len(levels) >= 3:
        return [levels[0], levels[len(levels) // 2], levels[-1]]
    errors = [e for e in errors if e is not None and e > 0]
    if not errors:
        return []
    lo, hi = min(errors), max(errors)
    return sorted({round_up(v) for v in (hi, math.sqrt(hi * lo), lo)}, reverse=True)


def round_up(value):
    """value > 0 rounded up to two significant digits."""
    unit = 10.0 ** (math.floor(math.log10(value)) - 1)
    return float(f"{math.ceil(value / unit - 1e-9) * unit:.2g}")


# --- Configurations that lpm accepts for the problem -----------------------------------------


def lpm_check(lpm, problem, sets):
    """(exit code, error message) of `lpm check PROBLEM --set ...`; raises RuntimeError if lpm
    cannot start or dies."""
    command = [str(lpm), "check", str(problem)]
    for item in sets:
        command += ["--set", item]
    try:
        result = subprocess.run(command, capture_output=True, text=True)
    except OSError as error:
        raise RuntimeError(f"cannot run {lpm}: {error}") from None
    if result.returncode not in (0, 2):
        raise RuntimeError(f"`{' '.join(command)}` exited with {result.returncode}: {result.stderr.strip()}")
    lines = [line for line in (result.stderr + result.stdout).splitlines() if "error" in line]
    message = lines[0].replace("lpm: error: ", "").strip() if lines else ""
    return result.returncode, message if len(message) <= MESSAGE_CHARS else message[:MESSAGE_CHARS] + " ..."


def checked_configs(lpm, problem, sets, configs):
    """[(name, config or None, note or None)]: each configuration lpm accepts, or None with the
    reason lpm gives for refusing it (it is then skipped)."""
    out = []
    for config in configs:
        code, message = lpm_check(lpm, problem, sets + config.sets)
        if code == 0:
            out.append((config.name, config, None))
            continue
        out.append((config.name, None, f"skipped (lpm check: {message})"))
    return out


# --- The radial 1D reference ---------------------------------------------------------------


def snapshot_at(path, end_time):
    """The snapshot at path; ValueError unless it is at end_time."""
    snap = read_snapshot(path)
    if not math.isclose(snap.time, end_time, rel_tol=1e-12):
        raise ValueError(f"{path} is at t = {snap.time}, not {end_time}")
    return snap


def radial_profile(path, end_time):
    """(r, density, radial velocity, pressure) of a 1D radial snapshot, sorted by r."""
    snap = snapshot_at(path, end_time)
    r = snap["position"][:, 0]
    order = np.argsort(r)
    return (r[order], 1.0 / snap["specific_volume"][order], snap["velocity"][order, 0], snap["pressure"][order])


def radial_norms(x, u, V, m, P, profile, center):
    """errors{field}{norm} of particles (positions x and velocities u, N x D; V, m, P) against the
    radial profile at their distance from center, weights m V."""
    d = x - np.asarray(center, dtype=float)
    r = np.linalg.norm(d, axis=1)
    direction = d / np.where(r > 0, r, 1.0)[:, None]
    rho_ex, ur_ex, P_ex = (np.interp(r, profile[0], f) for f in profile[1:])
    du = np.linalg.norm(u - ur_ex[:, None] * direction, axis=1)
    w = m * V
    return {"pressure": cts.weighted_norms(P, P_ex, w), "density": cts.weighted_norms(1.0 / V, rho_ex, w),
            "velocity": cts.weighted_norms(du, np.zeros_like(du), w)}


def radial_errors(path, profile, center, end_time):
    snap = snapshot_at(path, end_time)
    dim = snap.dimension
    return radial_norms(snap.coordinates, snap["velocity"][:, :dim], snap["specific_volume"], snap["mass"],
                        snap["pressure"], profile, center[:dim])


def radial_center(problem, sets):
    center = cts.set_value(problem, sets, "output.surface_center")
    if center is None:
        center = (problem.get("fluid") or [{}])[0].get("geometry", {}).get("center")
    if isinstance(center, str):
        center = [float(v) for v in center.strip("[] ").split(",")]
    return [float(v) for v in (center if isinstance(center, list) else [])] + [0.0] * 3


def radial_evaluator(args, end_time, center):
    """run_config's evaluate against one fine run of args.radial_reference, or None after saying
    why on stderr."""
    read = read_problem_length(args.radial_reference, "work_precision")
    if read is None:
        return None
    problem_1d, length = read
    sets = [f"particles.spacing={length / args.radial_particles!r}"] + time_overrides(problem_1d, end_time)
    run_dir = args.output_dir / "radial_reference"
    print(f"radial reference: {args.radial_reference} N={args.radial_particles} -> {run_dir}", file=sys.stderr,
          flush=True)
    code, summary, last_line = cts.run_lpm_retrying(args.lpm, args.radial_reference, sets, run_dir)
    if code != 0 or summary is None or summary.get("status") != "ok":
        print(f"work_precision: the radial reference run failed (exit {code}: {last_line})", file=sys.stderr)
        return None
    try:
        profile = radial_profile(cts.final_snapshot(run_dir), end_time)
    except (OSError, KeyError, ValueError) as error:
        print(f"work_precision: no radial reference profile: {error}", file=sys.stderr)
        return None
    name = f"radial_{problem_1d.get('problem', {}).get('name', args.radial_reference.stem)}_N{args.radial_particles}"
    return lambda d: (radial_errors(cts.final_snapshot(d), profile, center, end_time), name)


# --- Study ----------------------------------------------------------------------------------


def study(args, checked, common_sets, length, evaluate):
    rows = []
    for n in args.particles:
        spacing = length / n
        for name, config, note in checked:
            if config is None:
                row = dict.fromkeys(CSV_COLUMNS)
                row.update(config=name, family=name, status=note, field=args.field, norm=args.norm,
                           pareto_time=False, pareto_rhs=False)
            else:
                run_dir = args.output_dir / "runs" / f"N{n}" / cts.run_dir_name(name)
                row = cts.run_config(args, config, common_sets + [f"particles.spacing={spacing!r}"], run_dir, evaluate)
            row.update(resolution=n, spacing=spacing, note=note or "", label=f"{row['config']} N={n}")
            rows.append(row)
    cts.mark_pareto(rows)
    return rows


def markdown_table(rows, field, norm):
    return cts.markdown_table(rows, [
        ("N", "---:", lambda r: str(r["resolution"])),
        ("config", "---", cts.config_cell),
        ("particles", "---:", lambda r: fmt(r["particles"], "d")),
        (f"{field} {norm} error", "---:", lambda r: fmt(r["error"], ".4e")),
        ("loop s", "---:", lambda r: fmt(r["loop_seconds"], ".4g")),
        ("wall s", "---:", lambda r: fmt(r["wall_seconds"], ".4g")),
        ("steps", "---:", lambda r: fmt(r["steps"], "d")),
        ("status", "---", cts.status_cell)])


def closing_note(rows, levels, field, norm):
    lines = [f"Cheapest configuration (by loop seconds) reaching each {field} {norm} error level:"]
    for level in levels:
        r = cts.cheapest(rows, level, "loop_seconds")
        lines.append(f"- error <= {cts.level_text(level)}: " + ("none reaches it" if r is None else
                     f"{r['config']} at N = {r['resolution']} ({fmt(r['particles'], 'd')} particles): error "
                     f"{r['error']:.3e}, {r['loop_seconds']:.4g} loop s, {fmt(r['wall_seconds'], '.4g')} wall s"))
    return "\n".join(lines)


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("problem", type=pathlib.Path, help="problem file (TOML)")
    parser.add_argument("--particles", type=lambda t: comma_list(t, positive_int), required=True,
                        help="comma-separated particle counts along x (the resolution ladder)")
    cts.add_study_arguments(parser, "default: output/work_precision/<problem name>",
                            "override passed to every run before the resolution and configuration (repeatable)")
    parser.add_argument("--radial-reference", type=pathlib.Path, metavar="PROBLEM_1D.toml",
                        help="compare with one fine run of this 1D radial problem (for problems without a reference)")
    parser.add_argument("--radial-particles", type=positive_int, default=DEFAULT_RADIAL_PARTICLES,
                        help=f"particles of the radial reference run (default {DEFAULT_RADIAL_PARTICLES})")
    return cts.parse_study_arguments(parser, argv)


def main(argv=None):
    args = parse_args(argv)
    prepared = cts.prepare_study(args, "work_precision", "work_precision")
    if prepared is None:
        return 2
    problem, length, name, end_time = prepared
    common_sets = list(args.set or []) + (time_overrides(problem, args.time) if args.time is not None else [])
    try:
        configs = default_configs() if args.configs == "default" else cts.read_configs(args.configs)
        check_sets = common_sets + [f"particles.spacing={length / args.particles[0]!r}"]
        checked = checked_configs(args.lpm, args.problem, check_sets, configs)
    except (OSError, ValueError, RuntimeError) as error:
        print(f"work_precision: {error}", file=sys.stderr)
        return 2
    for config_name, _, note in checked:
        if note:
            print(f"{config_name}: {note}")

    if args.radial_reference is not None:
        evaluate = radial_evaluator(args, end_time, radial_center(problem, common_sets))
        if evaluate is None:
            return 2
    elif args.reference == "auto":
        evaluate = cts.shared_evaluator(cts.shared_reference(args, problem, common_sets, end_time), end_time)
    else:
        evaluate = None

    rows = study(args, checked, common_sets, length, evaluate)
    print(markdown_table(rows, args.field, args.norm))
    print("\n(* on the Pareto front of error against loop seconds)\n")
    front = [rows[i]["error"] for i in cts.pareto_front(rows, "loop_seconds")]
    levels = args.levels if args.levels is not None else three_levels(front)
    print(cts.cheapest_table(rows, levels))
    print()
    print(closing_note(rows, levels, args.field, args.norm))
    title = f"{name}: {args.field} {args.norm} error, t = {end_time:g}, N = {','.join(map(str, args.particles))}"
    return cts.write_outputs(rows, args, CSV_COLUMNS, title, "work_precision", costs=(("time", "loop seconds"),),
                             join=True)


if __name__ == "__main__":
    sys.exit(main())
