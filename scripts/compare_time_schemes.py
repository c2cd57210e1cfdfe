#!/usr/bin/python3
"""Work-precision study: run one lpm problem with several time integrators, compare error and cost.

  compare_time_schemes.py PROBLEM.toml [--particles N] [--time T] [--set key=value ...]
                          [--configs FILE|default] [--output-dir DIR] [--lpm PATH]
                          [--field pressure] [--norm L1] [--levels E1,E2,...]
                          [--reference auto|per-run]

Every configuration is one `lpm run PROBLEM --set ... --output DIR/runs/NAME/`, with the --set
values of the command line first and the configuration's after them. --particles N sets
particles.spacing = L/N (L the domain length along x); --time T sets time.end_time and the output
time to T. The error is FIELD NORM of the final state against the problem's reference.

--configs default runs: native upwind and native beam_warming_limited; ARKODE on the problem's
form (scheme.method = upwind) with every explicit table `lpm info` lists at the problem's fixed
CFL (time.cfl), spatial order 2 (limited in the conservative form) and 3; and adaptive ARKODE runs (DORMAND_PRINCE_7_4_5 and BOGACKI_SHAMPINE_4_2_3, order 3,
rtol 1e-3 .. 1e-7, steps capped by the CFL bound). --configs FILE reads one configuration a line:
a name, then KEY=VALUE overrides, e.g.
    erk_ssp3_o3  time.integrator=arkode scheme.method=upwind scheme.order=3 time.table=SSP_RK3
(blank lines and lines starting with # are skipped).

Cost is the loop time: summary.json's timings without "output" and "reference_and_errors" (the
step loop, neighbour lists and RHS), so that neither snapshot writing nor the reference solution
counts. --reference auto (the default) computes a 1D fine-grid reference once with `lpm reference`
(sampled at the grid's cell centres, where the grid solution is exact) and runs every
configuration with reference.kind = none; the norms are then computed here from the final
snapshot with the same weights (particle volume m V) and the same linear interpolation as lpm's
own (see src/app/Run.cpp, error_json). Other references (exact solutions, 2D/3D grids) are left to
each run (--reference per-run forces that).

Prints a Markdown table and, for a few error levels (--levels, default 1-2-5 steps across the
errors measured), the cheapest configuration reaching each, by loop time and by RHS evaluations.
Writes DIR/work_precision.csv and DIR/work_precision.png (error against loop seconds and against
RHS evaluations, log-log, the Pareto front of each panel drawn as a step line and named).
A failed run (non-zero exit, no summary, no error) is a row, not a crash; the exit code is then 1.
Bad arguments or an unusable lpm exit with 2.
"""

import argparse
import math
import pathlib
import re
import subprocess
import sys
import time

import h5py
import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from convergence import (FIELDS, NORMS, fmt, positive_int, read_problem_length,  # noqa: E402
                         run_error, run_lpm, time_overrides, write_csv)

REPO = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_LPM = REPO / "build" / "src" / "app" / "lpm"
ADAPTIVE_TABLES = ("DORMAND_PRINCE_7_4_5", "BOGACKI_SHAMPINE_4_2_3")
ADAPTIVE_RTOLS = (1e-3, 1e-4, 1e-5, 1e-6, 1e-7)
RETRY_SECONDS = 10
CSV_COLUMNS = ("config", "family", "status", "field", "norm", "error", "loop_seconds", "wall_seconds",
               "steps", "rhs_evaluations", "rejected_steps", "integrator", "stepper", "table", "mode",
               "spatial_order", "pareto_time", "pareto_rhs", "reference", "run_dir", "sets")


class Config:
    """One integrator configuration: a name, a family (one plot series) and its --set values."""

    def __init__(self, name, sets, family=None):
        self.name, self.sets = name, list(sets)
        self.family = family or name

    def __repr__(self):
        return f"Config({self.name!r}, {self.sets!r}, {self.family!r})"


def arkode_tables(lpm):
    """The ARKODE tables of `lpm info` ("arkode tables:" line); raises RuntimeError."""
    try:
        result = subprocess.run([str(lpm), "info"], capture_output=True, text=True)
    except OSError as error:
        raise RuntimeError(f"cannot run {lpm}: {error}") from None
    for line in result.stdout.splitlines():
        if line.strip().startswith("arkode tables:"):
            return [t.strip() for t in line.split(":", 1)[1].split(",") if t.strip()]
    raise RuntimeError(f"`{lpm} info` (exit {result.returncode}) lists no \"arkode tables:\"")


def default_configs(tables, form="particle"):
    """The default study of a problem in `form` (scheme.form): the particle form's ARKODE runs use
    unlimited WLS derivatives of orders 2 and 3; the conservative form's use the limited order-2
    reconstruction and the WENO order-3 one (unlimited order 2 oscillates at shocks)."""
    arkode = ["time.integrator=arkode", "scheme.method=upwind", "time.stepper=erk"]
    configs = [Config(f"native_{m}", ["time.integrator=native", f"scheme.method={m}"], f"native {m}")
               for m in ("upwind", "beam_warming_limited")]
    for order in (2, 3):
        limit = ["scheme.limited=true"] if form == "conservative" and order == 2 else []
        configs += [Config(f"erk_o{order}_{t}", arkode + [f"scheme.order={order}", f"time.table={t}"] + limit,
                           f"ARKODE fixed CFL, order {order}{' limited' if limit else ''}") for t in tables]
    for table in ADAPTIVE_TABLES:
        if table in tables:
            configs += [Config(f"erk_o3_{table}_rtol{rtol:.0e}",
                               arkode + ["scheme.order=3", f"time.table={table}", f"time.rtol={rtol!r}"],
                               f"ARKODE adaptive {table}, order 3") for rtol in ADAPTIVE_RTOLS]
    return configs


def read_configs(path):
    """Configurations of a file (see the usage); raises OSError or ValueError."""
    configs = []
    for number, line in enumerate(pathlib.Path(path).read_text().splitlines(), 1):
        words = line.split()
        if not words or words[0].startswith("#"):
            continue
        if "=" in words[0] or any("=" not in w for w in words[1:]):
            raise ValueError(f"{path}:{number}: expected NAME KEY=VALUE ..., got {line.strip()!r}")
        configs.append(Config(words[0], words[1:]))
    names = [c.name for c in configs]
    if not configs or len(set(names)) != len(names):
        raise ValueError(f"{path}: no configurations, or a name used twice")
    return configs


def loop_seconds(summary):
    """Seconds in the step loop: all timings but output and the reference (None if not reported)."""
    timings = summary.get("timings")
    if not timings:
        return None
    return sum(v for k, v in timings.items() if k not in ("output", "reference_and_errors"))


# --- The shared 1D grid reference -----------------------------------------------------------


def set_value(problem, sets, key):
    """The value of section.key after the --set overrides (as text for overrides), or None."""
    value = problem
    for part in key.split("."):
        value = value.get(part) if isinstance(value, dict) else None
    for item in sets:
        k, _, v = item.partition("=")
        if k.strip() == key:
            value = v.strip().strip('"')
    return value


def shared_reference(args, problem, sets, end_time):
    """(x, density, velocity, pressure, periodic, name) of a grid reference sampled at its cell
    centres, or None when the problem is not 1D or its reference is not a grid (exact solutions are
    then evaluated by each run)."""
    if int(problem.get("problem", {}).get("dimension", 0)) != 1:
        return None
    if set_value(problem, sets, "reference.kind") not in ("grid", "auto", None):
        return None
    cells = int(set_value(problem, sets, "reference.grid_cells") or 16384)
    path = args.output_dir / "reference.csv"
    command = [str(args.lpm), "reference", str(args.problem), "--time", repr(end_time), "--points", str(cells),
               "--output", str(path)]
    for item in sets:
        command += ["--set", item]
    print(f"reference: {' '.join(command)}", file=sys.stderr, flush=True)
    try:
        result = subprocess.run(command, capture_output=True, text=True)
        failure = result.stderr.strip() if result.returncode != 0 else None
    except OSError as error:
        failure = str(error)
    if failure is not None:
        print(f"compare_time_schemes: no shared reference ({failure}); each run computes its own", file=sys.stderr)
        return None
    header = path.read_text().splitlines()[0]
    match = re.search(r"reference '(grid_[^']*_(\d+))'", header)
    if not match or int(match.group(2)) != cells:
        return None  # an exact solution: sampling it would only approximate it
    data = np.loadtxt(path, delimiter=",", comments="#", skiprows=2)
    periodic = set_value(problem, sets, "boundary.x") == "periodic"
    return data[:, 0], data[:, 1], data[:, 2], data[:, 3], periodic, match.group(1)


def interpolate(reference, x):
    """Linear interpolation between cell centres, periodic or clamped: GridSolver's interpolate."""
    xc, periodic = reference[0], reference[4]
    n = len(xc)
    h = (xc[-1] - xc[0]) / (n - 1)
    lo = xc[0] - 0.5 * h
    q = (x - lo) / h - 0.5
    i = np.floor(q).astype(np.int64)
    f = q - i
    j = i + 1
    if periodic:
        i, j = i % n, j % n
    else:
        f = np.where(q <= 0, 0.0, np.where(q >= n - 1, 1.0, f))
        i, j = np.clip(i, 0, n - 1), np.clip(j, 0, n - 1)
    return [a[i] + f * (a[j] - a[i]) for a in reference[1:4]]


def weighted_norms(numerical, exact, weights):
    e = np.abs(numerical - exact)
    w = weights / weights.sum()
    return {"L1": float(np.sum(w * e)), "L2": float(math.sqrt(np.sum(w * e * e))), "Linf": float(np.max(e))}


def final_snapshot(run_dir):
    snapshots = sorted(run_dir.glob("snapshot_*.h5"))
    if not snapshots:
        raise OSError(f"no snapshot in {run_dir}")
    return snapshots[-1]


def snapshot_errors(path, reference, end_time):
    """The errors{field}{norm} of lpm's summary for the snapshot at path."""
    with h5py.File(path, "r") as f:
        t = float(f.attrs["time"])
        if not math.isclose(t, end_time, rel_tol=1e-12):
            raise ValueError(f"{path} is at t = {t}, not {end_time}")
        p = f["particles"]
        x, u = p["position"][:, 0], p["velocity"][:, 0]
        V, m, P = p["specific_volume"][:], p["mass"][:], p["pressure"][:]
    rho_ex, u_ex, P_ex = interpolate(reference, x)
    w = m * V
    return {"pressure": weighted_norms(P, P_ex, w), "density": weighted_norms(1.0 / V, rho_ex, w),
            "velocity": weighted_norms(u, u_ex, w)}


# --- Study ----------------------------------------------------------------------------------


def run_dir_name(name):
    return re.sub(r"[^A-Za-z0-9_.+-]", "_", name)


def run_lpm_retrying(lpm, problem, sets, run_dir):
    """run_lpm, once more after a pause when lpm could not start or died of a signal: the binary
    may be being rebuilt under a long study. A second such failure is a failed run."""
    for attempt in (1, 2):
        try:
            code, summary, last_line = run_lpm(lpm, problem, sets, run_dir)
            if code >= 0 or attempt == 2:
                return code, summary, last_line
        except OSError as error:
            if attempt == 2:
                return -1, None, f"cannot run {lpm}: {error}"
        print(f"retrying {run_dir} in {RETRY_SECONDS} s", file=sys.stderr, flush=True)
        time.sleep(RETRY_SECONDS)


def shared_evaluator(reference, end_time):
    """run_config's evaluate for a shared_reference (None for none): the final snapshot's errors."""
    if reference is None:
        return None
    return lambda run_dir: (snapshot_errors(final_snapshot(run_dir), reference, end_time), reference[5] + " (shared)")


def run_config(args, config, common_sets, run_dir, evaluate=None):
    """One row: `lpm run` of config (common_sets first) into run_dir. With evaluate, the run has
    reference.kind = none and its errors are evaluate(run_dir) -> (errors, reference name), which
    may raise OSError, KeyError or ValueError (the row then fails)."""
    sets = common_sets + config.sets + (["reference.kind=none"] if evaluate else [])
    print(f"running {config.name} -> {run_dir}", file=sys.stderr, flush=True)
    code, summary, last_line = run_lpm_retrying(args.lpm, args.problem, sets, run_dir)
    if evaluate and summary is not None and code == 0 and summary.get("status") == "ok":
        try:
            summary["errors"], summary["reference"] = evaluate(run_dir)
        except (OSError, KeyError, ValueError) as error:
            summary["status"] = summary["failure"] = f"no final snapshot: {error}"
    status, error = run_error(code, summary, last_line, args.field, args.norm)
    summary = summary or {}
    arkode = summary.get("arkode") or {}
    return {
        "config": config.name, "family": config.family, "status": status, "field": args.field,
        "norm": args.norm, "error": error, "loop_seconds": loop_seconds(summary),
        "wall_seconds": summary.get("wall_seconds"), "steps": summary.get("steps"),
        "rhs_evaluations": summary.get("rhs_evaluations"), "rejected_steps": summary.get("rejected_steps"),
        "integrator": summary.get("integrator"), "stepper": arkode.get("stepper"),
        "table": arkode.get("table"), "mode": arkode.get("mode"), "spatial_order": arkode.get("spatial_order"),
        "pareto_time": False, "pareto_rhs": False, "reference": summary.get("reference"),
        "particles": summary.get("particles"), "run_dir": str(run_dir), "sets": " ".join(config.sets),
    }


def mark_pareto(rows):
    """Sets pareto_time and pareto_rhs of the rows on the front of each cost."""
    for cost in ("time", "rhs"):
        for index in pareto_front(rows, cost_key(cost)):
            rows[index][f"pareto_{cost}"] = True


def study(args, configs, common_sets, reference, end_time):
    evaluate = shared_evaluator(reference, end_time)
    rows = [run_config(args, config, common_sets, args.output_dir / "runs" / run_dir_name(config.name), evaluate)
            for config in configs]
    mark_pareto(rows)
    return rows


def cost_key(cost):
    return {"time": "loop_seconds", "rhs": "rhs_evaluations"}[cost]


def usable(row, key):
    return row["error"] is not None and row["error"] > 0 and row[key] is not None and row[key] > 0


def pareto_front(rows, key):
    """Indices of the rows no other row beats in both cost (rows[i][key]) and error, by cost."""
    order = sorted((i for i, r in enumerate(rows) if usable(r, key)),
                   key=lambda i: (rows[i][key], rows[i]["error"]))
    front, best = [], math.inf
    for i in order:
        if rows[i]["error"] < best:
            front.append(i)
            best = rows[i]["error"]
    return front


def default_levels(errors):
    """1-2-5 steps from the largest error measured down to the smallest (at most 8 of them)."""
    errors = [e for e in errors if e is not None and e > 0]
    if not errors:
        return []
    lo, hi = min(errors), max(errors)
    levels = [m * 10.0 ** k for k in range(math.floor(math.log10(lo)), math.ceil(math.log10(hi)) + 1)
              for m in (1, 2, 5)]
    levels = sorted((v for v in levels if lo <= v <= hi), reverse=True)
    if len(levels) > 8:
        levels = levels[::math.ceil(len(levels) / 8)]
    return levels


def cheapest(rows, level, key):
    """The row of least cost (rows[i][key]) with error <= level, or None."""
    reaching = [r for r in rows if usable(r, key) and r["error"] <= level]
    return min(reaching, key=lambda r: r[key]) if reaching else None


def markdown_table(rows, columns):
    """A Markdown table of rows; columns are (header, alignment "---:" or "---", cell(row) -> text). The config
    column is marked * on the loop-seconds Pareto front and the status column has its | escaped, in every table."""
    lines = ["| " + " | ".join(h for h, _, _ in columns) + " |", "|" + "|".join(a for _, a, _ in columns) + "|"]
    for r in rows:
        lines.append("| " + " | ".join(cell(r) for _, _, cell in columns) + " |")
    return "\n".join(lines)


def config_cell(r):
    return r["config"] + (" *" if r["pareto_time"] else "")


def status_cell(r):
    return r["status"].replace("|", r"\|")


def scheme_table(rows, field, norm):
    return markdown_table(rows, [
        ("config", "---", config_cell),
        (f"{field} {norm} error", "---:", lambda r: fmt(r["error"], ".4e")),
        ("loop seconds", "---:", lambda r: fmt(r["loop_seconds"], ".4f")),
        ("steps", "---:", lambda r: fmt(r["steps"], "d")),
        ("rhs evaluations", "---:", lambda r: fmt(r["rhs_evaluations"], "d")),
        ("rejected steps", "---:", lambda r: fmt(r["rejected_steps"], "d")),
        ("status", "---", status_cell)])


def label(row):
    """How a row is named in the cheapest table and on the plot: its "label", else its config."""
    return row.get("label") or row["config"]


def level_text(level):
    """An error level as 5e-03, or 1.4e-03 when one digit does not show it."""
    return f"{level:.0e}" if math.isclose(float(f"{level:.0e}"), level, rel_tol=1e-9) else f"{level:.1e}"


def cheapest_table(rows, levels):
    lines = ["| error <= | cheapest by loop time | error | loop seconds | cheapest by rhs evaluations | error | rhs evaluations |",
             "|---:|---|---:|---:|---|---:|---:|"]
    for level in levels:
        by_time, by_rhs = cheapest(rows, level, "loop_seconds"), cheapest(rows, level, "rhs_evaluations")
        cells = []
        for r, key, spec in ((by_time, "loop_seconds", ".4f"), (by_rhs, "rhs_evaluations", "d")):
            cells += ["-", "-", "-"] if r is None else [label(r), format(r["error"], ".3e"), format(r[key], spec)]
        lines.append(f"| {level_text(level)} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


PLOT_COSTS = (("time", "loop seconds"), ("rhs", "RHS evaluations"))


def plot(rows, path, title, costs=PLOT_COSTS, join=False):
    """Error against each cost of costs ((cost, axis label) pairs), one panel each, log-log; one
    series per family, its points joined in row order when join; the Pareto front named."""
    fig, axes = plt.subplots(1, len(costs), figsize=(max(8, 7 * len(costs)), 6), sharey=True, squeeze=False)
    axes = axes[0]
    families = list(dict.fromkeys(r["family"] for r in rows))
    markers = "osD^v<>ph*"
    for ax, (cost, axis_label) in zip(axes, costs):
        key = cost_key(cost)
        for k, family in enumerate(families):
            points = [(r[key], r["error"]) for r in rows if r["family"] == family and usable(r, key)]
            if points:
                style = markers[(k // 10) % len(markers)] + ("-" if join else "")
                ax.loglog(*zip(*(points if join else sorted(points))), style, color=f"C{k % 10}", label=family,
                          alpha=0.8)
        front = [rows[i] for i in pareto_front(rows, key)]
        if front:
            front_costs, errors = [r[key] for r in front], [r["error"] for r in front]
            ax.step(front_costs, errors, where="post", color="black", lw=1, label="Pareto front")
            ax.loglog(front_costs, errors, "o", mfc="none", mec="black", ms=11)
            for r in front:
                ax.annotate(label(r), (r[key], r["error"]), textcoords="offset points", xytext=(6, 4), fontsize=7)
        else:
            ax.text(0.5, 0.5, "no successful runs", transform=ax.transAxes, ha="center")
        ax.set_xlabel(axis_label)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("error")
    if any(usable(r, "loop_seconds") for r in rows):
        axes[0].legend(fontsize=8)
    fig.suptitle(title)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def add_study_arguments(parser, output_dir_help, set_help):
    """The options compare_time_schemes.py and work_precision.py share, after the problem and --particles."""
    parser.add_argument("--time", type=float, help="end time of every run (default: the problem's)")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE", help=set_help)
    parser.add_argument("--configs", default="default", help="configuration file, or 'default'")
    parser.add_argument("--output-dir", type=pathlib.Path, help=output_dir_help)
    parser.add_argument("--lpm", type=pathlib.Path, default=DEFAULT_LPM, help=f"lpm binary (default {DEFAULT_LPM})")
    parser.add_argument("--field", choices=FIELDS, default="pressure")
    parser.add_argument("--norm", choices=NORMS, default="L1")
    parser.add_argument("--levels", help="comma-separated error levels for the cheapest-configuration table")
    parser.add_argument("--reference", choices=("auto", "per-run"), default="auto",
                        help="auto: one shared 1D grid reference when possible; per-run: each run's own")


def parse_study_arguments(parser, argv):
    """parser.parse_args(argv) with add_study_arguments' checks: --time > 0, --levels as floats, descending."""
    args = parser.parse_args(argv)
    if args.time is not None and not args.time > 0:
        parser.error("--time must be > 0")
    if args.levels is not None:
        try:
            args.levels = sorted((float(v) for v in args.levels.split(",") if v.strip()), reverse=True)
        except ValueError as error:
            parser.error(f"--levels: {error}")
    return args


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("problem", type=pathlib.Path, help="problem file (TOML)")
    parser.add_argument("--particles", type=positive_int, help="particles along x (default: the problem's spacing)")
    add_study_arguments(parser, "default: output/time_schemes/<problem name>",
                        "override passed to every run before the configuration's own (repeatable)")
    return parse_study_arguments(parser, argv)


def prepare_study(args, tool, directory):
    """(problem, length along x, name, end time) with args.output_dir made (default
    output/DIRECTORY/<name>), or None after saying on stderr why the study cannot run."""
    read = read_problem_length(args.problem, tool)
    if read is None:
        return None
    problem, length = read
    if not args.lpm.is_file():
        print(f"{tool}: no lpm binary at {args.lpm} (use --lpm PATH)", file=sys.stderr)
        return None
    name = problem.get("problem", {}).get("name", args.problem.stem)
    if args.output_dir is None:
        args.output_dir = pathlib.Path("output") / directory / name
    args.output_dir.mkdir(parents=True, exist_ok=True)
    end_time = args.time if args.time is not None else float(problem.get("time", {}).get("end_time", 0.0))
    return problem, length, name, end_time


def write_outputs(rows, args, columns, title, tool, **plot_options):
    """DIR/work_precision.csv and .png; the exit code: 1 if a run failed (skipped rows did not run), else 0."""
    write_csv(rows, args.output_dir / "work_precision.csv", columns)
    plot(rows, args.output_dir / "work_precision.png", title, **plot_options)
    print(f"\n{args.output_dir / 'work_precision.csv'}\n{args.output_dir / 'work_precision.png'}")
    failed = [r for r in rows if r["status"] != "ok" and not r["status"].startswith("skipped")]
    if failed:
        print(f"{tool}: {len(failed)} of {len(rows)} runs failed", file=sys.stderr)
        return 1
    return 0


def main(argv=None):
    args = parse_args(argv)
    prepared = prepare_study(args, "compare_time_schemes", "time_schemes")
    if prepared is None:
        return 2
    problem, length, name, end_time = prepared
    try:
        form = problem.get("scheme", {}).get("form", "particle")
        for item in args.set or []:
            if item.startswith("scheme.form="):
                form = item.split("=", 1)[1].strip('"')
        configs = (default_configs(arkode_tables(args.lpm), form) if args.configs == "default"
                   else read_configs(args.configs))
    except (OSError, ValueError, RuntimeError) as error:
        print(f"compare_time_schemes: {error}", file=sys.stderr)
        return 2

    common_sets = list(args.set or [])
    if args.particles is not None:
        common_sets.append(f"particles.spacing={length / args.particles!r}")
    if args.time is not None:
        common_sets += time_overrides(problem, args.time)
    reference = shared_reference(args, problem, common_sets, end_time) if args.reference == "auto" else None

    rows = study(args, configs, common_sets, reference, end_time)
    print(scheme_table(rows, args.field, args.norm))
    print("\n(* on the Pareto front of error against loop seconds)\n")
    levels = args.levels if args.levels is not None else default_levels([r["error"] for r in rows])
    print(cheapest_table(rows, levels))
    particles = f", N = {args.particles}" if args.particles else ""
    title = f"{name}: {args.field} {args.norm} error, t = {end_time:g}{particles}"
    return write_outputs(rows, args, CSV_COLUMNS, title, "compare_time_schemes")


if __name__ == "__main__":
    sys.exit(main())
