#!/usr/bin/python3
"""Plot the time step against time for one or more ARKODE runs of lpm.

  plot_dt.py DIR [DIR ...] -o PNG [--title TEXT]

Each DIR is an `lpm run` output directory with dt_history.csv (t, dt, failed_attempts,
stability_limited: one row per accepted step, t its start, failed_attempts the rejected attempts
before it, stability_limited 1 when the CFL bound set its size) and summary.json. Draws dt against
t (log y), one line per run, labelled with the directory name and the run's stepper, table, mode
and spatial order from summary.json; steps with failed_attempts > 0 are red crosses, steps whose
size the stability bound set are small dots in the run's colour (the rest were set by the error
controller; older files without the column draw no dots). A directory without a readable dt_history.csv (e.g. a native run) is reported and
skipped: the plot holds the others and the exit code is 1 (also when no run could be drawn, then
without a PNG). Bad arguments exit with 2.
"""

import argparse
import json
import pathlib
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_dt_history(run_dir):
    """(t, dt, failed_attempts, stability_limited) arrays (the last None for files without the
    column); raises OSError or ValueError."""
    path = run_dir / "dt_history.csv"
    with open(path) as f:
        header = f.readline().strip().split(",")
    if header[:3] != ["t", "dt", "failed_attempts"]:
        raise ValueError(f"{path}: unexpected header {header}")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[0] == 0:
        raise ValueError(f"{path}: no steps")
    limited = data[:, 3].astype(bool) if len(header) > 3 and header[3] == "stability_limited" else None
    return data[:, 0], data[:, 1], data[:, 2].astype(int), limited


def run_label(run_dir):
    """The directory name and, from summary.json, what integrated the run."""
    try:
        with open(run_dir / "summary.json") as f:
            summary = json.load(f)
    except (OSError, ValueError):
        return run_dir.name
    a = summary.get("arkode") or {}
    parts = [a.get("stepper"), a.get("table"), a.get("mode")]
    if a.get("spatial_order") is not None:
        parts.append(f"order {a['spatial_order']}")
    described = ", ".join(str(p) for p in parts if p)
    return f"{run_dir.name} ({described})" if described else run_dir.name


def plot(runs, path, title):
    """runs: [(label, t, dt, failed_attempts, stability_limited or None)]."""
    fig, ax = plt.subplots(figsize=(9, 5))
    failed_labelled = False
    for k, (label, t, dt, failed, limited) in enumerate(runs):
        # Each dt holds from its step's start t to t + dt.
        ax.semilogy(np.append(t, t[-1] + dt[-1]), np.append(dt, dt[-1]), drawstyle="steps-post", color=f"C{k % 10}",
                    lw=1, label=f"{label}: {len(t)} steps, {failed.sum()} rejected")
        if limited is not None and limited.any():
            ax.semilogy(t[limited], dt[limited], ".", color=f"C{k % 10}", ms=3,
                        label=f"{label}: {int(limited.sum())} steps at the stability bound")
        bad = failed > 0
        if bad.any():
            ax.semilogy(t[bad], dt[bad], "x", color="red", ms=7,
                        label=None if failed_labelled else "step after rejected attempts")
            failed_labelled = True
    ax.set_xlabel("t")
    ax.set_ylabel("dt")
    ax.set_title(title)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=pathlib.Path, metavar="DIR", help="lpm run output directories")
    parser.add_argument("-o", "--output", type=pathlib.Path, required=True, help="PNG to write")
    parser.add_argument("--title", default="time step history")
    return parser.parse_args(argv)


def main(argv=None):
    args = parse_args(argv)
    runs, skipped = [], 0
    for run_dir in args.runs:
        try:
            t, dt, failed, limited = read_dt_history(run_dir)
        except (OSError, ValueError) as error:
            print(f"plot_dt: skipping {run_dir}: {error}", file=sys.stderr)
            skipped += 1
            continue
        runs.append((run_label(run_dir), t, dt, failed, limited))
    if not runs:
        print("plot_dt: no run to plot", file=sys.stderr)
        return 1
    args.output.parent.mkdir(parents=True, exist_ok=True)
    plot(runs, args.output, args.title)
    print(args.output)
    return 1 if skipped else 0


if __name__ == "__main__":
    sys.exit(main())
