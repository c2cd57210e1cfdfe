#!/usr/bin/python3
"""Plot an lpm snapshot to PNG.

  plot_snapshot.py SNAPSHOT_OR_DIR [--field pressure] [--axis x] [--output out.png]
                   [--reference ref.csv] [--profile] [--slice-at Z]

1D: the field against the --axis coordinate, one marker per particle.
2D: the particles as a scatter plot coloured by the field.
3D: the same scatter for a slice: the particles with |z - z0| < h/2, where h = (box volume / N)^(1/3)
    is the mean spacing and z0 is the particle z nearest --slice-at (default: the middle of the
    z range), so on a lattice the slice is exactly one layer.
--profile plots the 1D-style profile in any dimension (all particles against the axis).
--reference overlays a CSV of x,value (or `lpm reference` output: the field's column) on a profile.
A directory means its latest snapshot. Fields are the datasets under /particles, plus
velocity_x, velocity_y, velocity_z and velocity (the magnitude).
"""

import argparse
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import lpm_snapshot  # noqa: E402

_AXES = {"x": 0, "y": 1, "z": 2}


def field_values(snap, name):
    """A scalar per particle for `name`; raises KeyError listing what exists."""
    if name.startswith("velocity_") and name[-1] in _AXES and "velocity" in snap:
        return snap["velocity"][:, _AXES[name[-1]]]
    if name in snap:
        values = snap[name]
        return np.linalg.norm(values, axis=1) if values.ndim == 2 else values
    available = sorted(set(snap.keys()) | ({"velocity_x", "velocity_y", "velocity_z"}
                                           if "velocity" in snap else set()))
    raise KeyError(f"no field '{name}' in {snap.path} (available: {', '.join(available)})")


def mean_spacing(coordinates):
    extent = np.ptp(coordinates, axis=0) if len(coordinates) > 1 else np.ones(coordinates.shape[1])
    extent = np.where(extent > 0, extent, 1.0)
    return float(np.prod(extent) / max(len(coordinates), 1)) ** (1.0 / coordinates.shape[1])


def read_reference(path, field):
    """x and values from a CSV: two columns x,value, or a header naming columns (as written by
    `lpm reference`: x,density,velocity,pressure), from which the plotted field's column is taken.
    Lines starting with '#' are comments."""
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    header = lines[0].strip().split(",")
    has_header = any(c.isalpha() and c not in "eE" for c in lines[0])
    data = np.loadtxt(lines[1:] if has_header else lines, delimiter=",", ndmin=2)
    column = 1
    if has_header and field in header:
        column = header.index(field)
    elif has_header and field.startswith("velocity") and "velocity" in header:
        column = header.index("velocity")
    return data[:, 0], data[:, column]


def plot_profile(ax, snap, values, args):
    axis = _AXES[args.axis]
    if axis >= snap.dimension:
        raise ValueError(f"axis {args.axis} does not exist in a {snap.dimension}D snapshot")
    ax.plot(snap["position"][:, axis], values, "o", markersize=3, label=f"lpm ({len(values)} particles)")
    if args.reference:
        x, value = read_reference(args.reference, args.field)
        ax.plot(x, value, "-", color="black", linewidth=1, label="reference")
        ax.legend()
    ax.set_xlabel(args.axis)
    ax.set_ylabel(args.field)
    ax.grid(True, alpha=0.3)


def plot_scatter(fig, ax, snap, values, args):
    coords = snap.coordinates
    title = ""
    if snap.dimension == 3:
        h = mean_spacing(coords)
        z = coords[:, 2]
        target = args.slice_at if args.slice_at is not None else 0.5 * (z.min() + z.max())
        z0 = z[np.argmin(np.abs(z - target))] if len(z) else target
        keep = np.abs(z - z0) < 0.5 * h
        coords, values = coords[keep], values[keep]
        title = f"\nslice |z - {z0:.4g}| < {0.5 * h:.3g} ({len(values)} particles)"
    if args.reference:
        print("plot_snapshot: --reference applies to profiles only; ignored", file=sys.stderr)
    size = np.clip((0.9 * 72 * fig.get_figwidth() / np.sqrt(max(len(values), 1))) ** 2, 0.5, 200)
    points = ax.scatter(coords[:, 0], coords[:, 1], c=values, s=size, marker="s",
                        cmap="viridis", linewidths=0)
    fig.colorbar(points, ax=ax, label=args.field)
    ax.set_aspect("equal")
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    return title


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("path", help="snapshot file, or run directory (latest snapshot)")
    parser.add_argument("--field", default="pressure")
    parser.add_argument("--axis", default="x", choices=sorted(_AXES), help="profile axis")
    parser.add_argument("--output", help="PNG file (default: SNAPSHOT.FIELD.png beside it)")
    parser.add_argument("--reference", help="CSV of x,value to overlay on a profile")
    parser.add_argument("--profile", action="store_true", help="profile plot in 2D/3D too")
    parser.add_argument("--slice-at", type=float, help="3D slice position in z")
    args = parser.parse_args(argv)

    try:
        path = lpm_snapshot.resolve(args.path)
        snap = lpm_snapshot.read_snapshot(path)
        values = field_values(snap, args.field)
        fig, ax = plt.subplots(figsize=(7, 5) if snap.dimension == 1 or args.profile else (7, 6))
        extra = ""
        if snap.dimension == 1 or args.profile:
            plot_profile(ax, snap, values, args)
        else:
            extra = plot_scatter(fig, ax, snap, values, args)
        ax.set_title(f"{args.field}, t = {snap.time:.6g} (step {snap.step}){extra}")
        output = pathlib.Path(args.output) if args.output else path.with_suffix(f".{args.field}.png")
        fig.savefig(output, dpi=120, bbox_inches="tight")
        plt.close(fig)
    except (OSError, KeyError, ValueError) as error:
        print(f"plot_snapshot: {error.args[0] if error.args else error}", file=sys.stderr)
        return 1
    print(output)
    return 0


if __name__ == "__main__":
    sys.exit(main())
