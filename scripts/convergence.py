#!/usr/bin/python3
"""Convergence study: run one lpm problem for several schemes and resolutions, tabulate the error.

  convergence.py PROBLEM.toml [--methods upwind,beam_warming] [--particles 300,600,1200,2400]
                 [--set key=value ...] [--field pressure] [--norm L1] [--time T]
                 [--output-dir DIR] [--lpm PATH]

For each method and N, runs `lpm run PROBLEM --set scheme.method=METHOD
--set particles.spacing=L/N` (L the domain length along x, read from the problem file; N is the
number of particles along x) into DIR/runs/METHOD_NN/, and reads summary.json. --time T also sets
time.end_time=T and the output time to T. The error is summary["errors"][FIELD][NORM].

The observed order between consecutive resolutions is log(e_coarse / e_fine) / log(N_fine / N_coarse),
so error ~ N^-p gives p. Prints a Markdown table and writes DIR/convergence.csv and
DIR/convergence.png (log-log error against N, one line per method, with slopes 1 and 2 for scale).
A failed run (non-zero exit, no summary, or no error against a reference) is a table row, not a
crash; the exit code is then 1. Bad arguments exit with 2.
"""

import argparse
import csv
import json
import math
import pathlib
import subprocess
import sys
import tomllib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

REPO = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_LPM = REPO / "build" / "src" / "app" / "lpm"
FIELDS = ("pressure", "density", "velocity")
NORMS = ("L1", "L2", "Linf")
CSV_COLUMNS = ("method", "particles", "spacing", "status", "field", "norm", "error", "order",
               "wall_seconds", "steps", "reference", "run_dir")


def comma_list(text, convert=str):
    items = [item.strip() for item in text.split(",") if item.strip()]
    if not items:
        raise argparse.ArgumentTypeError("empty list")
    try:
        return [convert(item) for item in items]
    except ValueError as error:
        raise argparse.ArgumentTypeError(str(error)) from None


def positive_int(text):
    value = int(text)
    if value <= 0:
        raise ValueError(f"{text} is not a positive integer")
    return value


def load_problem(path):
    """The parsed problem file (a dict); raises OSError or tomllib.TOMLDecodeError."""
    with open(path, "rb") as f:
        return tomllib.load(f)


def domain_length(problem):
    """Length of the domain along x; domain.lo and domain.hi are vectors or, in 1D, scalars."""
    lo, hi = problem["domain"]["lo"], problem["domain"]["hi"]
    return float(_first(hi)) - float(_first(lo))


def _first(vector):
    return vector[0] if isinstance(vector, list) else vector


def time_overrides(problem, end_time):
    """--set values that make the run end, and write its final snapshot, at end_time. A problem
    that asks for snapshots by interval keeps doing so (end_time is always written)."""
    sets = [f"time.end_time={end_time!r}"]
    if "interval" in problem.get("output", {}):
        sets.append(f"output.interval={end_time!r}")
    else:
        sets.append(f"output.times=[{end_time!r}]")
    return sets


def run_lpm(lpm, problem_path, sets, run_dir):
    """One `lpm run`; its output goes to run_dir/lpm.log. Returns (exit code, summary dict or None,
    the last line lpm printed)."""
    run_dir.mkdir(parents=True, exist_ok=True)
    summary_path = run_dir / "summary.json"
    if summary_path.exists():
        summary_path.unlink()
    # The script owns run_dir: a re-run replaces what an earlier one left there.
    command = [str(lpm), "run", str(problem_path), "--output", str(run_dir), "--overwrite"]
    for item in sets:
        command += ["--set", item]
    log_path = run_dir / "lpm.log"
    with open(log_path, "w") as log:
        log.write(" ".join(command) + "\n")
        log.flush()
        code = subprocess.run(command, stdout=log, stderr=subprocess.STDOUT).returncode
    last_line = ([""] + [line for line in log_path.read_text().splitlines() if line.strip()])[-1]
    try:
        with open(summary_path) as f:
            return code, json.load(f), last_line
    except (OSError, ValueError):
        return code, None, last_line


def run_error(code, summary, last_line, field, norm):
    """(status, error): status is "ok" or why the run gives no error."""
    if summary is None:
        return f"failed (exit {code}: {last_line.strip()})", None
    if code != 0 or summary.get("status") != "ok":
        return f"failed (exit {code}: {summary.get('failure', summary.get('status'))})", None
    errors = summary.get("errors")
    if not errors:
        return "failed (no reference solution)", None
    value = errors.get(field, {}).get(norm)
    if value is None or not math.isfinite(value):
        return f"failed (no {field} {norm} error)", None
    return "ok", float(value)


def observed_orders(particles, errors):
    """Order between each resolution and the previous one, None for the first or where either
    error is missing or not positive. particles are per-axis counts, errors ~ particles^-order."""
    orders = [None]
    for (n0, e0), (n1, e1) in zip(zip(particles, errors), zip(particles[1:], errors[1:])):
        if e0 is None or e1 is None or e0 <= 0 or e1 <= 0 or n0 == n1:
            orders.append(None)
        else:
            orders.append(math.log(e0 / e1) / math.log(n1 / n0))
    return orders


def study(args, problem, length):
    extra = list(args.set or [])
    if args.time is not None:
        extra += time_overrides(problem, args.time)
    rows = []
    for method in args.methods:
        method_rows = []
        for n in args.particles:
            spacing = length / n
            run_dir = args.output_dir / "runs" / f"{method}_N{n}"
            sets = [f"scheme.method={method}", f"particles.spacing={spacing!r}"] + extra
            print(f"running {method} N={n} -> {run_dir}", file=sys.stderr, flush=True)
            code, summary, last_line = run_lpm(args.lpm, args.problem, sets, run_dir)
            status, error = run_error(code, summary, last_line, args.field, args.norm)
            summary = summary or {}
            method_rows.append({
                "method": method, "particles": n, "spacing": spacing, "status": status,
                "field": args.field, "norm": args.norm, "error": error, "order": None,
                "wall_seconds": summary.get("wall_seconds"), "steps": summary.get("steps"),
                "reference": summary.get("reference"), "run_dir": str(run_dir),
            })
        orders = observed_orders([r["particles"] for r in method_rows], [r["error"] for r in method_rows])
        for row, order in zip(method_rows, orders):
            row["order"] = order
        rows += method_rows
    return rows


def fmt(value, spec):
    return "-" if value is None else format(value, spec)


def markdown_table(rows, field, norm):
    lines = [f"| method | N | {field} {norm} error | observed order | wall seconds | steps | status |",
             "|---|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        status = r["status"].replace("|", r"\|")
        lines.append(f"| {r['method']} | {r['particles']} | {fmt(r['error'], '.4e')} | "
                     f"{fmt(r['order'], '.3f')} | {fmt(r['wall_seconds'], '.3f')} | "
                     f"{fmt(r['steps'], 'd')} | {status} |")
    return "\n".join(lines)


def write_csv(rows, path, columns=CSV_COLUMNS):
    """Rows as CSV: floats at full precision (repr), None as an empty cell."""
    with open(path, "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=columns)
        writer.writeheader()
        for r in rows:
            writer.writerow({k: ("" if r[k] is None else repr(r[k]) if isinstance(r[k], float) else r[k])
                             for k in columns})


def plot(rows, methods, path, title):
    fig, ax = plt.subplots(figsize=(7, 5))
    ok = [r for r in rows if r["error"] is not None and r["error"] > 0]
    for method in methods:
        points = [(r["particles"], r["error"]) for r in ok if r["method"] == method]
        if points:
            ax.loglog(*zip(*points), "o-", label=method)
    if ok:
        # Slope guides through the geometric mean of the coarsest errors, across the N range.
        n_lo, n_hi = min(r["particles"] for r in ok), max(r["particles"] for r in ok)
        coarsest = [r["error"] for r in ok if r["particles"] == n_lo]
        anchor = math.exp(sum(map(math.log, coarsest)) / len(coarsest))
        for slope, style in ((1, ":"), (2, "--")):
            ax.loglog([n_lo, n_hi], [anchor, anchor * (n_lo / n_hi) ** slope], style, color="gray",
                      label=f"slope {slope}")
    else:
        ax.text(0.5, 0.5, "no successful runs", transform=ax.transAxes, ha="center")
    ax.set_xlabel("N (particles along x)")
    ax.set_ylabel("error")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    if ok:
        ax.legend()
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("problem", type=pathlib.Path, help="problem file (TOML)")
    parser.add_argument("--methods", type=comma_list, default=["upwind", "beam_warming"],
                        help="comma-separated scheme.method values")
    parser.add_argument("--particles", type=lambda t: comma_list(t, positive_int),
                        default=[300, 600, 1200, 2400], help="comma-separated particle counts along x")
    parser.add_argument("--set", action="append", metavar="KEY=VALUE",
                        help="extra override passed to every run (repeatable)")
    parser.add_argument("--field", choices=FIELDS, default="pressure")
    parser.add_argument("--norm", choices=NORMS, default="L1")
    parser.add_argument("--time", type=float, help="end time of every run (default: the problem's)")
    parser.add_argument("--output-dir", type=pathlib.Path, help="default: output/convergence/<problem name>")
    parser.add_argument("--lpm", type=pathlib.Path, default=DEFAULT_LPM, help=f"lpm binary (default {DEFAULT_LPM})")
    args = parser.parse_args(argv)
    if args.time is not None and not args.time > 0:
        parser.error("--time must be > 0")
    return args


def read_problem_length(path, tool):
    """The parsed problem and its domain length along x, or None after saying why on stderr."""
    try:
        problem = load_problem(path)
        length = domain_length(problem)
    except (OSError, tomllib.TOMLDecodeError, KeyError, TypeError, ValueError, IndexError) as error:
        print(f"{tool}: cannot read the domain from {path}: {error!r}", file=sys.stderr)
        return None
    if not length > 0:
        print(f"{tool}: {path}: domain length along x is {length}", file=sys.stderr)
        return None
    return problem, length


def main(argv=None):
    args = parse_args(argv)
    read = read_problem_length(args.problem, "convergence")
    if read is None:
        return 2
    problem, length = read
    if not args.lpm.is_file():
        print(f"convergence: no lpm binary at {args.lpm} (use --lpm PATH)", file=sys.stderr)
        return 2
    name = problem.get("problem", {}).get("name", args.problem.stem)
    if args.output_dir is None:
        args.output_dir = pathlib.Path("output") / "convergence" / name
    args.output_dir.mkdir(parents=True, exist_ok=True)

    rows = study(args, problem, length)
    print(markdown_table(rows, args.field, args.norm))
    write_csv(rows, args.output_dir / "convergence.csv")
    when = f", t = {args.time:g}" if args.time is not None else ""
    plot(rows, args.methods, args.output_dir / "convergence.png", f"{name}: {args.field} {args.norm} error{when}")
    print(f"\n{args.output_dir / 'convergence.csv'}\n{args.output_dir / 'convergence.png'}")
    failed = [r for r in rows if r["status"] != "ok"]
    if failed:
        print(f"convergence: {len(failed)} of {len(rows)} runs failed", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
