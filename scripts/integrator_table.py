#!/usr/bin/python3
"""Every shipped problem under every integrator family: error and cost, one Markdown table.

  integrator_table.py [PROBLEM.toml ...] [--output-dir DIR] [--lpm PATH] [--rtol R]
                      [--shipped | --smoke]

Each problem runs as shipped (the native stepper, or what its file says) and with
`--set time.integrator=arkode` plus one table: SSP_RK2, SSP_RK3 and RK4 at the problem's fixed CFL
(time.cfl), DORMAND_PRINCE_7_4_5 and BOGACKI_SHAMPINE_4_2_3 adaptive (time.rtol = R, default 1e-4,
steps capped by the CFL stability bound). Nothing else is changed: the spatial scheme is the one
the file names (a limited method becomes the limited derivatives or reconstruction, see README).

Without --shipped, problems whose shipped run takes minutes are run at the coarser settings of
QUICK below (named in the table); with --shipped every problem runs exactly as shipped. --smoke
(the CTest check that every problem runs under every integrator family) runs coarser still
(SMOKE) to a twentieth of each end time, and counts a configuration lpm refuses as a failure.
A configuration that `lpm check` refuses is a row with the reason lpm gives; a run that fails
is a row with its failure. The error is L1 of density (pressure where the problem has no
density error) against the problem's own reference; cost is the loop time (summary.json's
timings without output and reference_and_errors) with steps and right-hand-side evaluations.

Writes DIR/integrator_table.csv and DIR/integrator_table.md (default DIR output/integrator_table)
and prints the table. Exit 0 when every run that lpm accepted succeeded (with --smoke: every
configuration was accepted and succeeded), 1 otherwise; 2 for bad arguments.
"""

import argparse
import csv
import pathlib
import subprocess
import sys

from convergence import load_problem, run_lpm, time_overrides

REPO = pathlib.Path(__file__).resolve().parent.parent
DEFAULT_LPM = REPO / "build" / "src" / "app" / "lpm"

# (name, --set values) of each integrator configuration; the first is the problem as shipped.
def configurations(rtol):
    arkode = ["time.integrator=arkode"]
    return [
        ("shipped", []),
        ("SSP_RK2", arkode + ["time.table=SSP_RK2"]),
        ("SSP_RK3", arkode + ["time.table=SSP_RK3"]),
        ("RK4", arkode + ["time.table=RK4"]),
        ("DP5 adaptive", arkode + ["time.table=DORMAND_PRINCE_7_4_5", f"time.rtol={rtol!r}"]),
        ("BS3 adaptive", arkode + ["time.table=BOGACKI_SHAMPINE_4_2_3", f"time.rtol={rtol!r}"]),
    ]


# Coarser settings for the problems whose shipped runs take minutes on one core (the table's
# purpose is the comparison between integrators at equal spatial resolution).
QUICK = {
    "sod_2d": ["particles.spacing=0.01"],
    "sod_2d_diagonal": ["particles.spacing=0.01"],
    "sod_3d": ["particles.spacing=0.02"],
    "noh_2d": ["particles.spacing=0.02"],
    "sedov_2d": ["particles.spacing=0.04"],
    "gresho_vortex_2d": ["particles.spacing=0.02"],
    "yee_vortex_2d": ["particles.spacing=0.15625"],
    "liquid_disk_2d": ["particles.spacing=0.05"],
    "rotating_liquid_disk_2d": ["particles.spacing=0.1"],
    "vacuum_ball_3d": ["particles.spacing=0.2"],
    "kelvin_helmholtz_2d": ["particles.spacing=0.015625"],
}


# Coarse settings of --smoke: a few hundred particles at most, so that every run takes well
# under a second (2D/3D problems; 1D problems run at their shipped spacing).
SMOKE = {
    "sod_2d": ["particles.spacing=0.02"],
    "sod_2d_diagonal": ["particles.spacing=0.05"],
    "sod_3d": ["particles.spacing=0.04"],
    "noh_2d": ["particles.spacing=0.05"],
    "sedov_2d": ["particles.spacing=0.08", "fluid.0.initial.radius=0.1"],
    "gresho_vortex_2d": ["particles.spacing=0.05"],
    "gresho_lowmach_2d": ["particles.spacing=0.1", "time.end_time=0.002", "output.times=[0.002]"],
    "yee_vortex_2d": ["particles.spacing=0.5"],
    "sound_wave_2d": ["particles.spacing=0.05"],
    "liquid_disk_2d": ["particles.spacing=0.1"],
    "rotating_liquid_disk_2d": ["particles.spacing=0.1"],
    "vacuum_ball_3d": ["particles.spacing=0.25"],
    "uniform_2d": ["particles.spacing=0.1"],
    "uniform_3d": ["particles.spacing=0.2"],
    "kelvin_helmholtz_2d": ["particles.spacing=0.0625"],
}


# Configurations that fail at run time, with the cause found: such a failure is a row that says
# why, not a failure of the study (at the smoke settings they may run).
NON_SSP = ("Dormand-Prince's stages are not convex combinations of Euler steps (a_42 = -56/15): at the CFL "
           "bound they drive the cold gas ahead of the shock to negative pressure, and the steps retried "
           "smaller grow back to the bound and fail again")
KNOWN_FAILURES = {
    ("sedov_2d", "DP5 adaptive"): NON_SSP,
    ("noh_2d", "DP5 adaptive"): NON_SSP,
}


def check(lpm, problem, sets):
    """None when lpm accepts the configuration, else its message."""
    command = [str(lpm), "check", str(problem)]
    for item in sets:
        command += ["--set", item]
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode == 0:
        return None
    lines = [line for line in (result.stderr + result.stdout).splitlines() if line.strip()]
    return lines[-1] if lines else f"exit {result.returncode}"


def loop_seconds(summary):
    timings = summary.get("timings", {})
    return sum(v for k, v in timings.items() if k not in ("output", "reference_and_errors"))


def error_of(summary):
    errors = summary.get("errors") or {}
    for field in ("density", "pressure"):
        if field in errors and "L1" in errors[field]:
            return field, errors[field]["L1"]
    return None, None


def matrix(rows):
    """One row per problem, one column per configuration: L1 error and RHS evaluations (native:
    steps x sweeps), or why there is none."""
    configs = [c for c, _ in configurations(1.0)]
    problems = list(dict.fromkeys(r["problem"] for r in rows))
    cells = {(r["problem"], r["config"]): r for r in rows}
    lines = ["| problem | " + " | ".join(configs) + " |", "|---|" + "---:|" * len(configs)]
    for name in problems:
        out = []
        for config in configs:
            r = cells.get((name, config))
            if r is None:
                out.append("")
            elif r["status"] != "ok":
                out.append("fails (known)" if r["status"].startswith("fails (known") else r["status"].split(":")[0])
            elif r.get("error") is None:
                out.append(f"- / {r['rhs']}")
            else:
                out.append(f"{r['error']:.3g} / {r['rhs']}")
        settings = next((r["settings"] for r in rows if r["problem"] == name and r.get("settings")), "")
        label = name + (f" ({settings.replace('particles.', '')})" if settings else "")
        lines.append(f"| {label} | " + " | ".join(out) + " |")
    return "\n".join(lines) + "\n"


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("problems", nargs="*", type=pathlib.Path)
    parser.add_argument("--output-dir", type=pathlib.Path, default=REPO / "output" / "integrator_table")
    parser.add_argument("--lpm", type=pathlib.Path, default=DEFAULT_LPM)
    parser.add_argument("--rtol", type=float, default=1e-4)
    modes = parser.add_mutually_exclusive_group()
    modes.add_argument("--shipped", action="store_true", help="run every problem as shipped (no QUICK settings)")
    modes.add_argument("--smoke", action="store_true", help="tiny runs; refusals count as failures")
    args = parser.parse_args()
    if not args.lpm.exists():
        print(f"integrator_table: no lpm at {args.lpm}", file=sys.stderr)
        return 2
    problems = args.problems or sorted((REPO / "problems").glob("*.toml"))
    rows = []
    failed = False
    for path in problems:
        try:
            problem = load_problem(path)
        except (OSError, ValueError) as error:
            print(f"integrator_table: cannot read {path}: {error}", file=sys.stderr)
            return 2
        name = problem.get("problem", {}).get("name", path.stem)
        end_time = problem["time"]["end_time"]
        if args.smoke:
            end_time /= 20
            base = SMOKE.get(name, []) + ["reference.kind=none"] + time_overrides(problem, end_time)
        else:
            base = ([] if args.shipped else QUICK.get(name, [])) + time_overrides(problem, end_time)[1:]
        # Only the final state is written (the error is taken there).
        base = base + ["output.initial_snapshot=false"]
        for config, sets in configurations(args.rtol):
            row = {"problem": name, "config": config, "settings": " ".join(s for s in base if "spacing" in s)}
            refused = check(args.lpm, path, base + sets)
            if refused:
                failed = failed or args.smoke
                row["status"] = "cannot run: " + refused.split("error: ", 1)[-1]
                rows.append(row)
                continue
            run_dir = args.output_dir / "runs" / name / config.replace(" ", "_")
            code, summary, last = run_lpm(args.lpm, path, base + sets, run_dir)
            known = KNOWN_FAILURES.get((name, config))
            if summary is None or code != 0 or summary.get("status") != "ok":
                failed = failed or known is None
                why = summary.get("failure", summary.get("status")) if summary else last.strip()
                row["status"] = f"fails (known: {known})" if known else f"failed (exit {code}): {why}"
                rows.append(row)
                continue
            field, error = error_of(summary)
            row.update(status="ok", field=field or "", error=error, steps=summary.get("steps"),
                       rhs=summary.get("rhs_evaluations"), rejected=summary.get("rejected_steps"),
                       seconds=loop_seconds(summary), particles=summary.get("particles"))
            rows.append(row)
            print(f"{name:28s} {config:14s} {row['status']:6s} L1({field}) = {error}  "
                  f"steps {row['steps']}  rhs {row['rhs']}  {row['seconds']:.3g} s", flush=True)
    args.output_dir.mkdir(parents=True, exist_ok=True)
    keys = ("problem", "config", "settings", "status", "field", "error", "steps", "rhs", "rejected", "seconds",
            "particles")
    with open(args.output_dir / "integrator_table.csv", "w", newline="") as f:
        writer = csv.DictWriter(f, fieldnames=keys)
        writer.writeheader()
        for row in rows:
            writer.writerow({k: row.get(k, "") for k in keys})
    lines = ["| problem | integrator | L1 error | steps | RHS evaluations | rejected | loop s |",
             "|---|---|---:|---:|---:|---:|---:|"]
    for row in rows:
        label = row["problem"] + (f" ({row['settings']})" if row.get("settings") else "")
        if row["status"] != "ok":
            lines.append(f"| {label} | {row['config']} | {row['status']} | | | | |")
            continue
        error = f"{row['error']:.3e} ({row['field']})" if row["error"] is not None else "no reference"
        rhs = row["rhs"] if row["rhs"] else ""
        lines.append(f"| {label} | {row['config']} | {error} | {row['steps']} | {rhs} | {row['rejected']} | "
                     f"{row['seconds']:.3g} |")
    table = "\n".join(lines) + "\n"
    (args.output_dir / "integrator_table.md").write_text(table)
    (args.output_dir / "integrator_matrix.md").write_text(matrix(rows))
    print(table)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
