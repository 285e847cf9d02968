#!/usr/bin/python3
"""How much can an RTS smoother reduce position error between two rests?

A 1-D double integrator (position, velocity) driven by white accelerometer noise, position and
velocity known at the start (rest), a movement of T seconds, then a rest with hard v = 0 updates.
This is the best case for a zero-velocity-aided filter whose errors come from sensor noise only
(calibration exact), and it prints the forward and smoothed position error (1 sigma, RMS over the
movement and the rest) and their ratio. The ratio does not depend on the noise level: both scale
with it. See docs/accuracy.md ("How much smoothing can gain").

  tools/smoother_bound.py [--noise-density Q] [--movement-s T] [--rest-s R] [--rate-hz F]
"""
import argparse

import numpy as np


def bound(q, movement_s, rest_s, rate_hz):
    dt = 1.0 / rate_hz
    F = np.array([[1.0, dt], [0.0, 1.0]])
    Q = q * q * np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]])
    H = np.array([[0.0, 1.0]])
    P = np.zeros((2, 2))
    P_pred, P_filt = [], []
    n_move, n_rest = int(round(movement_s * rate_hz)), int(round(rest_s * rate_hz))
    for k in range(n_move + n_rest):
        P = F @ P @ F.T + Q
        P_pred.append(P.copy())
        if k >= n_move:  # zero-velocity update, nearly hard
            K = P @ H.T / (H @ P @ H.T + 1e-10)
            P = (np.eye(2) - K @ H) @ P
        P_filt.append(P.copy())
    P_smooth = [None] * len(P_filt)
    P_smooth[-1] = P_filt[-1]
    for k in range(len(P_filt) - 2, -1, -1):
        C = P_filt[k] @ F.T @ np.linalg.pinv(P_pred[k + 1])
        P_smooth[k] = P_filt[k] + C @ (P_smooth[k + 1] - P_pred[k + 1]) @ C.T
    forward = np.sqrt(np.mean([p[0, 0] for p in P_filt]))
    smoothed = np.sqrt(np.mean([p[0, 0] for p in P_smooth]))
    return forward, smoothed, np.sqrt(P_filt[-1][0, 0])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--noise-density", type=float, default=0.0014,
                    help="accelerometer white noise, m/s^2/sqrt(Hz) (default: the simulated MPU-6050, 0.045 m/s^2 at 1 kHz)")
    ap.add_argument("--movement-s", type=float, default=2.2, help="movement duration (default: a cube turn)")
    ap.add_argument("--rest-s", type=float, default=0.2, help="rest after it (the smoother's margin)")
    ap.add_argument("--rate-hz", type=float, default=1000.0)
    a = ap.parse_args()
    f, s, end = bound(a.noise_density, a.movement_s, a.rest_s, a.rate_hz)
    print("noise %.4g m/s^2/sqrt(Hz), %.2f s movement + %.2f s rest: position error RMS forward %.3f mm, "
          "smoothed %.3f mm, ratio %.2f; at the end (both) %.3f mm" % (a.noise_density, a.movement_s, a.rest_s,
                                                                      1e3 * f, 1e3 * s, f / s, 1e3 * end))


if __name__ == "__main__":
    main()
