#!/usr/bin/python3
"""Log-log Allan deviation curves of a static recording, one plot per sensor (accelerometer,
gyroscope), with the 68 % confidence band and the fitted lines: white noise (slope -1/2 through
N at tau = 1 s), bias instability (the 0.664 B floor) and bias random walk (slope +1/2, K).

    tools/plot_allan.py allan.json -o allan.png          # the output of `jumptrack allan IN.db --json`
    tools/plot_allan.py --run IN.db -o allan.png [--jumptrack build/release/firmware/jumptrack]

Writes OUT with both sensors side by side (docs/noise.md).
"""
import argparse
import json
import os
import subprocess
import sys

import numpy as np

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

COLORS = {"x": "tab:red", "y": "tab:green", "z": "tab:blue"}


def fail(msg):
    print(f"plot_allan.py: {msg}", file=sys.stderr)
    sys.exit(1)


def load(args):
    if args.run:
        exe = args.jumptrack
        if not os.path.exists(exe):
            fail(f"{exe} not found: build it (cmake --build build/release --target jumptrack) or give --jumptrack")
        p = subprocess.run([exe, "allan", args.run, "--json"], capture_output=True, text=True)
        if p.returncode != 0:
            fail(p.stderr.strip() or f"jumptrack allan failed with exit {p.returncode}")
        return json.loads(p.stdout)
    if not args.json:
        fail("give the --json output of jumptrack allan, or --run IN.db")
    try:
        with open(args.json) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        fail(f"{args.json}: {e} (expected the output of `jumptrack allan IN.db --json`)")


def plot_sensor(ax, axes, gyro):
    suffix = "radps" if gyro else "mps2"
    white_key = "angle_random_walk_rad_per_rts" if gyro else "velocity_random_walk_mps_per_rts"
    for a in axes:
        tau = np.array(a["tau_s"])
        adev = np.array(a[f"adev_{suffix}"])
        lo, hi = np.array(a[f"adev_low_{suffix}"]), np.array(a[f"adev_high_{suffix}"])
        c = COLORS[a["axis"][-1]]
        n = a[white_key]
        b = a[f"bias_instability_{suffix}"]
        k = a[f"bias_walk_{suffix}_per_sqrts"]
        ax.loglog(tau, adev, "o-", ms=3, color=c, label=f"{a['axis']}: N {n:.3g}")
        ax.fill_between(tau, lo, hi, color=c, alpha=0.15)
        ax.loglog(tau, n / np.sqrt(tau), "--", color=c, lw=0.8)
        bound = "<= " if a["bias_instability_is_upper_bound"] else ""
        ax.axhline(0.664 * b, color=c, ls=":", lw=0.8, label=f"  0.664 B, B {bound}{b:.3g}")
        if k is not None and np.isfinite(k):
            wbound = "<= " if a["bias_walk_is_upper_bound"] else ""
            ax.loglog(tau, k * np.sqrt(tau / 3.0), "-.", color=c, lw=0.8, label=f"  K {wbound}{k:.3g}")
        ax.plot([1.0], [n], "s", color=c, ms=5)
    unit = "rad/s" if gyro else "m/s$^2$"
    ax.set_xlabel("cluster time tau (s)")
    ax.set_ylabel(f"Allan deviation ({unit})")
    ax.set_title(("gyroscope" if gyro else "accelerometer") + ": -- white (slope -1/2), : floor, -. walk (+1/2)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=7)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("json", nargs="?", help="output of jumptrack allan --json")
    p.add_argument("--run", help="run jumptrack allan on this recording instead")
    p.add_argument("--jumptrack", default="build/release/firmware/jumptrack", help="the jumptrack binary for --run")
    p.add_argument("-o", "--output", default="allan.png", help="image to write (default allan.png)")
    args = p.parse_args()
    d = load(args)
    if "axes" not in d or not d["axes"]:
        fail("no axes in the input (expected the output of `jumptrack allan IN.db --json`)")
    groups = [(False, [a for a in d["axes"] if a["axis"].startswith("accel")]),
              (True, [a for a in d["axes"] if a["axis"].startswith("gyro")])]
    groups = [g for g in groups if g[1]]
    fig, axs = plt.subplots(1, len(groups), figsize=(7 * len(groups), 5.5), squeeze=False)
    for ax, (gyro, axes) in zip(axs[0], groups):
        plot_sensor(ax, axes, gyro)
    fig.suptitle(f"{d['input']}: {d['samples']} samples, {d['duration_s']:.0f} s at {d['rate_hz']:.2f} Hz")
    fig.tight_layout()
    fig.savefig(args.output, dpi=110)
    print(f"wrote {args.output}")


if __name__ == "__main__":
    main()
