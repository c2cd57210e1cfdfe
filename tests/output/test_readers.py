"""Real clients read the XDMF series: every time, every particle, every field as in the HDF5 files.

    /usr/bin/python3 test_readers.py meshio SERIES_DIR...   (meshio's TimeSeriesReader)
    pvpython test_readers.py paraview SERIES_DIR...        (ParaView's Xdmf3 reader)

Each SERIES_DIR holds snapshot_*.h5 and snapshots.xmf. The values must be equal, not close: both
clients read the same HDF5 datasets the snapshot holds. Exit 0 when all agree, 1 with the first
difference otherwise.
"""
import glob
import os
import sys

import h5py
import numpy as np


def snapshots(directory):
    """(time, {name: array}) of every snapshot file, in index order, positions as 'position'."""
    out = []
    for path in sorted(glob.glob(os.path.join(directory, "snapshot_*.h5"))):
        with h5py.File(path, "r") as f:
            out.append((float(f.attrs["time"]), {k: f["particles"][k][()] for k in f["particles"]}))
    return out


def read_meshio(xmf):
    """(time, points, {name: array}) per step of meshio's time-series reader."""
    import meshio

    steps = []
    with meshio.xdmf.TimeSeriesReader(xmf) as reader:
        points, cells = reader.read_points_cells()
        if len(cells) != 1 or cells[0].type != "vertex" or len(cells[0].data) != len(points):
            raise AssertionError(f"{xmf}: expected one vertex cell per particle, got {cells}")
        for k in range(reader.num_steps):
            t, point_data, _ = reader.read_data(k)
            # The reader keeps the first grid's geometry; the positions of step k are an attribute.
            steps.append((t, point_data["position"], point_data))
    return steps


def read_paraview(xmf):
    """(time, points, {name: array}) per time step of ParaView's reader."""
    from paraview import simple, servermanager
    from vtkmodules.util.numpy_support import vtk_to_numpy

    reader = simple.OpenDataFile(xmf)
    if reader is None:
        raise AssertionError(f"{xmf}: ParaView found no reader")
    steps = []
    for t in reader.TimestepValues:
        reader.UpdatePipeline(t)
        data = servermanager.Fetch(reader)
        arrays = data.GetPointData()
        # Copies: vtk_to_numpy views the reader's buffers, which the next time step reuses.
        fields = {arrays.GetArrayName(i): np.array(vtk_to_numpy(arrays.GetArray(i)))
                  for i in range(arrays.GetNumberOfArrays())}
        points = np.array(vtk_to_numpy(data.GetPoints().GetData())) if data.GetNumberOfPoints() else np.zeros((0, 3))
        if data.GetNumberOfCells() != data.GetNumberOfPoints():
            raise AssertionError(f"{xmf} t = {t}: {data.GetNumberOfCells()} cells for {data.GetNumberOfPoints()} points")
        steps.append((float(t), points, fields))
    return steps


def compare(directory, read):
    xmf = os.path.join(directory, "snapshots.xmf")
    want = snapshots(directory)
    got = read(xmf)
    if len(got) != len(want):
        raise AssertionError(f"{xmf}: {len(got)} steps read, {len(want)} snapshot files")
    for k, ((t_want, fields), (t_got, points, got_fields)) in enumerate(zip(want, got)):
        where = f"{xmf} step {k}"
        if t_got != t_want:
            raise AssertionError(f"{where}: time {t_got!r}, file says {t_want!r}")
        if not np.array_equal(points, fields["position"]):
            raise AssertionError(f"{where}: positions differ ({points.shape} against {fields['position'].shape})")
        for name, values in fields.items():
            if name not in got_fields:
                raise AssertionError(f"{where}: field {name} missing (read: {sorted(got_fields)})")
            if not np.array_equal(np.asarray(got_fields[name]).reshape(values.shape), values):
                raise AssertionError(f"{where}: field {name} differs")
    return len(want)


def main():
    client, directories = sys.argv[1], sys.argv[2:]
    read = {"meshio": read_meshio, "paraview": read_paraview}[client]
    for d in directories:
        try:
            steps = compare(d, read)
        except AssertionError as e:
            print(f"FAIL ({client}): {e}")
            return 1
        print(f"ok ({client}): {d}, {steps} steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
