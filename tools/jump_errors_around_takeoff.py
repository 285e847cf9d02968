#!/usr/bin/python3
"""The smoothed estimate against the simulator's truth around each true take-off.

For a filtered simulated recording (`jumptrack sim jump`, then `jumptrack filter` with
`--set 'log.estimate_detail="full"'`), prints every STEP seconds from BEFORE_S before to AFTER_S
after each take-off of `truth_jump`: the attitude error (degrees, the angle of q_est^-1 q_true) and
the vertical velocity error (m/s, estimate - truth). docs/jumps.md#every-type-and-mount uses it for
the leg mounts at 100 Hz.

  tools/jump_errors_around_takeoff.py REC.db [--before-s 0.4] [--after-s 0.2] [--step-s 0.02]
"""
import argparse
import sqlite3
import sys

import numpy as np


def quat_mul(a, b):
    w1, x1, y1, z1 = a.T
    w2, x2, y2, z2 = b.T
    return np.stack([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2], 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording")
    ap.add_argument("--before-s", type=float, default=0.4)
    ap.add_argument("--after-s", type=float, default=0.2)
    ap.add_argument("--step-s", type=float, default=0.02)
    a = ap.parse_args()
    db = sqlite3.connect(f"file:{a.recording}?mode=ro", uri=True)
    tables = {r[0] for r in db.execute("select name from sqlite_master where type = 'table'")}
    if "truth_jump" not in tables or "smoothed" not in tables:
        sys.exit(f"{a.recording}: needs tables truth_jump and smoothed (a simulated jump recording "
                 "filtered by `jumptrack filter`)")
    if db.execute("select count(*) from smoothed").fetchone()[0] == 0:
        sys.exit(f"{a.recording}: table smoothed is empty: filter with "
                 "--set 'log.estimate_detail=\"full\"' (the packed rows are not read here)")
    for (k, to_ns) in enumerate(db.execute("select time_ns from truth_jump order by time_ns").fetchall()):
        to_ns = to_ns[0]
        rows = np.array(db.execute(
            "select t.time_ns, t.q_w, t.q_x, t.q_y, t.q_z, s.q_w, s.q_x, s.q_y, s.q_z, t.vel_z_mps, "
            "s.vel_z_mps from truth t join smoothed s using (time_ns) where t.time_ns between ? and ? "
            "order by t.time_ns", (to_ns - int(a.before_s * 1e9), to_ns + int(a.after_s * 1e9))).fetchall())
        if len(rows) == 0:
            continue
        t_s = (rows[:, 0] - to_ns) * 1e-9
        err = quat_mul(rows[:, 5:9] * np.array([1.0, -1.0, -1.0, -1.0]), rows[:, 1:5])
        angle_deg = 2.0 * np.degrees(np.arcsin(np.clip(np.linalg.norm(err[:, 1:], axis=1), 0.0, 1.0)))
        dv = rows[:, 10] - rows[:, 9]
        print(f"true jump {k}: take-off {to_ns * 1e-9:.3f} s; t - take-off (s), attitude error (deg), "
              "v_z error (m/s)")
        next_t = -a.before_s
        for i in range(len(t_s)):
            if t_s[i] + 1e-9 >= next_t:
                print(f"  {t_s[i]:+.3f}  {angle_deg[i]:6.3f}  {dv[i]:+.4f}")
                next_t += a.step_s


if __name__ == "__main__":
    main()
