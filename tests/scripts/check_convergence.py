#!/usr/bin/python3
"""Checks the CSV that scripts/convergence.py wrote for the sound-wave ladder (upwind and
beam_warming at N = 50, 100, 200), and its order computation on made-up errors.
Usage: check_convergence.py CONVERGENCE_CSV SCRIPTS_DIR."""

import csv
import math
import pathlib
import sys

csv_path = pathlib.Path(sys.argv[1])
sys.path.insert(0, sys.argv[2])
import convergence  # noqa: E402

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print(f"FAIL: {what}")


# Exact power laws give their exponent, and a missing error gives no order either side of it.
orders = convergence.observed_orders([50, 100, 200, 400], [3.0 * 50**-2, 3.0 * 100**-2, None, 7e-3 * 400**-1])
check(orders[0] is None and abs(orders[1] - 2.0) < 1e-12 and orders[2] is None and orders[3] is None,
      f"orders of a power law with a gap: {orders}")
orders = convergence.observed_orders([300, 600, 1800], [2e-3, 1e-3, 1e-3 / 3])
check(all(abs(p - 1.0) < 1e-12 for p in orders[1:]), f"orders of N^-1 on an uneven ladder: {orders}")

with open(csv_path, newline="") as f:
    rows = list(csv.DictReader(f))
expected = [(m, n) for m in ("upwind", "beam_warming") for n in (50, 100, 200)]
check([(r["method"], int(r["particles"])) for r in rows] == expected,
      f"rows are {[(r['method'], r['particles']) for r in rows]}, expected {expected}")
check(all(r["status"] == "ok" and r["field"] == "pressure" and r["norm"] == "L1" for r in rows),
      "every run ok, pressure L1")
check(all(abs(float(r["spacing"]) - 1.0 / int(r["particles"])) < 1e-15 for r in rows),
      "spacing = domain length 1 / N")

# Thresholds: on the smooth linear wave beam_warming measures 2.007 and 2.005 and upwind 0.964 and
# 0.983 (still approaching 1 at these coarse N); 1.8 and 0.8 leave room for that drift but fail a
# scheme that lost an order (a 1.5x larger finest beam_warming error gives 1.42 and fails).
minimum_order = {"upwind": 0.8, "beam_warming": 1.8}
for method, minimum in minimum_order.items():
    ladder = [r for r in rows if r["method"] == method]
    if len(ladder) != 3:
        continue
    errors = [float(r["error"]) for r in ladder]
    check(ladder[0]["order"] == "", f"{method}: no order on the coarsest row")
    for coarse, fine, e0, e1 in zip(ladder, ladder[1:], errors, errors[1:]):
        order = float(fine["order"])
        expected_order = math.log(e0 / e1) / math.log(int(fine["particles"]) / int(coarse["particles"]))
        check(abs(order - expected_order) < 1e-9, f"{method} N={fine['particles']}: order column matches errors")
        check(order > minimum, f"{method} N={fine['particles']}: observed order {order:.3f} > {minimum}")
        print(f"{method} N={fine['particles']}: error {e1:.4e}, observed order {order:.3f}")

png = csv_path.with_name("convergence.png")
check(png.is_file() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", f"{png} is a PNG")

if failures:
    print(f"{len(failures)} check(s) failed")
    sys.exit(1)
print("all convergence checks passed")
