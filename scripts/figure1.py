#!/usr/bin/python3
"""Figure 1 of Samulyak, Chen & Yu (2016): pressure of the Gaussian pulse, LP schemes against the
fine-grid reference, one panel per time.

  figure1.py [--particles 1200] [--times 0.01,0.04] [--output-dir DIR] [--lpm PATH]
             [--problem problems/gaussian_pulse_1d.toml] [--reference-points 4000]

Runs `lpm run` for upwind, beam_warming and, when `lpm info` lists it, beam_warming_limited, once per
time (end_time = that time) into DIR/runs/METHOD_tT/, draws the last snapshot of each run against
`lpm reference` at that time (DIR/reference_tT.csv, a line), saves DIR/figure1.png and prints each
method's pressure L1 error (summary.json, against the same reference) per time as a Markdown table.
Exit code 1 if any run failed (the figure is still drawn from the runs that worked), 2 on bad input.
"""

import argparse
import pathlib
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import convergence  # noqa: E402
import lpm_snapshot  # noqa: E402

METHODS = ("upwind", "beam_warming", "beam_warming_limited")
LABELS = {"upwind": "1st (upwind)", "beam_warming": "B.W.", "beam_warming_limited": "B.W. lim."}
STYLES = {"upwind": dict(color="tab:blue", marker="o"),
          "beam_warming": dict(color="tab:red", marker="s"),
          "beam_warming_limited": dict(color="tab:green", marker="^")}


def known_schemes(lpm):
    """The scheme names on the `schemes:` line of `lpm info`."""
    info = subprocess.run([str(lpm), "info"], capture_output=True, text=True, check=True).stdout
    for line in info.splitlines():
        if line.startswith("schemes:"):
            return [name.strip() for name in line.split(":", 1)[1].split(",") if name.strip()]
    return []


def write_reference(lpm, problem, time, points, path):
    """`lpm reference` at `time`; returns (x, pressure)."""
    command = [str(lpm), "reference", str(problem), "--time", repr(time), "--points", str(points),
               "--output", str(path)]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != 0:
        raise RuntimeError(f"{' '.join(command)} exited {result.returncode}: {result.stderr.strip()}")
    lines = [line for line in pathlib.Path(path).read_text().splitlines() if not line.startswith("#")]
    header = lines[0].split(",")
    data = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    return data[:, header.index("x")], data[:, header.index("pressure")]


def final_snapshot(run_dir, time):
    """The last snapshot of a run, which must be at `time`."""
    snapshots = lpm_snapshot.list_snapshots(run_dir)
    if not snapshots:
        return None
    snap = lpm_snapshot.read_snapshot(snapshots[-1])
    return snap if abs(snap.time - time) <= 1e-12 * max(1.0, abs(time)) else None


def markdown_table(methods, times, errors):
    lines = ["| method | " + " | ".join(f"pressure L1, t = {t:g}" for t in times) + " |",
             "|---|" + "---:|" * len(times)]
    for method in methods:
        cells = [convergence.fmt(errors.get((method, t)), ".4e") for t in times]
        lines.append(f"| {method} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def parse_args(argv):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--particles", type=convergence.positive_int, default=1200,
                        help="particles along x")
    parser.add_argument("--times", type=lambda t: convergence.comma_list(t, float), default=[0.01, 0.04],
                        help="comma-separated times, one panel each")
    parser.add_argument("--output-dir", type=pathlib.Path, default=pathlib.Path("output") / "figure1")
    parser.add_argument("--lpm", type=pathlib.Path, default=convergence.DEFAULT_LPM,
                        help=f"lpm binary (default {convergence.DEFAULT_LPM})")
    parser.add_argument("--problem", type=pathlib.Path,
                        default=convergence.REPO / "problems" / "gaussian_pulse_1d.toml")
    parser.add_argument("--reference-points", type=convergence.positive_int, default=4000,
                        help="samples of the reference line")
    args = parser.parse_args(argv)
    if any(not t > 0 for t in args.times):
        parser.error("--times must be > 0")
    return args


def main(argv=None):
    args = parse_args(argv)
    if not args.lpm.is_file():
        print(f"figure1: no lpm binary at {args.lpm} (use --lpm PATH)", file=sys.stderr)
        return 2
    try:
        problem = convergence.load_problem(args.problem)
        spacing = convergence.domain_length(problem) / args.particles
        schemes = known_schemes(args.lpm)
    except (OSError, ValueError, KeyError, subprocess.CalledProcessError) as error:
        print(f"figure1: {error}", file=sys.stderr)
        return 2
    methods = [m for m in METHODS if m in schemes]
    args.output_dir.mkdir(parents=True, exist_ok=True)

    fig, axes = plt.subplots(1, len(args.times), figsize=(6.5 * len(args.times), 4.8), squeeze=False)
    errors, failed = {}, []
    for ax, time in zip(axes[0], args.times):
        try:
            x_ref, p_ref = write_reference(args.lpm, args.problem, time, args.reference_points,
                                           args.output_dir / f"reference_t{time:g}.csv")
            ax.plot(x_ref, p_ref, "-", color="black", linewidth=1.0, label="reference", zorder=3)
        except (RuntimeError, OSError, ValueError) as error:
            print(f"figure1: {error}", file=sys.stderr)
            failed.append(f"reference t={time:g}")
        for method in methods:
            run_dir = args.output_dir / "runs" / f"{method}_t{time:g}"
            sets = [f"scheme.method={method}", f"particles.spacing={spacing!r}"]
            sets += convergence.time_overrides(problem, time)
            print(f"running {method} t={time:g} -> {run_dir}", file=sys.stderr, flush=True)
            code, summary, last_line = convergence.run_lpm(args.lpm, args.problem, sets, run_dir)
            status, error = convergence.run_error(code, summary, last_line, "pressure", "L1")
            snap = final_snapshot(run_dir, time) if status == "ok" else None
            if snap is None:
                failed.append(f"{method} t={time:g}: {status if status != 'ok' else 'no final snapshot'}")
                continue
            errors[(method, time)] = error
            order = np.argsort(snap.coordinates[:, 0])
            ax.plot(snap.coordinates[order, 0], snap["pressure"][order], "-", linewidth=0.8,
                    markersize=2.5, markevery=max(1, args.particles // 300), label=LABELS[method],
                    **STYLES[method])
        ax.set_title(f"t = {time:g}, {args.particles} particles")
        ax.set_xlabel("x")
        ax.set_ylabel("pressure")
        ax.grid(True, alpha=0.3)
        ax.legend()
    output = args.output_dir / "figure1.png"
    fig.suptitle("Gaussian pressure pulse (Samulyak, Chen & Yu 2016, Fig. 1)")
    fig.savefig(output, dpi=130, bbox_inches="tight")
    plt.close(fig)

    print(markdown_table(methods, args.times, errors))
    print(f"\n{output}")
    for what in failed:
        print(f"figure1: failed: {what}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
