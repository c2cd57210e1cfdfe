#!/usr/bin/python3
"""The open faces B_i = -sum_j A_ij of the 2D/3D flux form (scheme/PairwiseFlux.hpp) at a snapshot,
by radius shell: where the WLS faces of a particle do not close.

  open_faces.py SNAPSHOT.h5 [--support 2.6] [--shells 10] [--center 0,0,0]

A_ij = w_ij (Vol_i E_i^-1 + Vol_j E_j^-1) d_ij with E_i = sum_j w_ij d_ij d_ij^T, the Wendland C2
weight of |d_ij| / R_ij, R_ij = support (h_i + h_j) / 2, h = (m V)^(1/D), all pairs (no mirrors:
for free-surface scenes away from walls). Prints per shell the count, the mean |B| / h^(D-1) and
the mean and extreme radial component B . r_hat / h^(D-1): a uniform pressure P pushes each
particle with P B_i where the open face carries the vacuum pressure 0. Brute force over all
pairs in row blocks: for snapshots of up to a few 1e4 particles.
"""
import argparse

import h5py
import numpy as np


def wendland(q):
    return np.where(q < 1.0, (1.0 - q) ** 4 * (1.0 + 4.0 * q), 0.0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("snapshot")
    ap.add_argument("--support", type=float, default=2.6)
    ap.add_argument("--shells", type=int, default=10)
    ap.add_argument("--center", default=None, help="comma-separated; default the origin")
    a = ap.parse_args()
    with h5py.File(a.snapshot) as f:
        x = f["particles/position"][()]
        vol = f["particles/mass"][()] * f["particles/specific_volume"][()]
    n, dim = x.shape
    h = vol ** (1.0 / dim)
    block = max(1, 2_000_000 // n)

    def pairs(rows):
        d = x[None, :, :] - x[rows, None, :]  # d_ij = x_j - x_i
        q = np.linalg.norm(d, axis=2) / (0.5 * a.support * (h[rows, None] + h[None, :]))
        w = wendland(q)
        w[np.arange(len(rows)), rows] = 0.0
        return d, w

    e_inv = np.empty((n, dim, dim))
    for start in range(0, n, block):
        rows = np.arange(start, min(n, start + block))
        d, w = pairs(rows)
        e_inv[rows] = np.linalg.inv(np.einsum("ij,ijk,ijl->ikl", w, d, d))
    B = np.empty((n, dim))
    for start in range(0, n, block):
        rows = np.arange(start, min(n, start + block))
        d, w = pairs(rows)
        A = w[:, :, None] * (vol[rows, None, None] * np.einsum("ikl,ijl->ijk", e_inv[rows], d)
                             + vol[None, :, None] * np.einsum("jkl,ijl->ijk", e_inv, d))
        B[rows] = -A.sum(axis=1)
    c = np.zeros(dim) if a.center is None else np.array([float(v) for v in a.center.split(",")])
    r = np.linalg.norm(x - c, axis=1)
    rhat = (x - c) / np.maximum(r, 1e-300)[:, None]
    scale = h ** (dim - 1)
    radial = (B * rhat).sum(axis=1) / scale
    size = np.linalg.norm(B, axis=1) / scale
    edges = np.linspace(0.0, r.max() * (1 + 1e-12), a.shells + 1)
    print(f"{'shell':>15s} {'particles':>9s} {'|B|/h^(D-1)':>12s} {'B.r/h^(D-1) mean':>17s} {'min':>10s} {'max':>10s}")
    for lo, hi in zip(edges[:-1], edges[1:]):
        s = (r >= lo) & (r < hi)
        if s.any():
            print(f"[{lo:6.3f},{hi:6.3f}) {s.sum():9d} {size[s].mean():12.3e} {radial[s].mean():+17.3e} "
                  f"{radial[s].min():+10.3e} {radial[s].max():+10.3e}")


if __name__ == "__main__":
    main()
