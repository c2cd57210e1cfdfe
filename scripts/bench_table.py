#!/usr/bin/env python3
"""Prints the speed issue's table (now against target) from bench/run_cases.py's JSON, and
optionally a Google Benchmark JSON of bench_mol (per-evaluation cost of the ARKODE right-hand side).

    /usr/bin/python3 scripts/bench_table.py bench/results.json [--baseline OLD.json]
                                             [--rhs bench_mol.json] [--rhs-baseline OLD_bench_mol.json]

Two-thread rows appear when the results hold the same case at 1 and 2 threads
(`bench/run_cases.py --threads 1,2`).

With --baseline the "before" column comes from an earlier run of the same cases (same machine),
so the ratio is measured in one session.
"""
import argparse
import json

# case -> (row label, target particle updates per second)
TARGETS = {
    "disk_2d_particle": ("2D disk, particle form, limited BW, 1.2e5 particles", 1e6),
    "disk_2d_flux": ("2D disk, pairwise flux form (shipped default), 1.2e5", 5e5),
    "ball_3d_particle": ("3D vacuum ball, particle form, 9.8e4 particles", 2e5),
    "ball_3d_flux": ("3D vacuum ball, pairwise flux form, 9.8e4", 1e5),
}
MEMORY_TARGETS = {"ball_3d_particle": 1.0, "ball_3d_flux": 1.0, "disk_2d_particle": 0.5, "disk_2d_flux": 0.5}


def load(path):
    if not path:
        return {}
    with open(path) as f:
        doc = json.load(f)
    return {(r["case"], r["threads"]): r for r in doc["results"]}


def fmt(x, spec=".3g"):
    return "-" if x is None else format(x, spec)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("results")
    ap.add_argument("--baseline")
    ap.add_argument("--rhs", help="Google Benchmark JSON of bench_mol (--benchmark_out)")
    ap.add_argument("--rhs-baseline", help="the same from the earlier build")
    args = ap.parse_args()
    now, before = load(args.results), load(args.baseline)

    def get(table, case, threads=1, key="particle_updates_per_second"):
        r = table.get((case, threads))
        return None if r is None else r.get(key)

    rows = [("case", "before", "now", "target", "reached")]
    for case, (label, target) in TARGETS.items():
        v = get(now, case)
        rows.append((label + " (updates/s)", fmt(get(before, case)), fmt(v), f">= {target:.0e}",
                     "-" if v is None else ("yes" if v >= target else f"{v / target:.0%}")))
    for case, label in [("sod_2d_full", "2D Sod 16,000 unknowns, whole run (s, one thread)"),
                        ("sod_2d_full_hancock", "2D Sod 16,000 unknowns, hancock + pair_cfl spacing (s, opt-in)")]:
        sod = now.get((case, 1))
        if sod:
            b = before.get((case, 1))
            rows.append((label, fmt(b["cpu_seconds"] if b else None), f"{sod['cpu_seconds']:.3g} ({sod['steps']} steps)",
                         "<= 15", "yes" if sod["cpu_seconds"] <= 15 else f"{15 / sod['cpu_seconds']:.0%}"))
    # The opt-in fast paths (scheme.operator_reuse, scheme.stencil_reuse, time.pair_step = "hancock", time.pair_cfl = "spacing") get their own
    # rows beside the defaults; their answers differ (docs/performance.md).
    for case, label, target in [("disk_2d_particle_reuse", "2D disk, particle form, scheme.operator_reuse = 0.1", 1e6),
                                ("disk_2d_particle_stencils", "2D disk, particle form, scheme.stencil_reuse = 0.1", 1e6),
                                ("disk_2d_flux_hancock", "2D disk, flux form, time.pair_step = hancock", 5e5),
                                ("ball_3d_flux_hancock", "3D ball, flux form, time.pair_step = hancock", 1e5)]:
        v = get(now, case)
        if v is not None:
            rows.append((label + " (updates/s, opt-in)", fmt(get(before, case)), fmt(v), f">= {target:.0e}",
                         "yes" if v >= target else f"{v / target:.0%}"))
    for case, target in MEMORY_TARGETS.items():
        v = get(now, case, key="net_kib_per_particle")
        rows.append((f"peak memory net of lpm's footprint, {case} (KiB/particle)",
                     fmt(get(before, case, key="net_kib_per_particle")),
                     fmt(v), f"<= {target}", "-" if v is None else ("yes" if v <= target else f"{target / v:.0%}")))
    for case in TARGETS:
        one, two = get(now, case, 1), get(now, case, 2)
        if one and two:
            rows.append((f"two threads / one, {case}", fmt(get(before, case, 2) and get(before, case, 2) / get(before, case, 1)),
                         f"{two / one:.2f}x", ">= 1.8x", "yes" if two / one >= 1.8 else f"{two / one / 1.8:.0%}"))
    def growth(table):
        small, large = table.get(("disk_2d_flux_small", 1)), table.get(("disk_2d_flux_large", 1))
        if not (small and large):
            return None
        return small["particle_updates_per_second"] / large["particle_updates_per_second"] - 1.0
    g, g_before = growth(now), growth(before)
    if g is not None:
        rows.append(("cost per particle-step, 1.2e4 -> 1.2e6 particles (flux disk)",
                     "-" if g_before is None else f"{g_before:+.0%}", f"{g:+.0%}", "<= +15 %",
                     "yes" if g <= 0.15 else "no"))
    if args.rhs:
        # bench_mol's BM_rhs: items are particles of one evaluation, so 1e6 / items_per_second is
        # microseconds per particle and evaluation.
        def rhs_costs(path):
            if not path:
                return {}
            with open(path) as f:
                return {b["name"]: 1e6 / b["items_per_second"] for b in json.load(f)["benchmarks"]
                        if b["name"].startswith("BM_rhs") and b.get("items_per_second")}
        now_rhs, before_rhs = rhs_costs(args.rhs), rhs_costs(args.rhs_baseline)
        for name, us in now_rhs.items():
            target = 1.5 if name.startswith("BM_rhs<2>") and "order:2/limited:1" in name else None
            rows.append((f"ARKODE rhs {name} (us/particle)", fmt(before_rhs.get(name)), f"{us:.3g}",
                         "-" if target is None else f"<= {target}",
                         "-" if target is None else ("yes" if us <= target else f"{target / us:.0%}")))
    widths = [max(len(str(r[c])) for r in rows) for c in range(5)]
    for k, r in enumerate(rows):
        print("| " + " | ".join(str(v).ljust(w) for v, w in zip(r, widths)) + " |")
        if k == 0:
            print("|" + "|".join("-" * (w + 2) for w in widths) + "|")


if __name__ == "__main__":
    main()
