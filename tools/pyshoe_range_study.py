#!/usr/bin/python3
"""How close the shared PyShoe trials come to the sensor's range (issue 16: "clipped axes").

The LORD MicroStrain 3DM-GX5-25 measures specific force up to +/-8 g (78.45 m/s^2 at standard
gravity) in its default range. For each trial: the largest |reading| of each accelerometer axis,
the axis samples at or above 70 and 75 m/s^2, the longest run of consecutive samples at or above
75 m/s^2 on one axis (a clipped axis holds its limit for several samples), the largest |w| of
each gyroscope axis and the longest run at or above RATE_CLIP (configs/pyshoe.toml's
filter.motion.rate_clip_radps). Then, over all trials, the histogram of |w| per gyroscope axis
in 0.1 rad/s bins from 7 to 10 rad/s: a clipped axis piles up below its limit instead of tailing
off. Last, how far beyond the clip the rate went while clipped, from the readings alone (no
truth): for every run of 2 or more samples at or above RATE_CLIP on one axis, a parabola through
the 4 samples before and the 4 after the run (|w|, least squares; runs too near either end or
whose parabola does not peak are left out), and its excess over the readings in the run. The RMS
of that excess is what configs/pyshoe.toml's rate_clip_sigma_radps is set to (issue 16,
docs/accuracy.md#the-gyroscopes-range). Prints one line per trial, the histogram, the excess
line and a total line.

  tools/pyshoe_range_study.py        (a few seconds; reads the CSVs only, no build needed)

Data: JT_SHARED_DATA_DIR, /work/shared/data or ../shared/data; missing data is a skip (exit 0).
"""
import glob
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from loocv_common import data_dir  # noqa: E402

NEAR_MPS2 = 70.0
AT_MPS2 = 75.0
RATE_CLIP = 9.0


def longest_run(mask):
    """The longest run of True in a 1-D boolean array."""
    best = run = 0
    for v in mask:
        run = run + 1 if v else 0
        best = max(best, run)
    return best


def clipped_excess(w_abs, out):
    """Appends the parabola-extrapolated excess over the readings of each clipped run of one axis
    (|w| >= RATE_CLIP for 2+ samples, 4 unclipped-side samples each way); returns the run count."""
    n = len(w_abs)
    clipped = w_abs >= RATE_CLIP
    runs = 0
    k = 0
    while k < n:
        if not clipped[k]:
            k += 1
            continue
        start = k
        while k < n and clipped[k]:
            k += 1
        if k - start < 2 or start < 4 or k + 4 > n:
            continue
        flank = np.r_[start - 4:start, k:k + 4]
        c = np.polyfit(flank.astype(float), w_abs[flank], 2)
        if c[0] >= 0.0:  # no peak: not a clipped bell
            continue
        inside = np.arange(start, k)
        out.extend((np.polyval(c, inside.astype(float)) - w_abs[inside]).tolist())
        runs += 1
    return runs


def main():
    d = data_dir("pyshoe_vicon_foot")
    if d is None:
        print("pyshoe_range_study: ../shared/data/pyshoe_vicon_foot not found: skipped")
        return 0
    files = sorted(f for f in glob.glob(os.path.join(d, "*.csv"))
                   if not os.path.basename(f).startswith("trials_summary"))
    print("trial | max |a| x y z (m/s^2) | axis samples >= %g | >= %g | longest run >= %g | "
          "max |w| x y z (rad/s) | longest run |w| >= %g | samples" % (NEAR_MPS2, AT_MPS2, AT_MPS2,
                                                                    RATE_CLIP))
    edges = np.arange(70, 101) / 10.0
    hist = np.zeros((3, len(edges) - 1), dtype=int)
    excess = []  # rad/s, one per clipped sample of the runs that qualify
    n_runs = 0
    tot_near = tot_at = tot_axis = 0
    worst_run = 0
    worst_a = 0.0
    for f in files:
        with open(f) as fh:
            header = fh.readline().strip().split(",")
        cols = [header.index(c) for c in ("acc_x_mps2", "acc_y_mps2", "acc_z_mps2",
                                          "gyro_x_radps", "gyro_y_radps", "gyro_z_radps")]
        x = np.loadtxt(f, delimiter=",", skiprows=1, usecols=cols)
        a = np.abs(x[:, :3])
        w = np.abs(x[:, 3:])
        for i in range(3):
            hist[i] += np.histogram(w[:, i], bins=edges)[0]
        w_run = max(longest_run(w[:, i] >= RATE_CLIP) for i in range(3))
        for i in range(3):
            n_runs += clipped_excess(w[:, i], excess)
        near = int((a >= NEAR_MPS2).sum())
        at = int((a >= AT_MPS2).sum())
        run = max(longest_run(a[:, i] >= AT_MPS2) for i in range(3))
        tot_near += near
        tot_at += at
        tot_axis += a.size
        worst_run = max(worst_run, run)
        worst_a = max(worst_a, float(a.max()))
        print("%s | %.1f %.1f %.1f | %d | %d | %d | %.2f %.2f %.2f | %d | %d" % (
            os.path.basename(f)[:-4], *a.max(axis=0), near, at, run, *w.max(axis=0), w_run,
            len(x)))
    print("|w| samples per 0.1 rad/s bin, all trials; bins from: " +
          " ".join("%.1f" % e for e in edges[:-1]))
    for i, axis in enumerate("xyz"):
        print("  %s: %s" % (axis, " ".join(str(v) for v in hist[i])))
    ex = np.array(excess)
    print("clip_excess: rate_clip_radps=%g runs=%d samples=%d rms_radps=%.2f median_radps=%.2f "
          "p90_radps=%.2f" % (RATE_CLIP, n_runs, len(ex), np.sqrt(np.mean(ex ** 2)),
                              np.median(ex), np.percentile(ex, 90)))
    print("range_study: trials=%d axis_samples=%d max_abs_accel_mps2=%.2f at_or_above_%g=%d "
          "at_or_above_%g=%d longest_run=%d" % (len(files), tot_axis, worst_a, NEAR_MPS2, tot_near,
                                                AT_MPS2, tot_at, worst_run))
    return 0


if __name__ == "__main__":
    sys.exit(main())
