#!/usr/bin/python3
"""Read lpm HDF5 snapshots (DIR/snapshot_NNNNN.h5).

Layout (written by src/io/output/Snapshot.cpp):
  /            attributes time, step, dimension, snapshot_index, format_version
  /particles/  position (N x 3, zero-padded below 3D), id, mass, and whichever of velocity
               (N x 3), pressure, density, specific_volume, internal_energy, material and extra
               scalar fields the run asked for
  /run/        problem_text (dataset), attributes problem_path, code_version, git_revision;
               subgroups library_versions and scheme_parameters, one string attribute each

As a module:
    snap = read_snapshot("out/snapshot_00003.h5")
    snap.time, snap.step, snap.dimension, snap["pressure"], snap.coordinates  # N x dimension
    list_snapshots("out")  # paths sorted by index

As a command: lpm_snapshot.py SNAPSHOT_OR_DIR prints a summary (the latest snapshot of a DIR).
"""

import argparse
import pathlib
import re
import sys

import h5py
import numpy as np

_SNAPSHOT_NAME = re.compile(r"^snapshot_(\d+)\.h5$")


class Snapshot:
    """One snapshot: scalar attributes, the /particles datasets as numpy arrays (by name, or
    with snap["name"]), and the /run metadata as a dict."""

    def __init__(self, path, time, step, dimension, index, fields, metadata):
        self.path = pathlib.Path(path)
        self.time = time
        self.step = step
        self.dimension = dimension
        self.index = index
        self.fields = fields
        self.metadata = metadata

    def __getitem__(self, name):
        return self.fields[name]

    def __contains__(self, name):
        return name in self.fields

    def keys(self):
        return self.fields.keys()

    def __len__(self):
        return len(self.fields["position"])

    @property
    def coordinates(self):
        """Positions without the zero padding: N x dimension."""
        return self.fields["position"][:, : self.dimension]

    def __repr__(self):
        return (f"Snapshot({str(self.path)!r}, time={self.time}, step={self.step}, "
                f"dimension={self.dimension}, particles={len(self)})")


def _text(value):
    return value.decode("utf-8") if isinstance(value, bytes) else str(value)


def _read_metadata(h5):
    if "run" not in h5:
        return {}
    run = h5["run"]
    metadata = {key: _text(value) for key, value in run.attrs.items()}
    if "problem_text" in run:
        metadata["problem_text"] = _text(run["problem_text"][()])
    for group in ("library_versions", "scheme_parameters"):
        if group in run:
            metadata[group] = {key: _text(value) for key, value in run[group].attrs.items()}
    return metadata


def read_snapshot(path):
    """Read a whole snapshot file into a Snapshot."""
    with h5py.File(path, "r") as h5:
        attrs = h5.attrs
        fields = {name: np.asarray(dataset[()]) for name, dataset in h5["particles"].items()}
        return Snapshot(
            path,
            time=float(attrs["time"]),
            step=int(attrs["step"]),
            dimension=int(attrs["dimension"]),
            index=int(attrs["snapshot_index"]),
            fields=fields,
            metadata=_read_metadata(h5),
        )


def list_snapshots(directory):
    """The snapshot files of a run directory, sorted by snapshot index (temporaries excluded)."""
    found = []
    for path in pathlib.Path(directory).iterdir():
        match = _SNAPSHOT_NAME.match(path.name)
        if match and path.is_file():
            found.append((int(match.group(1)), path))
    return [path for _, path in sorted(found)]


def resolve(path):
    """A snapshot file: `path` itself, or the latest snapshot of the directory `path`."""
    path = pathlib.Path(path)
    if path.is_dir():
        snapshots = list_snapshots(path)
        if not snapshots:
            raise FileNotFoundError(f"no snapshot_NNNNN.h5 files in {path}")
        return snapshots[-1]
    return path


def summary(snap):
    lines = [
        f"{snap.path}",
        f"  time {snap.time:.9g}  step {snap.step}  index {snap.index}  "
        f"dimension {snap.dimension}  particles {len(snap)}",
    ]
    for name, values in snap.fields.items():
        shape = "x".join(str(n) for n in values.shape)
        if values.size:
            lines.append(f"  {name:<18} {shape:>10}  {values.dtype}  "
                         f"min {values.min():.6g}  max {values.max():.6g}")
        else:
            lines.append(f"  {name:<18} {shape:>10}  {values.dtype}  (empty)")
    meta = snap.metadata
    for key in ("problem_path", "code_version", "git_revision"):
        if key in meta:
            lines.append(f"  {key}: {meta[key]}")
    for group in ("library_versions", "scheme_parameters"):
        if meta.get(group):
            entries = ", ".join(f"{k}={v}" for k, v in meta[group].items())
            lines.append(f"  {group}: {entries}")
    return "\n".join(lines)


def main(argv=None):
    parser = argparse.ArgumentParser(description="Print a summary of an lpm snapshot.")
    parser.add_argument("path", help="snapshot file, or run directory (latest snapshot)")
    parser.add_argument("--problem", action="store_true", help="also print the problem file text")
    args = parser.parse_args(argv)
    try:
        snap = read_snapshot(resolve(args.path))
    except (OSError, KeyError) as error:
        print(f"lpm_snapshot: {error}", file=sys.stderr)
        return 1
    print(summary(snap))
    if args.problem:
        print(snap.metadata.get("problem_text", ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
