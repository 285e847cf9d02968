#!/usr/bin/python3
"""Plots of one jumptrack recording: orientation (Euler angles), position and velocity with
+-3 sigma bands, biases and sensitivities against their true values, rest phases shaded.

    tools/plot_run.py RUN.db -o DIR

Reads the recording with Python's sqlite3 (schema: docs/recording-format.md) and writes
orientation.png, position.png, velocity.png, sensor_errors.png into DIR.
"""
import argparse
import os
import sqlite3
import sys

import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from jt_recording import read_table  # noqa: E402  estimate / smoothed from either store

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

AXES = "xyz"


def fail(msg):
    print(f"plot_run.py: {msg}", file=sys.stderr)
    sys.exit(1)


def table(con, name):
    if name in ("estimate", "smoothed"):
        out = read_table(con, name)
        return out if out is not None and len(out["time_ns"]) else None
    cur = con.execute(f"SELECT * FROM {name} ORDER BY time_ns")
    cols = [d[0] for d in cur.description]
    rows = cur.fetchall()
    if not rows:
        return None
    data = np.array(rows, dtype=object)
    out = {}
    for i, c in enumerate(cols):
        col = data[:, i]
        try:
            out[c] = np.array([np.nan if v is None else v for v in col], dtype=float)
        except (TypeError, ValueError):
            out[c] = col
    return out


def euler_zyx_deg(qw, qx, qy, qz):
    yaw = np.arctan2(2 * (qw * qz + qx * qy), 1 - 2 * (qy * qy + qz * qz))
    pitch = np.arcsin(np.clip(2 * (qw * qy - qz * qx), -1, 1))
    roll = np.arctan2(2 * (qw * qx + qy * qz), 1 - 2 * (qx * qx + qy * qy))
    return np.degrees(np.vstack([yaw, pitch, roll]))


def shade_rest(ax, t, rest):
    if rest is None:
        return
    rest = rest.astype(bool)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], rest.astype(int), [0]])))
    for start, end in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[start], t[min(end, len(t)) - 1], color="0.85", lw=0)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("recording")
    p.add_argument("-o", "--output", required=True, help="output directory for the PNG files")
    a = p.parse_args()
    if not os.path.exists(a.recording):
        fail(f"no such file: {a.recording}")
    con = sqlite3.connect(f"file:{a.recording}?mode=ro", uri=True)
    try:
        meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
    except sqlite3.DatabaseError:
        fail(f"{a.recording} is not a jumptrack recording (no meta table)")
    est = table(con, "estimate")
    if est is None:
        fail(f"{a.recording} has no estimates: run `jumptrack filter` first")
    smo = table(con, "smoothed") if "smoothed" in {r[0] for r in con.execute("SELECT name FROM sqlite_master")} else None
    truth = table(con, "truth")
    os.makedirs(a.output, exist_ok=True)
    t0 = est["time_ns"][0]
    t = (est["time_ns"] - t0) * 1e-9
    rest = est.get("zero_velocity")
    written = []

    # orientation
    fig, axs = plt.subplots(3, 1, sharex=True, figsize=(10, 7))
    e = euler_zyx_deg(est["q_w"], est["q_x"], est["q_y"], est["q_z"])
    if truth is not None:
        tt = (truth["time_ns"] - t0) * 1e-9
        et = euler_zyx_deg(truth["q_w"], truth["q_x"], truth["q_y"], truth["q_z"])
    for i, name in enumerate(["yaw", "pitch", "roll"]):
        shade_rest(axs[i], t, rest)
        axs[i].plot(t, e[i], label="filtered")
        if smo is not None:
            es = euler_zyx_deg(smo["q_w"], smo["q_x"], smo["q_y"], smo["q_z"])
            axs[i].plot((smo["time_ns"] - t0) * 1e-9, es[i], label="smoothed")
        if truth is not None:
            axs[i].plot(tt, et[i], "k--", lw=0.8, label="truth")
        axs[i].set_ylabel(f"{name} (deg)")
    axs[0].legend(loc="upper right")
    axs[-1].set_xlabel("time (s)")
    fig.suptitle("orientation (z-y-x Euler angles, for reading); rest phases shaded")
    written.append(os.path.join(a.output, "orientation.png"))
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)

    # position and velocity with 3 sigma bands
    for quantity, unit, key, var_unit in [("position", "m", "pos", "m2"), ("velocity", "m/s", "vel", "mps2")]:
        suffix = "m" if key == "pos" else "mps"
        fig, axs = plt.subplots(3, 1, sharex=True, figsize=(10, 7))
        for i, ax_name in enumerate(AXES):
            col = f"{key}_{ax_name}_{suffix}"
            var = est.get(f"var_{col}" if f"var_{col}" in est else f"var_{key}_{ax_name}_{var_unit}")
            shade_rest(axs[i], t, rest)
            axs[i].plot(t, est[col], label="filtered")
            if var is not None:
                s3 = 3 * np.sqrt(np.maximum(var, 0))
                axs[i].fill_between(t, est[col] - s3, est[col] + s3, alpha=0.2, label="±3σ")
            if smo is not None:
                axs[i].plot((smo["time_ns"] - t0) * 1e-9, smo[col], label="smoothed")
            if truth is not None:
                tcol = f"{key}_{ax_name}_{suffix}"
                if tcol in truth:
                    axs[i].plot((truth["time_ns"] - t0) * 1e-9, truth[tcol], "k--", lw=0.8, label="truth")
            axs[i].set_ylabel(f"{ax_name} ({unit})")
        axs[0].legend(loc="upper right")
        axs[-1].set_xlabel("time (s)")
        fig.suptitle(f"{quantity}, global frame (z up)")
        written.append(os.path.join(a.output, f"{quantity}.png"))
        fig.savefig(written[-1], dpi=110)
        plt.close(fig)

    # sensor errors against their true values (simulator meta)
    fig, axs = plt.subplots(3, 3, sharex=True, figsize=(12, 7))
    groups = [("bias_accel", "mps2", "m/s²"), ("bias_rate", "radps", "rad/s"), ("scale_accel", "", "1")]
    for r, (g, suffix, unit) in enumerate(groups):
        for c, ax_name in enumerate(AXES):
            col = f"{g}_{ax_name}_{suffix}" if suffix else f"{g}_{ax_name}"
            ax = axs[r][c]
            if col not in est:
                continue
            ax.plot(t, est[col])
            true_key = f"true_{col}"
            if true_key in meta:
                ax.axhline(float(meta[true_key]), color="k", ls="--", lw=0.8)
            ax.set_title(f"{col} ({unit})", fontsize=9)
    fig.suptitle("sensor errors: estimate (line) and truth (dashed, simulated recordings)")
    written.append(os.path.join(a.output, "sensor_errors.png"))
    fig.savefig(written[-1], dpi=110)
    plt.close(fig)
    for w in written:
        print(w)


if __name__ == "__main__":
    main()
