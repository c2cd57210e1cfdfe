#!/usr/bin/python3
"""A full disk (issue 18): runs into a small tmpfs, filled at several levels, end with exit 1 and
one message naming the file that could not be written, never a crash; no temporary file is left
and the files written before stay whole (readable HDF5, a valid XDMF). The tmpfs is mounted in a
private mount namespace (unshare -rm, root or unprivileged user namespaces); where that is not
allowed the test says so and is skipped (exit code 77, CTest's SKIP_RETURN_CODE)."""
import os
import subprocess
import sys
import xml.dom.minidom

import h5py

if sys.argv[1] == "--inspect":  # run inside the namespace: are the files there whole?
    d = sys.argv[2]
    for f in sorted(os.listdir(d)) if os.path.isdir(d) else []:
        path = os.path.join(d, f)
        if f.endswith(".h5"):
            with h5py.File(path) as h5:
                assert "particles/position" in h5, f
        elif f.endswith(".xmf"):
            xml.dom.minidom.parse(path)
    print("whole")
    sys.exit(0)

lpm, root = sys.argv[1], sys.argv[2]
mount = "/tmp/lpm-disk-full"
os.makedirs(mount, exist_ok=True)
probe = subprocess.run(["unshare", "-rm", "sh", "-c", f"mount -t tmpfs -o size=64k tmpfs {mount}"],
                       capture_output=True, text=True)
if probe.returncode != 0:
    print(f"SKIP: cannot mount a tmpfs in a private namespace here ({probe.stderr.strip()})")
    sys.exit(77)

failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL:", what)


problem = os.path.join(root, "problems", "sod_2d.toml")
# Sizes from too small for the first snapshot to enough for everything, with and without
# checkpoints (every 20 steps; a checkpoint and its replacement need twice its size): the disk
# fills at the first snapshot, a later one, the XDMF index, a checkpoint.
full_at = set()
for kib, every in ((40, 0), (150, 0), (250, 0), (360, 0), (120, 20), (300, 20), (500, 20), (900, 20)):
    script = (f"mount -t tmpfs -o size={kib}k tmpfs {mount} && "
              f"{lpm} run {problem} --set particles.spacing=0.01 --set output.checkpoint_every={every} "
              f"--output {mount}/out > {mount}/../lpm-disk-full.log 2>&1; echo $? > /tmp/lpm-disk-full.rc; "
              f"ls -A {mount}/out > /tmp/lpm-disk-full.ls 2>/dev/null; "
              f"{sys.executable} {__file__} --inspect {mount}/out > /tmp/lpm-disk-full.inspect 2>&1")
    subprocess.run(["unshare", "-rm", "sh", "-c", script], env=dict(os.environ, OMP_NUM_THREADS="1"))
    rc = int(open("/tmp/lpm-disk-full.rc").read())
    log = open("/tmp/lpm-disk-full.log").read()
    files = open("/tmp/lpm-disk-full.ls").read().split()
    inspect = open("/tmp/lpm-disk-full.inspect").read()
    print(f"{kib} KiB: exit {rc}, {len(files)} files; {log.strip().splitlines()[-1][:160] if log.strip() else ''}")
    check(rc in (0, 1), f"{kib} KiB: exit 0 or 1, never a crash (got {rc})")
    if rc == 1:
        check("No space left on device" in log and log.count("lpm: error:") == 1,
              f"{kib} KiB: one message naming the full disk ({log[-300:]})")
        full_at.add(log.strip().splitlines()[-1].split("/")[-1].split('"')[0])
    check(not any(f.endswith(".tmp") for f in files), f"{kib} KiB: no temporary file left ({files})")
    check(inspect.strip().endswith("whole"), f"{kib} KiB: the files written are whole ({inspect[-300:]})")
check(len(full_at) >= 3, f"the disk filled at several different files ({full_at})")
print(f"checks: {len(failures)} failed")
sys.exit(1 if failures else 0)
