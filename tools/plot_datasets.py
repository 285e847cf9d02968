#!/usr/bin/python3
"""Plots of the shared-dataset evaluation (docs/accuracy.md, "Real recordings").

    EVAL_OUT=/tmp/ev tools/eval_datasets.sh build/release     # keeps its files in /tmp/ev
    tools/plot_datasets.py /tmp/ev -o docs/img

Reads the `jumptrack eval --json` files and recordings that eval_datasets.sh leaves in EVAL_OUT
and writes:
  pyshoe_armse.png      per trial: smoothed 2-D ARMSE with our detector, with the dataset's
                        labels, and PyShoe's published err_shoe_m
  pyshoe_f1_gap.png     per trial: our detector's F1 against the labels vs what it costs
                        (ARMSE with our detector minus ARMSE with the labels)
  pyshoe_rest_TRIAL.png the trial with the largest cost (or --rest-trial TRIAL): our rest
                        flags against the labels
  xio_top_view.png      x-io short_walk, horizontal path of the filtered estimate, start and end
"""
import argparse
import glob
import json
import os
import sqlite3
import sys

import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from jt_recording import read_table  # noqa: E402  estimate / smoothed from either store

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def fail(msg):
    print(f"plot_datasets.py: {msg}", file=sys.stderr)
    sys.exit(1)


def load(path):
    with open(path) as f:
        return json.load(f)


def armse(report, kind):
    return report["dataset"]["metrics"]["armse_2d_m"][kind]


def pyshoe_trials(ev):
    trials = []
    for path in sorted(glob.glob(os.path.join(ev, "pyshoe_20*.json"))):
        trial = os.path.basename(path)[len("pyshoe_"):-len(".json")]
        labels = os.path.join(ev, f"pyshoe_labels_{trial}.json")
        if not os.path.exists(labels):
            fail(f"{labels} missing: run tools/eval_datasets.sh with EVAL_OUT={ev} first")
        ours, lab = load(path), load(labels)
        trials.append({
            "trial": trial,
            "detector_m": armse(ours, "smoothed"),
            "labels_m": armse(lab, "smoothed"),
            "published_m": ours["dataset"]["metrics"]["armse_2d_m"]["published"],
            "f1": ours["rest_agreement"]["f1"],
        })
    return trials


def plot_armse(trials, out):
    x = np.arange(len(trials))
    w = 0.27
    fig, ax = plt.subplots(figsize=(9, 4))
    ax.bar(x - w, [1e3 * t["detector_m"] for t in trials], w, label="ours, our detector")
    ax.bar(x, [1e3 * t["labels_m"] for t in trials], w, label="ours, dataset labels")
    ax.bar(x + w, [1e3 * t["published_m"] for t in trials], w, label="PyShoe err_shoe_m")
    means = [1e3 * np.mean([t[k] for t in trials]) for k in ("detector_m", "labels_m", "published_m")]
    ax.set_xticks(x, [t["trial"][2:] for t in trials], rotation=20, fontsize=8)
    ax.set_ylabel("smoothed 2-D ARMSE (mm)")
    ax.set_title("PyShoe trials: mean %.1f / %.1f / %.1f mm (detector / labels / PyShoe)" % tuple(means))
    ax.legend(fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pyshoe_armse.png"), dpi=110)
    plt.close(fig)


def plot_f1_gap(trials, out):
    fig, ax = plt.subplots(figsize=(6, 4))
    for t in trials:
        gap = 1e3 * (t["detector_m"] - t["labels_m"])
        ax.plot(t["f1"], gap, "o")
        ax.annotate(t["trial"][2:10], (t["f1"], gap), fontsize=7, xytext=(3, 3), textcoords="offset points")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("our detector's F1 against the labels")
    ax.set_ylabel("ARMSE, our detector minus labels (mm)")
    ax.set_title("What the detector costs, per trial")
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "pyshoe_f1_gap.png"), dpi=110)
    plt.close(fig)


def plot_rest(ev, trial, out, seconds=12.0):
    con = sqlite3.connect(f"file:{os.path.join(ev, f'pyshoe_{trial}.f.db')}?mode=ro", uri=True)
    d = read_table(con, "estimate")
    est = np.column_stack([d["time_ns"], d["zero_velocity"]])
    con.close()
    con = sqlite3.connect(f"file:{os.path.join(ev, f'pyshoe_{trial}.db')}?mode=ro", uri=True)
    tru = np.array(con.execute("SELECT time_ns, at_rest FROM truth ORDER BY time_ns").fetchall(), dtype=float)
    con.close()
    t0 = est[0, 0]
    te, tt = (est[:, 0] - t0) * 1e-9, (tru[:, 0] - t0) * 1e-9
    fig, ax = plt.subplots(figsize=(9, 2.8))
    ax.step(tt, tru[:, 1] + 1.1, where="post", label="dataset labels (zv_shoe_opt)")
    ax.step(te, est[:, 1], where="post", label="our detector")
    ax.set_xlim(0, seconds)
    ax.set_yticks([0, 1, 1.1, 2.1], ["moving", "rest", "moving", "rest"])
    ax.set_xlabel("time (s)")
    ax.set_title(f"PyShoe {trial}: rest flags, the first {seconds:.0f} s")
    ax.legend(fontsize=8, loc="upper right")
    fig.tight_layout()
    fig.savefig(os.path.join(out, f"pyshoe_rest_{trial}.png"), dpi=110)
    plt.close(fig)


def plot_xio(ev, out):
    path = os.path.join(ev, "xio_short_walk.f.db")
    if not os.path.exists(path):
        return False
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    d = read_table(con, "estimate")
    p = np.column_stack([d["pos_x_m"], d["pos_y_m"]])
    con.close()
    p -= p[0]
    fig, ax = plt.subplots(figsize=(5, 5))
    ax.plot(p[:, 0], p[:, 1], lw=0.8)
    ax.plot(0, 0, "go", label="start")
    ax.plot(p[-1, 0], p[-1, 1], "rx", label="end: %.0f mm from the start" % (1e3 * np.hypot(*p[-1])))
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title("x-io short_walk, filtered, horizontal")
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(os.path.join(out, "xio_top_view.png"), dpi=110)
    plt.close(fig)
    return True


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("eval_out", help="EVAL_OUT folder of tools/eval_datasets.sh")
    ap.add_argument("-o", "--out", required=True, help="folder for the PNG files")
    ap.add_argument("--rest-trial", help="PyShoe trial of the rest-flag figure (default: the costliest)")
    a = ap.parse_args()
    if not os.path.isdir(a.eval_out):
        fail(f"{a.eval_out}: not a folder; run EVAL_OUT={a.eval_out} tools/eval_datasets.sh first")
    os.makedirs(a.out, exist_ok=True)
    trials = pyshoe_trials(a.eval_out)
    written = []
    if trials:
        plot_armse(trials, a.out)
        plot_f1_gap(trials, a.out)
        worst = max(trials, key=lambda t: t["detector_m"] - t["labels_m"])
        if a.rest_trial:
            named = [t for t in trials if t["trial"] == a.rest_trial]
            if not named:
                fail(f"--rest-trial {a.rest_trial}: not among the trials in {a.eval_out} "
                     f"({', '.join(t['trial'] for t in trials)})")
            worst = named[0]
        plot_rest(a.eval_out, worst["trial"], a.out)
        written += ["pyshoe_armse.png", "pyshoe_f1_gap.png", f"pyshoe_rest_{worst['trial']}.png"]
    if plot_xio(a.eval_out, a.out):
        written.append("xio_top_view.png")
    if not written:
        fail(f"{a.eval_out}: no eval_datasets.sh output found (pyshoe_*.json, xio_short_walk.f.db)")
    print("wrote " + ", ".join(os.path.join(a.out, w) for w in written))


if __name__ == "__main__":
    main()
