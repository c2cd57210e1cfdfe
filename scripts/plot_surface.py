#!/usr/bin/python3
"""Plot the free-surface radius history DIR/surface.csv (t, mean_radius, min_radius, max_radius)
of an lpm run against t, optionally with a 1D radial reference run's surface.csv overlaid. Both
measure particle positions (the 2D/3D surface particles, the 1D outermost particle), which sit
about half a cell inside the surface; --displacement plots r(t) - r(0) to remove that offset.

  scripts/plot_surface.py output/liquid_disk_2d --reference output/liquid_disk_radial_1d -o radius.png
"""
import argparse
import sys
from pathlib import Path

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt


def read_surface(directory):
    path = Path(directory) / "surface.csv"
    if not path.exists():
        sys.exit(f"plot_surface: {path} not found (only runs with a free surface write it)")
    data = np.genfromtxt(path, delimiter=",", names=True)
    return np.atleast_1d(data)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dir", help="run directory with surface.csv")
    ap.add_argument("--reference", help="1D radial run directory with surface.csv")
    ap.add_argument("--displacement", action="store_true",
                    help="plot r(t) - r(0) of each curve (removes the O(h) offset of particle positions "
                         "from the surface between resolutions and dimensions)")
    ap.add_argument("-o", "--output", required=True, help="PNG file")
    args = ap.parse_args()

    s = read_surface(args.dir)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    shift = lambda r: r - r[0] if args.displacement else r
    base = s["mean_radius"][0] if args.displacement else 0.0
    ax.plot(s["t"], shift(s["mean_radius"]), label=f"mean ({Path(args.dir).name})", color="C0")
    ax.fill_between(s["t"], s["min_radius"] - base, s["max_radius"] - base, color="C0", alpha=0.2,
                    label="min .. max over the surface particles")
    if args.reference:
        r = read_surface(args.reference)
        ax.plot(r["t"], shift(r["mean_radius"]), "k--", label=f"1D reference ({Path(args.reference).name})")
    ax.set_xlabel("t")
    ax.set_ylabel("radius - initial radius" if args.displacement else "radius of the surface particles")
    ax.legend()
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.output, dpi=120)


if __name__ == "__main__":
    main()
