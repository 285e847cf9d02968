#!/usr/bin/python3
"""The three runs of docs/seed-vs-calibrated.md in one figure: for each filtered recording of
the same simulated cube, the worst-axis error of the accelerometer sensitivity and bias estimates
against the simulator's truth, and the orientation and position errors over time (forward filter;
the smoothed trajectory where a smoothed row exists). Rest phases of the truth shaded.

    tools/plot_seed_vs_calibrated.py LABEL=RUN.db [LABEL=RUN.db ...] -o seed_vs_calibrated.png

Reads the recordings with Python's sqlite3 (schema: docs/recording-format.md).
"""
import argparse
import os
import sqlite3
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

AXES = "xyz"


def fail(msg):
    print(f"plot_seed_vs_calibrated.py: {msg}", file=sys.stderr)
    sys.exit(1)


def table(con, name):
    cur = con.execute(f"SELECT * FROM {name} ORDER BY time_ns")
    cols = [d[0] for d in cur.description]
    rows = cur.fetchall()
    if not rows:
        return None
    data = np.array(rows, dtype=float)
    return {c: data[:, i] for i, c in enumerate(cols)}


def numeric_table(con, name, columns):
    cur = con.execute(f"SELECT {', '.join(columns)} FROM {name} ORDER BY time_ns")
    data = np.array(cur.fetchall(), dtype=float)
    if data.size == 0:
        return None
    return {c: data[:, i] for i, c in enumerate(columns)}


def quat_angle_deg(a, b):
    dot = np.abs(np.sum(a * b, axis=1)) / (np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1))
    return np.degrees(2 * np.arccos(np.clip(dot, -1, 1)))


def load(path):
    if not os.path.exists(path):
        fail(f"no such file: {path}")
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
    names = {r[0] for r in con.execute("SELECT name FROM sqlite_master")}
    q = ["q_w", "q_x", "q_y", "q_z"]
    p = [f"pos_{a}_m" for a in AXES]
    sens = [f"bias_accel_{a}_mps2" for a in AXES] + [f"scale_accel_{a}" for a in AXES]
    est = numeric_table(con, "estimate", ["time_ns"] + q + p + sens)
    if est is None:
        fail(f"{path} has no estimates: run `jumptrack filter` first")
    truth = numeric_table(con, "truth", ["time_ns"] + q + p + ["at_rest"])
    if truth is None:
        fail(f"{path} has no truth: use a simulated recording")
    if "smoothed" in names:
        smo = numeric_table(con, "smoothed", ["time_ns"] + q + p)
        if smo is not None:  # the smoothed rows replace the filtered ones at their times
            idx = np.searchsorted(est["time_ns"], smo["time_ns"])
            ok = (idx < len(est["time_ns"])) & (est["time_ns"][np.minimum(idx, len(est["time_ns"]) - 1)] == smo["time_ns"])
            for c in q + p:
                est[c][idx[ok]] = smo[c][ok]
    # estimates and truth of a simulated recording are sampled together
    ti = np.searchsorted(truth["time_ns"], est["time_ns"])
    ti = np.minimum(ti, len(truth["time_ns"]) - 1)
    qe = np.vstack([est[c] for c in q]).T
    qt = np.vstack([truth[c][ti] for c in q]).T
    pe = np.vstack([est[c] for c in p]).T
    pt = np.vstack([truth[c][ti] for c in p]).T
    pe = pe - pe[0] + pt[0]  # first-sample alignment, as `jumptrack eval`
    out = {
        "t": (est["time_ns"] - est["time_ns"][0]) * 1e-9,
        "orientation_deg": quat_angle_deg(qe, qt),
        "position_m": np.linalg.norm(pe - pt, axis=1),
        "rest": truth["at_rest"][ti].astype(bool),
    }
    for g, unit in [("bias_accel", "_mps2"), ("scale_accel", "")]:
        errs = []
        for a in AXES:
            key = f"true_{g}_{a}{unit}"
            if key not in meta:
                fail(f"{path}: meta has no {key} (not a simulated recording?)")
            errs.append(np.abs(est[f"{g}_{a}{unit}"] - float(meta[key])))
        out[g] = np.max(np.vstack(errs), axis=0)
    out["model"] = meta.get("filter_model", "corrected")
    out["calibration"] = meta.get("filter_calibration", "none")
    return out


def shade_rest(ax, t, rest):
    edges = np.flatnonzero(np.diff(np.concatenate([[0], rest.astype(int), [0]])))
    for start, end in zip(edges[::2], edges[1::2]):
        ax.axvspan(t[start], t[min(end, len(t)) - 1], color="0.9", lw=0)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("runs", nargs="+", help="LABEL=RUN.db")
    ap.add_argument("-o", "--output", required=True, help="PNG file")
    a = ap.parse_args()
    runs = []
    for spec in a.runs:
        if "=" not in spec:
            fail(f"expected LABEL=RUN.db, got {spec}")
        label, path = spec.split("=", 1)
        runs.append((label, load(path)))

    fig, axs = plt.subplots(2, 2, sharex=True, figsize=(12, 7))
    panels = [
        ("scale_accel", 100.0, "worst |s_a error| (%)", 0.2, "target 0.2 %"),
        ("bias_accel", 1.0, "worst |b_a error| (m/s²)", 0.01, "target 0.01 m/s²"),
        ("orientation_deg", 1.0, "orientation error (°)", 0.3, "target 0.3° RMS"),
        ("position_m", 100.0, "position error (cm)", 1.0, "target 1 cm RMS"),
    ]
    for ax, (key, factor, ylabel, target, target_label) in zip(axs.flat, panels):
        shade_rest(ax, runs[0][1]["t"], runs[0][1]["rest"])
        for label, r in runs:
            ax.plot(r["t"], np.maximum(r[key] * factor, 1e-6), lw=1.0, label=label)
        ax.axhline(target, color="k", ls=":", lw=0.8, label=target_label)
        ax.set_yscale("log")
        ax.set_ylabel(ylabel)
        ax.legend(loc="lower right", fontsize=8)
    for ax in axs[-1]:
        ax.set_xlabel("time (s)")
    fig.suptitle("sim cube, MPU-6050 errors from the seed's P0: estimate − truth (truth rests shaded)")
    fig.tight_layout()
    fig.savefig(a.output, dpi=100)
    print(a.output)


if __name__ == "__main__":
    main()
