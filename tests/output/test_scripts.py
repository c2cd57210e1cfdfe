#!/usr/bin/python3
"""Checks scripts/lpm_snapshot.py and scripts/plot_snapshot.py on the files written by
write_sample_snapshots: usage: test_scripts.py SCRIPTS_DIR SAMPLES_DIR."""

import contextlib
import io
import pathlib
import shutil
import subprocess
import sys
import tempfile

import numpy as np

scripts = pathlib.Path(sys.argv[1])
samples = pathlib.Path(sys.argv[2])
sys.path.insert(0, str(scripts))
import lpm_snapshot  # noqa: E402
import plot_snapshot  # noqa: E402

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAIL: {what}")


def run(*args):
    """Runs a script as a command (slow: a fresh interpreter)."""
    return subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True)


def call(main, *args):
    """Runs a script's main() in this interpreter; returns (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = main([str(a) for a in args])
    return code, out.getvalue(), err.getvalue()


def is_png(path):
    return path.is_file() and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


WIDTH = 0.1
for dimension, per_side in ((1, 101), (2, 30), (3, 12)):
    directory = samples / f"{dimension}d"
    paths = lpm_snapshot.list_snapshots(directory)
    check([p.name for p in paths] == ["snapshot_00000.h5", "snapshot_00001.h5"], f"{dimension}D listing")
    snap = lpm_snapshot.read_snapshot(paths[1])
    n = per_side ** dimension
    check((snap.time, snap.step, snap.dimension, snap.index) == (0.5, 10, dimension, 1),
          f"{dimension}D attributes")
    check(len(snap) == n and snap["position"].shape == (n, 3), f"{dimension}D position shape")
    check(snap.coordinates.shape == (n, dimension), f"{dimension}D coordinates")
    check(np.all(snap["position"][:, dimension:] == 0.0), f"{dimension}D zero padding")
    # The writer evaluates the same formula in C++; libm and numpy exp may differ in the last
    # bit, so allow a few ulps.
    expected = 1.0 + np.exp(-np.sum((snap.coordinates - 0.5) ** 2, axis=1) / WIDTH**2)
    check(np.allclose(snap["pressure"], expected, rtol=1e-14, atol=0), f"{dimension}D pressure values")
    check(np.array_equal(snap["id"], np.arange(n)), f"{dimension}D ids")
    check(snap["id"].dtype == np.int64 and snap["material"].dtype == np.int32, f"{dimension}D dtypes")
    check(np.array_equal(snap["density"], 1.0 / snap["specific_volume"]), f"{dimension}D density")
    check(set(snap.keys()) == {"position", "id", "mass", "velocity", "pressure", "density",
                               "specific_volume", "internal_energy", "material", "order_used"},
          f"{dimension}D field names")
    meta = snap.metadata
    check(meta["problem_text"] == f"# sample\n[problem]\ndimension = {dimension}\n", f"{dimension}D problem text")
    check(meta["problem_path"] == "sample.toml" and meta["scheme_parameters"] == {"cfl": "0.5"},
          f"{dimension}D metadata")
    check("hdf5" in meta["library_versions"], f"{dimension}D library versions")

    code, out, err = call(lpm_snapshot.main, directory)
    check(code == 0 and "particles" in out and "snapshot_00001.h5" in out, f"{dimension}D summary: {err}")

with tempfile.TemporaryDirectory() as tmp:
    tmp = pathlib.Path(tmp)
    shutil.copy(samples / "1d" / "snapshot_00000.h5", tmp / "snapshot_00000.h5")
    (tmp / "snapshot_00001.h5.tmp").write_bytes(b"truncated")
    check([p.name for p in lpm_snapshot.list_snapshots(tmp)] == ["snapshot_00000.h5"], "temporaries skipped")

    plots = [
        ("1d", ["--reference", samples / "1d" / "reference.csv"]),
        ("1d", ["--field", "velocity_x"]),
        ("2d", ["--field", "density"]),
        ("2d", ["--profile", "--axis", "y"]),
        ("3d", ["--field", "velocity"]),
        ("3d", ["--slice-at", "0.1", "--field", "order_used"]),
    ]
    for k, (case, options) in enumerate(plots):
        output = tmp / f"plot_{k}.png"
        code, _, err = call(plot_snapshot.main, samples / case, "--output", output, *options)
        check(code == 0 and is_png(output), f"plot {case} {options}: {err}")

    code, _, err = call(plot_snapshot.main, samples / "1d" / "snapshot_00000.h5", "--field", "nope",
                        "--output", tmp / "never.png")
    check(code == 1 and "no field 'nope'" in err and not (tmp / "never.png").exists(),
          "unknown field is reported")
    code, _, err = call(plot_snapshot.main, samples / "1d", "--axis", "y", "--output", tmp / "never.png")
    check(code == 1 and "axis y" in err, "missing axis is reported")

    # As a command, with the default output name beside the snapshot.
    shutil.copy(samples / "2d" / "snapshot_00001.h5", tmp / "snapshot_00001.h5")
    result = run(scripts / "plot_snapshot.py", tmp / "snapshot_00001.h5")
    check(result.returncode == 0 and is_png(tmp / "snapshot_00001.pressure.png"),
          f"plot command, default output name: {result.stderr}")

print(f"{len(failures)} failures")
sys.exit(1 if failures else 0)
