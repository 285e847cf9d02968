#!/usr/bin/python3
"""Test helper (tests/cli/plots_test.sh): writes `jump` and `truth_jump` rows into a filtered
simulated recording, made from its truth table, so that tools/plot_jumps.py can be tested before
a jump detector writes them.

    jump_rows_from_truth.py REC.db [--height-offset-m D] [--no-truth-jump]

Events from the truth (docs/simulator.md "jump"): flight = a run of samples with truth accel_z
= -g (exact in the simulator), at least 0.1 s long; take-off = its first sample, landing = the
first sample after it; start = the last at_rest sample before the take-off; lowest = the lowest
z between start and take-off; end = the first at_rest sample after the landing. Metrics as in
rows.hpp JumpRow. `truth_jump` gets them exactly (sigmas NULL); `jump` gets them with
--height-offset-m added to the three heights and sigma 5 mm (so a plot of the two differs by a
known amount), unless the table already has rows. Prints one line per jump.
"""
import argparse
import sqlite3

import numpy as np

p = argparse.ArgumentParser()
p.add_argument("recording")
p.add_argument("--height-offset-m", type=float, default=0.0)
p.add_argument("--no-truth-jump", action="store_true")
a = p.parse_args()
con = sqlite3.connect(a.recording)
g = float(dict(con.execute("SELECT key, value FROM meta"))["gravity_mps2"])
rows = con.execute("SELECT time_ns, pos_x_m, pos_y_m, pos_z_m, vel_z_mps, accel_z_mps2, at_rest "
                   "FROM truth ORDER BY time_ns").fetchall()
t = np.array([r[0] for r in rows], dtype=np.int64)
px, py, z, vz, az = (np.array([r[i] for r in rows], dtype=float) for i in range(1, 6))
rest = np.array([r[6] for r in rows], dtype=bool)
dt_s = float(np.median(np.diff(t))) * 1e-9
free = np.abs(az + g) < 1e-9
edges = np.flatnonzero(np.diff(np.concatenate([[0], free.astype(int), [0]])))
cols = [r[1] for r in con.execute("PRAGMA table_info(jump)")]
jumps = []
for k, (i0, i1) in enumerate(zip(edges[::2], edges[1::2])):  # free fall on samples [i0, i1)
    if (i1 - i0) * dt_s < 0.1:
        continue
    i_to, i_ld = i0 - 1, i1  # last sample on the ground, first one on the ground again
    i_st = int(np.flatnonzero(rest[:i_to])[-1])
    i_low = i_st + int(np.argmin(z[i_st:i_to + 1]))
    i_end = i_ld + int(np.flatnonzero(rest[i_ld:])[0])
    stand = float(np.mean(z[max(0, i_st - int(0.5 / dt_s)):i_st + 1]))
    flight = (t[i_ld] - t[i_to]) * 1e-9
    v = vz[i_to]
    j = dict(time_ns=int(t[i_to]), landing_ns=int(t[i_ld]), start_ns=int(t[i_st]),
             lowest_ns=int(t[i_low]), end_ns=int(t[i_end]), jump_id=len(jumps) + 1, kind="cmj",
             flight_time_s=flight, height_flight_m=g * flight ** 2 / 8,
             height_velocity_m=v * v / (2 * g), apex_rise_m=float(np.max(z[i_to:i_ld])) - stand,
             takeoff_velocity_mps=v, countermovement_depth_m=stand - z[i_low],
             peak_landing_accel_mps2=float(np.max(np.abs(az[i_ld:i_end] + g))),
             horizontal_displacement_m=float(np.hypot(px[i_ld] - px[i_to], py[i_ld] - py[i_to])),
             landing_saturated=0, smoothed=1)
    jumps.append(j)


def insert(tab, j):
    con.execute(f"INSERT INTO {tab} ({', '.join(j)}) VALUES ({', '.join('?' * len(j))})",
                list(j.values()))


if not a.no_truth_jump:
    con.execute("DELETE FROM truth_jump")
    for j in jumps:
        insert("truth_jump", j)
if con.execute("SELECT count(*) FROM jump").fetchone()[0] == 0:
    for j in jumps:
        d = dict(j)
        for c in ("height_flight_m", "height_velocity_m", "apex_rise_m"):
            d[c] += a.height_offset_m
        for c in cols:
            if c.startswith("sigma_") and c[6:] in d:
                d[c] = 0.005 if c.endswith("_m") else 0.002
        insert("jump", d)
con.commit()
for j in jumps:
    print(f"jump {j['jump_id']}: take-off {j['time_ns'] * 1e-9:.3f} s, flight {j['flight_time_s']:.3f} s, "
          f"apex rise {j['apex_rise_m']:.4f} m, v²/2g {j['height_velocity_m']:.4f} m")
