#!/usr/bin/python3
"""What the belt recording's own samples say about its jump, without the filter (issue 15).

A plain strapdown from quiet standing: the attitude from the mean specific force of the standing
window (gyro bias = the window's mean rate), then the gyro integrated (rotation vector per
sample) and the specific force rotated to the vertical, minus its standing magnitude, integrated
by the trapezoid rule from the end of the window. No bias, sensitivity or filter state is
estimated: if the samples hold the take-off velocity that the flight time implies (g·T/2), this
finds it; if the push's recorded specific force does not, no filter can.

Prints the vertical velocity and height at the take-off and landing instants of the detector
(jumptrack jumps), the flight's mean vertical acceleration, and the landing height against the
take-off height (a body lands within a few cm of where it took off).

  tools/belt_strapdown.py [CSV] [--stand T0 T1] [--takeoff T] [--landing T] [--gyro-scale K]

Defaults: ../shared/data/jump_belt_imu_mcginnis/example_cmj.csv, standing 80.5-81.0 s, take-off
82.287 s and landing 82.613 s (`jumptrack jumps` on configs/body-worn.toml), gyro scale 1.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from loocv_common import data_dir  # noqa: E402


def skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def rotvec_to_matrix(phi):
    th = np.linalg.norm(phi)
    k = skew(phi)
    if th < 1e-12:
        return np.eye(3) + k
    return np.eye(3) + np.sin(th) / th * k + (1.0 - np.cos(th)) / th**2 * k @ k


def level_from(f):
    """R (sensor -> level) that turns the standing specific force f onto +z."""
    u = f / np.linalg.norm(f)
    z = np.array([0.0, 0.0, 1.0])
    c = np.cross(u, z)
    s, cc = np.linalg.norm(c), float(u @ z)
    if s < 1e-12:
        return np.eye(3)
    k = skew(c)
    return np.eye(3) + k + k @ k * ((1.0 - cc) / s**2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("csv", nargs="?")
    ap.add_argument("--stand", nargs=2, type=float, default=[80.5, 81.0], metavar=("T0", "T1"))
    ap.add_argument("--takeoff", type=float, default=82.287)
    ap.add_argument("--landing", type=float, default=82.613)
    ap.add_argument("--gyro-scale", type=float, default=1.0)
    a = ap.parse_args()
    path = a.csv
    if path is None:
        d = data_dir("jump_belt_imu_mcginnis")
        if d is None:
            print("belt_strapdown.py: no shared data (jump_belt_imu_mcginnis): skipped")
            return 0
        path = os.path.join(d, "example_cmj.csv")
    m = np.loadtxt(path, delimiter=",", skiprows=1)
    t, f, w = m[:, 0], m[:, 1:4], m[:, 4:7] * a.gyro_scale
    stand = (t >= a.stand[0]) & (t < a.stand[1])
    if stand.sum() < 10:
        sys.exit("belt_strapdown.py: fewer than 10 samples in the standing window %s" % a.stand)
    bias_w, f0 = w[stand].mean(0), f[stand].mean(0)
    g = np.linalg.norm(f0)
    R = level_from(f0)
    i = int(np.nonzero(stand)[0][-1])
    v = np.zeros(3)
    z = 0.0
    rows = []
    while i + 1 < len(t) and t[i] < a.landing + 0.05:
        dt = t[i + 1] - t[i]
        a0 = R @ f[i] - [0.0, 0.0, g]
        R = R @ rotvec_to_matrix((w[i] - bias_w) * dt)
        a1 = R @ f[i + 1] - [0.0, 0.0, g]
        v_new = v + 0.5 * (a0 + a1) * dt
        z += 0.5 * (v[2] + v_new[2]) * dt
        v = v_new
        i += 1
        rows.append((t[i], v[2], z))
    r = np.array(rows)

    def at(tt):
        return r[min(np.searchsorted(r[:, 0], tt), len(r) - 1)]

    to, la = at(a.takeoff), at(a.landing)
    flight = a.landing - a.takeoff
    peak = r[r[:, 0] <= a.takeoff][:, 1].max()
    print("standing %.2f-%.2f s: |f| %.4f m/s^2, gyro bias %s rad/s" % (
        a.stand[0], a.stand[1], g, np.array2string(bias_w, precision=4)))
    print("flight %.3f s: g*T/2 = %.2f m/s (height %.1f cm)" % (flight, g * flight / 2.0,
                                                              100.0 * g * flight**2 / 8.0))
    print("strapdown: peak v_z before take-off %.2f m/s; at take-off v_z %.2f m/s (height %.1f cm); "
          "at landing v_z %.2f m/s" % (peak, to[1], 100.0 * max(to[1], 0.0)**2 / (2.0 * g), la[1]))
    print("strapdown: flight's mean vertical acceleration %.2f m/s^2; landing %.1f cm %s the take-off"
          % ((la[1] - to[1]) / flight, 100.0 * abs(la[2] - to[2]),
             "below" if la[2] < to[2] else "above"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
