#!/usr/bin/python3
"""Plots of the jumps of one filtered jumptrack recording (docs/plots.md#jumps).

    tools/plot_jumps.py REC.db -o DIR [--jump N] [--before-s 1.0] [--after-s 0.5]

REC.db is the output of `jumptrack filter` (its `jump` table, docs/recording-format.md). Per jump,
DIR/jump_<id>.png: the vertical acceleration (the estimate's accel_z and the IMU's |specific
force| - g), the vertical velocity (with its 1 sigma band) and the vertical position above
standing, smoothed where the smoother ran, else filtered, the truth dashed where the recording
has a `truth` table; the phases shaded (standing, countermovement, push-off, flight, landing)
and the jump's values marked (take-off velocity, apex rise, height from flight time and from
take-off velocity, each with +-1 sigma; the peak landing acceleration). DIR/jumps_summary.png:
the three heights of every jump with +-1 sigma, against the `truth_jump` rows when there are
any (matched by take-off time), and their errors.

Prints one line per jump and the files it wrote. Exit 0 on success, 1 when the file is not a
filtered recording with jumps (no `jump` rows: run `jumptrack filter REC.db -o OUT.db` first),
2 on bad arguments (an unknown --jump id, a missing file).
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

G = 9.80665  # only for the "g" unit in labels; heights come from the jump rows
METHODS = [  # (column, label, colour)
    ("height_flight_m", "height from flight time (g t²/8)", "tab:orange"),
    ("height_velocity_m", "height from take-off velocity (v²/2g)", "tab:green"),
    ("apex_rise_m", "apex rise above standing", "tab:purple"),
]
SHORT = {"height_flight_m": "flight", "height_velocity_m": "velocity", "apex_rise_m": "apex"}
PHASES = [  # (label, colour); intervals come from the jump row
    ("standing", "0.92"),
    ("countermovement", "#cfe2f3"),
    ("push-off", "#d9ead3"),
    ("flight", "#fff2cc"),
    ("landing", "#f4cccc"),
]
STANDING_REF_S = 0.5  # standing level: mean z over this long before the movement starts


def fail(msg, code=1):
    print(f"plot_jumps.py: {msg}", file=sys.stderr)
    sys.exit(code)


def tables(con):
    return {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}


def table(con, name, where="", args=()):
    """All columns of a table as float arrays (NULL -> NaN; text columns stay objects)."""
    if name in ("estimate", "smoothed"):
        out = read_table(con, name, where, args)
        if out is None or not len(out["time_ns"]):
            return None
        out["time_ns"] = out["time_ns"].astype(np.int64)
        return out
    cur = con.execute(f"SELECT * FROM {name} {where} ORDER BY time_ns, rowid", args)
    cols = [d[0] for d in cur.description]
    rows = cur.fetchall()
    if not rows:
        return None
    try:  # all numeric (None -> NaN): one conversion
        data = np.array(rows, dtype=float)
        out = {c: data[:, i] for i, c in enumerate(cols)}
        ti = cols.index("time_ns")
        out["time_ns"] = np.array([r[ti] for r in rows], dtype=np.int64)  # exact beyond 2^53
        return out
    except (TypeError, ValueError):
        pass
    data = np.array(rows, dtype=object)
    out = {}
    for i, c in enumerate(cols):
        col = data[:, i]
        try:
            out[c] = np.array([np.nan if v is None else v for v in col], dtype=float)
        except (TypeError, ValueError):
            out[c] = col
    out["time_ns"] = np.array([int(v) for v in data[:, cols.index("time_ns")]], dtype=np.int64)
    return out


def best_estimate(est, smo):
    """The estimate with the smoothed rows put in where they exist (same time_ns); the flag
    says which samples are smoothed."""
    out = {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in est.items()}
    flag = np.zeros(len(est["time_ns"]), dtype=bool)
    if smo is not None:
        idx = np.searchsorted(est["time_ns"], smo["time_ns"])
        ok = idx < len(est["time_ns"])
        ok[ok] = est["time_ns"][idx[ok]] == smo["time_ns"][ok]
        for k, v in smo.items():
            if k in out and k != "time_ns" and v.dtype == float:
                out[k][idx[ok]] = v[ok]
        flag[idx[ok]] = True
    out["is_smoothed"] = flag
    return out


def window(d, lo_ns, hi_ns):
    if d is None:
        return None
    m = (d["time_ns"] >= lo_ns) & (d["time_ns"] <= hi_ns)
    if not m.any():
        return None
    return {k: v[m] for k, v in d.items()}


def standing_level(t_ns, z, start_ns):
    """Mean z over the STANDING_REF_S before the movement starts (the last sample when none)."""
    m = (t_ns >= start_ns - int(STANDING_REF_S * 1e9)) & (t_ns <= start_ns)
    if m.any():
        return float(np.nanmean(z[m]))
    before = t_ns <= start_ns
    return float(z[before][-1]) if before.any() else float(z[0])


def fmt(v, s=None, unit="m", scale=1.0, digits=3):
    if v is None or not np.isfinite(v):
        return "n/a"
    txt = f"{v * scale:.{digits}f}"
    if s is not None and np.isfinite(s):
        txt += f" ± {s * scale:.{digits}f}"
    return f"{txt} {unit}"


def match_truth(jump, truth_jumps):
    """The truth_jump row whose take-off is nearest, if it lies within the detected flight
    (or 0.2 s of the take-off)."""
    if truth_jumps is None:
        return None
    dt = np.abs(truth_jumps["time_ns"] - jump["time_ns"])
    i = int(np.argmin(dt))
    tol = max(0.2e9, float(jump["landing_ns"] - jump["time_ns"]))
    if dt[i] > tol:
        return None
    return {k: v[i] for k, v in truth_jumps.items()}


def row(d, i):
    return {k: v[i] for k, v in d.items()}


def value(r, key):
    v = r.get(key, np.nan)
    try:
        return float(v)
    except (TypeError, ValueError):
        return np.nan


def shade_phases(ax, edges_s):
    """Shades the phases; returns (handles, labels) for the figure's phase legend."""
    handles, labels = [], []
    for (label, colour), (a, b) in zip(PHASES, zip(edges_s[:-1], edges_s[1:])):
        if b > a:
            handles.append(ax.axvspan(a, b, color=colour, lw=0))
            labels.append(label)
    return handles, labels


def legend(ax):
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7, frameon=False)


def plot_one(path, jump, est, imu, truth, truth_jump, gravity, before_s, after_s):
    """One jump's figure; returns the values printed for it."""
    t_to = int(jump["time_ns"])
    lo = int(min(jump["start_ns"], t_to)) - int(before_s * 1e9)
    hi = int(max(jump["end_ns"], jump["landing_ns"])) + int(after_s * 1e9)
    e = window(est, lo, hi)
    if e is None:
        fail(f"jump {int(jump['jump_id'])}: no estimate rows between its start and end")
    t0 = t_to  # time axis: seconds from take-off
    ts = lambda ns: (np.asarray(ns, dtype=float) - t0) * 1e-9  # noqa: E731
    edges = ts([lo, jump["start_ns"], jump["lowest_ns"], t_to, jump["landing_ns"], jump["end_ns"]])
    edges = np.maximum.accumulate(edges)  # a missing phase (e.g. no countermovement) has length 0
    z0 = standing_level(e["time_ns"], e["pos_z_m"], int(jump["start_ns"]))
    z = e["pos_z_m"] - z0
    i_to = int(np.argmin(np.abs(e["time_ns"] - t_to)))
    z_to = z[i_to]
    fl = (e["time_ns"] >= t_to) & (e["time_ns"] <= jump["landing_ns"])
    curve_apex = float(np.max(z[fl])) if fl.any() else np.nan
    tr = window(truth, lo, hi)
    truth_apex = np.nan
    if tr is not None:
        tz0 = standing_level(tr["time_ns"], tr["pos_z_m"], int(jump["start_ns"]))
        tz = tr["pos_z_m"] - tz0
        tfl = (tr["time_ns"] >= t_to) & (tr["time_ns"] <= jump["landing_ns"])
        truth_apex = float(np.max(tz[tfl])) if tfl.any() else np.nan

    fig, axs = plt.subplots(3, 1, sharex=True, figsize=(13, 9))
    for ax in axs:
        phase_handles, phase_labels = shade_phases(ax, edges)
        if truth_jump is not None:
            for k in ("time_ns", "landing_ns"):
                ax.axvline(ts(truth_jump[k]), color="k", ls=":", lw=0.8)
    te = ts(e["time_ns"])
    kind = "smoothed" if e["is_smoothed"].all() else ("filtered" if not e["is_smoothed"].any() else
                                                      "smoothed where present, else filtered")
    # acceleration
    ax = axs[0]
    ax.plot(te, e["accel_z_mps2"], color="tab:blue", label=f"estimate a_z\n({kind})")
    im = window(imu, lo, hi)
    if im is not None:
        f = np.sqrt(im["accel_x_mps2"] ** 2 + im["accel_y_mps2"] ** 2 + im["accel_z_mps2"] ** 2)
        ax.plot(ts(im["time_ns"]), f - gravity, color="0.4", lw=0.8, zorder=1,
                label="IMU |specific force| − g\n(raw samples; = a_z when upright)")
        sat = (im["flags"].astype(np.int64) & 0x3F) != 0
        if sat.any():
            ax.plot(ts(im["time_ns"][sat]), (f - gravity)[sat], "rx", ms=4, label="saturated sample")
    if tr is not None:
        ax.plot(ts(tr["time_ns"]), tr["accel_z_mps2"], "k--", lw=0.8, label="truth a_z")
    peak = value(jump, "peak_landing_accel_mps2")
    if np.isfinite(peak):
        sat_txt = "saturated: a lower bound " if value(jump, "landing_saturated") == 1 else ""
        ax.hlines(peak - gravity, edges[4], edges[5], colors="tab:red", linestyles="-.",
                  label=f"peak landing |f| {peak:.1f} m/s² = {peak / G:.1f} g\n{sat_txt}(drawn minus g)")
    ax.set_ylabel("vertical acceleration (m/s²)")
    legend(ax)
    # velocity
    ax = axs[1]
    ax.plot(te, e["vel_z_mps"], color="tab:blue", label=f"estimate v_z\n({kind})")
    var = e.get("var_vel_z_m2ps2")
    if var is not None:
        s = np.sqrt(np.maximum(var, 0))
        ax.fill_between(te, e["vel_z_mps"] - s, e["vel_z_mps"] + s, color="tab:blue", alpha=0.2,
                        label="±1σ")
    if tr is not None:
        ax.plot(ts(tr["time_ns"]), tr["vel_z_mps"], "k--", lw=0.8, label="truth v_z")
    v_to, s_v = value(jump, "takeoff_velocity_mps"), value(jump, "sigma_takeoff_velocity_mps")
    if np.isfinite(v_to):
        ax.errorbar([edges[3]], [v_to], yerr=[[s_v if np.isfinite(s_v) else 0]], fmt="o",
                    color="tab:green", capsize=4, label=f"take-off velocity {fmt(v_to, s_v, 'm/s')}")
    ax.axhline(0, color="0.5", lw=0.5)
    ax.set_ylabel("vertical velocity (m/s)")
    legend(ax)
    # position
    ax = axs[2]
    ax.plot(te, z, color="tab:blue", label=f"estimate z above standing\n({kind})")
    var = e.get("var_pos_z_m2")
    if var is not None:
        s = np.sqrt(np.maximum(var - var[0], 0))  # what the window added (the start is common)
        ax.fill_between(te, z - s, z + s, color="tab:blue", alpha=0.2, label="±1σ (added in window)")
    if tr is not None:
        ax.plot(ts(tr["time_ns"]), tz, "k--", lw=0.8, label="truth z above standing")
    for col, label, colour in METHODS:
        h, s = value(jump, col), value(jump, "sigma_" + col)
        if not np.isfinite(h):
            continue
        base = 0.0 if col == "apex_rise_m" else z_to  # the two heights count from take-off
        y = base + h
        ax.hlines(y, edges[3], edges[4], colors=colour, label=f"{label}: {fmt(h, s)}")
        if np.isfinite(s):
            ax.fill_between([edges[3], edges[4]], y - s, y + s, color=colour, alpha=0.25, lw=0)
    depth = value(jump, "countermovement_depth_m")
    if np.isfinite(depth):
        ax.hlines(-depth, edges[1], edges[3], colors="tab:cyan", linestyles="--",
                  label=f"countermovement depth {fmt(depth, value(jump, 'sigma_countermovement_depth_m'))}")
    ax.axhline(0, color="0.5", lw=0.5)
    ax.set_ylabel("vertical position above standing (m)")
    ax.set_xlabel("time from take-off (s)")
    legend(ax)
    fig.legend(phase_handles, phase_labels, loc="upper center", ncol=len(phase_labels), fontsize=8,
               bbox_to_anchor=(0.42, 0.955), frameon=False)
    ttl = (f"jump {int(jump['jump_id'])} ({jump['kind']}): flight "
           f"{fmt(value(jump, 'flight_time_s'), value(jump, 'sigma_flight_time_s'), 's')}")
    if truth_jump is not None:
        ttl += f"; truth: flight {fmt(value(truth_jump, 'flight_time_s'), unit='s')}, " \
               f"v²/2g {fmt(value(truth_jump, 'height_velocity_m'))} (dotted: truth take-off, landing)"
    fig.suptitle(ttl, fontsize=10)
    fig.tight_layout(rect=(0, 0, 1, 0.94))
    fig.savefig(path, dpi=100)
    plt.close(fig)
    return curve_apex, truth_apex


def plot_summary(path, jumps, matched):
    n = len(jumps["jump_id"])
    ids = [int(i) for i in jumps["jump_id"]]
    x = np.arange(n)
    has_truth = any(m is not None for m in matched)
    fig, axs = plt.subplots(2, 1, figsize=(max(6, 1.2 * n + 3) + 3, 7))
    w = 0.25
    for k, (col, label, colour) in enumerate(METHODS):
        h = jumps[col]
        s = np.nan_to_num(jumps["sigma_" + col], nan=0.0)
        axs[0].bar(x + (k - 1) * w, h * 100, w, yerr=s * 100, color=colour, capsize=3, label=label)
        if has_truth:
            tv = np.array([value(m, col) if m is not None else np.nan for m in matched])
            axs[0].plot(x + (k - 1) * w, tv * 100, "kD", ms=5,
                        label="truth" if k == 0 else None)
            axs[1].errorbar(x + (k - 1) * w, (h - tv) * 100, yerr=s * 100, fmt="o", color=colour,
                            capsize=3, label=label)
    axs[0].set_ylabel("height (cm)")
    axs[0].set_xticks(x, [f"{i}\n{k}" for i, k in zip(ids, jumps["kind"])])
    legend(axs[0])
    axs[0].set_title("jump heights, ±1σ" + (" (black: truth_jump)" if has_truth else ""))
    if has_truth:
        axs[1].axhline(0, color="k", lw=0.6)
        for lim in (-1, 1):
            axs[1].axhline(lim, color="0.6", ls=":", lw=0.8)
        axs[1].set_ylabel("estimate − truth (cm)")
        axs[1].set_title("height errors against the truth, ±1σ (dotted: ±1 cm)")
        legend(axs[1])
    else:
        axs[1].errorbar(x, jumps["flight_time_s"] * 1e3,
                        yerr=np.nan_to_num(jumps["sigma_flight_time_s"], nan=0.0) * 1e3, fmt="o",
                        capsize=3)
        axs[1].set_ylabel("flight time (ms)")
        axs[1].set_title("flight time, ±1σ (no truth_jump rows)")
    axs[1].set_xticks(x, [str(i) for i in ids])
    axs[1].set_xlim(axs[0].get_xlim())
    axs[1].set_xlabel("jump")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("recording", help="a recording written by `jumptrack filter` (with a jump table)")
    p.add_argument("-o", "--output", required=True, help="output directory for the PNG files")
    p.add_argument("--jump", type=int, metavar="N", help="plot only the jump with jump_id N")
    p.add_argument("--before-s", type=float, default=1.0, help="standing shown before the movement (s)")
    p.add_argument("--after-s", type=float, default=0.5, help="shown after the landing is absorbed (s)")
    a = p.parse_args()
    if not (a.before_s >= 0 and a.after_s >= 0):
        p.error("--before-s and --after-s must be >= 0")
    if not os.path.isfile(a.recording):
        fail(f"no such file: {a.recording}", 2)
    con = sqlite3.connect(f"file:{a.recording}?mode=ro", uri=True)
    try:
        names = tables(con)
        meta = dict(con.execute("SELECT key, value FROM meta").fetchall())
    except sqlite3.DatabaseError:
        fail(f"{a.recording} is not a jumptrack recording (no meta table)")
    gravity = float(meta.get("gravity_mps2", G))
    jumps = table(con, "jump") if "jump" in names else None
    if jumps is None:
        fail(f"{a.recording} has no jump rows (format_version {meta.get('format_version', '?')}): "
             f"run `jumptrack filter {a.recording} -o OUT.db` first, then plot OUT.db")
    ids = [int(i) for i in jumps["jump_id"]]
    if a.jump is not None and a.jump not in ids:
        fail(f"--jump {a.jump}: no such jump in {a.recording}; its jump_id values are "
             f"{', '.join(map(str, ids))}", 2)
    est = table(con, "estimate")
    if est is None:
        fail(f"{a.recording} has jump rows but no estimates: run `jumptrack filter` on the recording again")
    smo = table(con, "smoothed") if "smoothed" in names else None
    est = best_estimate(est, smo)
    imu = table(con, "imu")
    truth = table(con, "truth") if "truth" in names else None
    if truth is not None and not np.isfinite(truth["pos_z_m"]).any():
        truth = None  # a dataset's truth without positions
    truth_jumps = table(con, "truth_jump") if "truth_jump" in names else None
    os.makedirs(a.output, exist_ok=True)
    written = []
    matched = []
    for i, jid in enumerate(ids):
        j = row(jumps, i)
        m = match_truth(j, truth_jumps)
        matched.append(m)
        if a.jump is not None and jid != a.jump:
            continue
        path = os.path.join(a.output, f"jump_{jid}.png")
        curve_apex, truth_apex = plot_one(path, j, est, imu, truth, m, gravity, a.before_s, a.after_s)
        line = (f"jump {jid} ({j['kind']}): take-off {(j['time_ns'] - est['time_ns'][0]) * 1e-9:.3f} s, "
                f"flight {fmt(value(j, 'flight_time_s'), value(j, 'sigma_flight_time_s'), 's')}, "
                f"heights: flight {fmt(value(j, 'height_flight_m'), value(j, 'sigma_height_flight_m'))}, "
                f"velocity {fmt(value(j, 'height_velocity_m'), value(j, 'sigma_height_velocity_m'))}, "
                f"apex rise {fmt(value(j, 'apex_rise_m'), value(j, 'sigma_apex_rise_m'))}; "
                f"curve apex above standing {fmt(curve_apex)}")
        if truth is not None:
            line += f", truth curve apex {fmt(truth_apex)}"
        if m is not None:
            errs = ", ".join(f"{SHORT[c]} {(value(j, c) - value(m, c)) * 100:+.2f} cm"
                             for c, _, _ in METHODS if np.isfinite(value(j, c) - value(m, c)))
            line += f"; against truth_jump {int(m['jump_id'])}: {errs}"
        elif truth_jumps is not None:
            line += "; no truth_jump row matches"
        print(line)
        written.append(path)
    if a.jump is None:
        path = os.path.join(a.output, "jumps_summary.png")
        plot_summary(path, jumps, matched)
        written.append(path)
    for w in written:
        print(w)


if __name__ == "__main__":
    main()
