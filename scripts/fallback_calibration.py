#!/usr/bin/python3
"""fallback_calibration.py FALLBACK_CSV [OBJECT ...]: refits the screen calibration of the
transfer fallback (acoustics/radiation_estimate.cpp, kEdgeScale, kDriftDbPerKa, kOffsetDb) from
the CSV `shellsound validate fallback` writes, on the rows of the objects named (default: all).

The fit: the uncalibrated estimate's power error e = power_error_db - calibration_db, and
constants (b, g, o) minimising a robust (soft-L1, 1 dB scale) sum of
  e + 10 log10(x²/(1+x²)) + g min(ka, 12) + o,   x = b ka.
Prints the constants and the calibrated error's median, 10th and 90th percentiles."""
import csv
import sys

import numpy as np
from scipy.optimize import least_squares

rows = list(csv.DictReader(open(sys.argv[1])))
objects = sys.argv[2:]
if objects:
    rows = [r for r in rows if r["object"] in objects]
if not rows:
    sys.exit("no rows to fit")
ka = np.array([float(r["ka"]) for r in rows])
raw = np.array([float(r["power_error_db"]) - float(r["calibration_db"]) for r in rows])


def calibration(p, ka):
    b, g, o = p
    x = b * ka
    return 10 * np.log10(x * x / (1 + x * x)) + g * np.minimum(ka, 12) + o


fit = least_squares(lambda p: raw + calibration(p, ka), [0.42, 0.0, 0.0], loss="soft_l1")
e = raw + calibration(fit.x, ka)
print(f"kEdgeScale = {fit.x[0]:.4g}, kDriftDbPerKa = {fit.x[1]:.4g}, kOffsetDb = {fit.x[2]:.4g}")
print(f"{len(rows)} modes: calibrated power error median {np.median(e):+.2f} dB, "
      f"10th percentile {np.percentile(e, 10):+.2f}, 90th {np.percentile(e, 90):+.2f}")
