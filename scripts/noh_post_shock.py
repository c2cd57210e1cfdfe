#!/usr/bin/python3
"""Noh 2D at its last snapshot: the post-shock density by angle and radius, and the shock radius.

    /usr/bin/python3 scripts/noh_post_shock.py DIR

DIR is an `lpm run problems/noh_2d.toml` output (quadrant, centre at the origin, inflow speed 1,
gamma 5/3: exact rho = 16, P = 16/3 behind the shock at r = t/3). The band is 0.1 < r < 0.8
r_shock, as in issue 17; "wall rows" are the first particle row along x = 0 and y = 0, "diagonal"
|theta - 45| < 3 degrees. docs/accuracy.md (Noh) quotes its figures.
"""
import glob
import sys

import h5py
import numpy as np


def main(directory):
    path = sorted(glob.glob(directory + "/snapshot_*.h5"))[-1]
    with h5py.File(path, "r") as f:
        t = float(f.attrs["time"])
        x = f["particles/position"][()][:, :2]
        rho = f["particles/density"][()]
        P = f["particles/pressure"][()]
    r = np.hypot(x[:, 0], x[:, 1])
    theta = np.degrees(np.arctan2(x[:, 1], x[:, 0]))
    r_shock = t / 3.0
    band = (r > 0.1 * r_shock) & (r < 0.8 * r_shock)
    wall = (x[:, 0] < 0.015) | (x[:, 1] < 0.015)
    diagonal = np.abs(theta - 45.0) < 3.0
    print(f"{path}: t = {t}, {band.sum()} particles in the band")

    def line(name, k):
        print(f"  {name}: n {k.sum()} mean {rho[k].mean():.3f} min {rho[k].min():.2f} max {rho[k].max():.2f}")

    line("band", band)
    line("wall rows", band & wall)
    line("diagonal", band & diagonal)
    line("neither", band & ~wall & ~diagonal)
    entropy_exact = (16.0 / 3.0) / 16.0 ** (5.0 / 3.0)
    edges = np.linspace(0.1 * r_shock, 0.8 * r_shock, 8)
    for a, b in zip(edges[:-1], edges[1:]):
        k = band & ~wall & ~diagonal & (r >= a) & (r < b)
        print(f"  r {a:.3f}-{b:.3f}: rho {rho[k].mean():.2f} P {P[k].mean():.3f} (exact 5.333) "
              f"entropy / exact {(P[k] / rho[k] ** (5.0 / 3.0)).mean() / entropy_exact:.3f}")
    # The shock: where the mean density off the lattice lines first falls below halfway.
    radii = np.linspace(0.85 * r_shock, 1.15 * r_shock, 61)
    ahead = 1.0 + t / r_shock  # the pre-shock compression 1 + t/r
    off = ~wall & ~diagonal
    profile = [rho[off & (np.abs(r - q) < 0.02 * r_shock)].mean() for q in radii]
    crossing = next(q for q, v in zip(radii, profile) if v < 0.5 * (16.0 + ahead))
    print(f"  shock at r = {crossing:.4f} (exact {r_shock:.4f})")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
