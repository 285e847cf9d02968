#!/usr/bin/python3
"""Position error relative to the start of each movement segment, forward vs smoothed.

  tools/segment_relative_error.py FILTERED.db

For every row of the `segment` table: p(t) - p(segment start) of the estimate and of the
smoothed estimate against the same difference of the truth, RMS over the segment's samples.
This is the part of the position error a smoother can act on (docs/accuracy.md).
"""
import sqlite3
import sys

import numpy as np
import os  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from jt_recording import open_decoded  # noqa: E402  estimate / smoothed from either store


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    con = open_decoded(sys.argv[1])
    tr = np.array(con.execute("select time_ns, pos_x_m, pos_y_m, pos_z_m from truth order by time_ns").fetchall())
    es = np.array(con.execute("select time_ns, pos_x_m, pos_y_m, pos_z_m from estimate order by time_ns").fetchall())
    if len(tr) != len(es) or len(tr) == 0:
        sys.exit("%s: needs one truth row per estimate (a filtered simulator recording)" % sys.argv[1])
    sm = {int(r[0]): r[1:] for r in con.execute("select time_ns, pos_x_m, pos_y_m, pos_z_m from smoothed")}
    segs = con.execute("select time_ns, end_ns from segment where smoothed = 1 order by time_ns").fetchall()
    index = {int(t): i for i, t in enumerate(es[:, 0])}
    fwd, smo = [], []
    for a, b in segs:
        ia, ib = index[a], index[b]
        truth = tr[ia:ib + 1, 1:] - tr[ia, 1:]
        est = es[ia:ib + 1, 1:] - es[ia, 1:]
        s = np.array([sm[int(t)] for t in es[ia:ib + 1, 0]])
        s = s - s[0]
        fwd.append(np.sum((est - truth) ** 2, axis=1))
        smo.append(np.sum((s - truth) ** 2, axis=1))
        print("segment %6.2f-%6.2f s: forward %.4f m, smoothed %.4f m RMS" %
              (a * 1e-9 - tr[0, 0] * 1e-9, b * 1e-9 - tr[0, 0] * 1e-9, np.sqrt(fwd[-1].mean()), np.sqrt(smo[-1].mean())))
    if not segs:
        sys.exit("%s: no smoothed segments" % sys.argv[1])
    f, s = np.sqrt(np.concatenate(fwd).mean()), np.sqrt(np.concatenate(smo).mean())
    print("all segments: forward %.4f m, smoothed %.4f m RMS, ratio %.2f" % (f, s, f / s))


if __name__ == "__main__":
    main()
