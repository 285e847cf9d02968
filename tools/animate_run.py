#!/usr/bin/python3
"""A 3D replay of one filtered jumptrack recording (docs/plots.md#the-3d-replay).

    tools/animate_run.py REC.db -o run.gif|run.mp4 [--start-s A] [--end-s B] [--fps 15]
                         [--speed 1] [--max-frames 600] [--trail-s 0]

The sensor is drawn as a box (its 12 edges) with its x, y, z axes in red, green, blue, turned
by the estimate's quaternion (sensor -> global, v_g = q (x) v_s (x) q*) and placed at the
estimate's position, with the trail of its position; smoothed where the smoother ran, else
filtered. Where the recording has truth (the simulator's), the truth is drawn beside it, on
the same time. Times A, B are seconds from the first estimate; a frame is drawn every
speed / fps seconds of the recording (the nearest sample, no interpolation), at most
--max-frames frames (the frame rate is lowered to fit). A .gif is written with Pillow, an .mp4
with ffmpeg (Debian's `ffmpeg` package; not installed by scripts/install-deps.sh).

Exit 0 on success, 1 when the recording cannot be replayed (not a recording, no estimates,
ffmpeg missing for .mp4), 2 on bad arguments.
"""
import argparse
import os
import shutil
import sqlite3
import sys
import time

import numpy as np
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from jt_recording import read_table  # noqa: E402  estimate / smoothed from either store

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib import animation  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

AXIS_COLOURS = ("tab:red", "tab:green", "tab:blue")
# The box's 12 edges as pairs of corner indices; corner i has signs from the bits of i.
CORNERS = np.array([[(1 if i & 1 else -1), (1 if i & 2 else -1), (1 if i & 4 else -1)]
                    for i in range(8)], dtype=float)
EDGES = [(a, b) for a in range(8) for b in range(a + 1, 8) if bin(a ^ b).count("1") == 1]
BOX_SHAPE = np.array([1.0, 0.6, 0.3])  # half sizes relative to the box scale: x long, z thin


def fail(msg, code=1):
    print(f"animate_run.py: {msg}", file=sys.stderr)
    sys.exit(code)


def rotation_matrix(q):
    """R(q) for a Hamilton quaternion (w, x, y, z), sensor -> global: v_g = R v_s (normalised)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def box_segments(q, p, scale):
    """The box's 12 edges and 3 axes in the global frame: (edges (12, 2, 3), axes (3, 2, 3))."""
    r = rotation_matrix(q)
    corners = (CORNERS * BOX_SHAPE * scale) @ r.T + p
    edges = np.array([[corners[a], corners[b]] for a, b in EDGES])
    axes = np.array([[p, p + r[:, k] * 1.6 * scale * BOX_SHAPE[0]] for k in range(3)])
    return edges, axes


def read(con, name, cols):
    if name in ("estimate", "smoothed"):
        d = read_table(con, name)
        if d is None or not len(d["time_ns"]):
            return None, None
        return d["time_ns"].astype(np.int64), np.column_stack([d[c] for c in cols])
    try:
        rows = con.execute(f"SELECT time_ns, {', '.join(cols)} FROM {name} ORDER BY time_ns, rowid").fetchall()
    except sqlite3.OperationalError:
        return None, None
    if not rows:
        return None, None
    t = np.array([r[0] for r in rows], dtype=np.int64)
    v = np.array([[np.nan if x is None else x for x in r[1:]] for r in rows], dtype=float)
    return t, v


COLS = ["q_w", "q_x", "q_y", "q_z", "pos_x_m", "pos_y_m", "pos_z_m"]


def load(path):
    if not os.path.isfile(path):
        fail(f"no such file: {path}", 2)
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        con.execute("SELECT key, value FROM meta").fetchall()
    except sqlite3.DatabaseError:
        fail(f"{path} is not a jumptrack recording (no meta table)")
    t, est = read(con, "estimate", COLS)
    if t is None:
        fail(f"{path} has no estimate rows: run `jumptrack filter {path} -o OUT.db` and replay OUT.db")
    if len(t) < 2:
        fail(f"{path} has a single estimate row: nothing to replay")
    ts, smo = read(con, "smoothed", COLS)
    n_smoothed = 0
    if ts is not None:  # smoothed where present (same time_ns), else filtered
        idx = np.searchsorted(t, ts)
        ok = idx < len(t)
        ok[ok] = t[idx[ok]] == ts[ok]
        est[idx[ok]] = smo[ok]
        n_smoothed = int(np.unique(idx[ok]).size)
    tt, tru = read(con, "truth", COLS)
    if tt is not None and not np.isfinite(tru).all(axis=1).any():
        tt, tru = None, None  # truth without positions or attitudes (some datasets)
    return t, est, n_smoothed, tt, tru


def nearest(t, t_query):
    i = np.clip(np.searchsorted(t, t_query), 1, len(t) - 1)
    return np.where(np.abs(t[i - 1] - t_query) <= np.abs(t[i] - t_query), i - 1, i)


class Panel:
    """One 3D subplot: a box, its axes, a trail."""

    def __init__(self, fig, pos, title, t, v, frame_ns, trail_s):
        self.ax = fig.add_subplot(1, pos[1], pos[0], projection="3d")
        ok = np.isfinite(v).all(axis=1)
        self.t, self.v = t[ok], v[ok]
        self.idx = nearest(self.t, frame_ns)
        self.frame_ns = frame_ns
        self.trail_ns = int(trail_s * 1e9)
        seen = self.v[self.idx[0]:self.idx[-1] + 1, 4:7]
        lo, hi = seen.min(axis=0), seen.max(axis=0)
        extent = float(max(np.max(hi - lo), 0.2))
        self.scale = 0.1 * extent
        mid = (lo + hi) / 2
        half = extent / 2 + 2 * self.scale
        for setlim, m in zip((self.ax.set_xlim, self.ax.set_ylim, self.ax.set_zlim), mid):
            setlim(m - half, m + half)
        self.ax.set_box_aspect((1, 1, 1))
        self.ax.set_xlabel("x (m)", fontsize=7)
        self.ax.set_ylabel("y (m)", fontsize=7)
        self.ax.set_zlabel("z (m, up)", fontsize=7)
        self.ax.tick_params(labelsize=6)
        self.ax.grid(False)  # a third of the drawing time; the panes and ticks give the depth
        for axis in (self.ax.xaxis, self.ax.yaxis, self.ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        self.ax.set_title(title, fontsize=9)
        self.edges = [self.ax.plot([], [], [], color="0.2", lw=1.0)[0] for _ in EDGES]
        self.axes = [self.ax.plot([], [], [], color=c, lw=2.0)[0] for c in AXIS_COLOURS]
        self.trail = self.ax.plot([], [], [], color="tab:blue", lw=0.8, alpha=0.7)[0]

    def draw(self, k):
        i = self.idx[k]
        q, p = self.v[i, :4], self.v[i, 4:7]
        edges, axes = box_segments(q, p, self.scale)
        for line, seg in zip(self.edges, edges):
            line.set_data_3d(seg[:, 0], seg[:, 1], seg[:, 2])
        for line, seg in zip(self.axes, axes):
            line.set_data_3d(seg[:, 0], seg[:, 1], seg[:, 2])
        first = self.idx[0]
        if self.trail_ns > 0:
            first = max(first, int(np.searchsorted(self.t, self.t[i] - self.trail_ns)))
        tr = self.v[first:i + 1:max(1, (i + 1 - first) // 400), 4:7]  # at most ~400 trail points
        tr = np.vstack([tr, p])
        self.trail.set_data_3d(tr[:, 0], tr[:, 1], tr[:, 2])


def write_gif(fig, panels, clock, set_frame, n, fps, dpi, path):
    """Draws the static part (axes, panes, ticks) once and only the moving lines per frame
    (blitting: several times faster than a full redraw); each frame is quantised to a palette
    right away, so memory stays at about a byte a pixel."""
    from PIL import Image

    moving = [clock] + [line for p in panels for line in p.edges + p.axes + [p.trail]]
    for artist in moving:
        artist.set_animated(True)  # left out of the full draw
    fig.set_dpi(dpi)
    canvas = fig.canvas
    canvas.draw()
    background = canvas.copy_from_bbox(fig.bbox)
    frames = []
    for k in range(n):
        set_frame(k)
        canvas.restore_region(background)
        for p in panels:
            for line in p.edges + p.axes + [p.trail]:
                p.ax.draw_artist(line)
        fig.draw_artist(clock)
        rgb = Image.fromarray(np.asarray(canvas.buffer_rgba())[:, :, :3])
        frames.append(rgb.quantize(colors=128, method=Image.Quantize.FASTOCTREE, dither=Image.Dither.NONE))
    frames[0].save(path, format="GIF", save_all=True, append_images=frames[1:],
                   duration=int(round(1000 / fps)), loop=0, disposal=1)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("recording", help="a recording with estimates (the output of `jumptrack filter`)")
    p.add_argument("-o", "--output", required=True, help="run.gif (Pillow) or run.mp4 (ffmpeg)")
    p.add_argument("--start-s", type=float, default=0.0, help="first time shown, s from the first estimate")
    p.add_argument("--end-s", type=float, default=None, help="last time shown (default: the end)")
    p.add_argument("--fps", type=float, default=15.0, help="frames per second of the replay (default 15)")
    p.add_argument("--speed", type=float, default=1.0, help="recording seconds per replay second (default 1)")
    p.add_argument("--max-frames", type=int, default=600, help="frame cap (default 600)")
    p.add_argument("--trail-s", type=float, default=0.0, help="trail length in s (0: from the start)")
    p.add_argument("--dpi", type=int, default=80, help="resolution (default 80: 800 x 400 pixels)")
    a = p.parse_args()
    ext = os.path.splitext(a.output)[1].lower()
    if ext not in (".gif", ".mp4"):
        p.error(f"-o {a.output}: the name must end in .gif or .mp4")
    if not (a.fps > 0 and a.speed > 0 and a.max_frames >= 1 and a.trail_s >= 0 and a.dpi > 0):
        p.error("--fps, --speed, --dpi must be > 0, --max-frames >= 1, --trail-s >= 0")
    if a.end_s is not None and not a.end_s > a.start_s:
        p.error(f"--end-s {a.end_s} must be after --start-s {a.start_s}")
    if ext == ".mp4" and (shutil.which("ffmpeg") is None or not animation.writers.is_available("ffmpeg")):
        fail("writing an .mp4 needs ffmpeg, which is not installed: `apt-get install ffmpeg` "
             "(Debian's package), or write a .gif instead (-o run.gif, Pillow)")
    out_dir = os.path.dirname(os.path.abspath(a.output))
    if not os.path.isdir(out_dir):
        fail(f"-o {a.output}: the directory {out_dir} does not exist", 2)

    t, est, n_smoothed, tt, tru = load(a.recording)
    t_first, t_last = int(t[0]), int(t[-1])
    duration_s = (t_last - t_first) * 1e-9
    end_s = duration_s if a.end_s is None else min(a.end_s, duration_s)
    if a.start_s < 0 or a.start_s >= end_s:
        fail(f"--start-s {a.start_s}: the recording's estimates span 0 .. {duration_s:.3f} s", 2)
    fps = a.fps
    step_s = a.speed / fps
    n = int(np.floor((end_s - a.start_s) / step_s + 1e-9)) + 1
    if n > a.max_frames:
        fps = a.max_frames * a.speed / (end_s - a.start_s + step_s)
        step_s = a.speed / fps
        n = min(a.max_frames, int(np.floor((end_s - a.start_s) / step_s + 1e-9)) + 1)
        print(f"animate_run.py: note: {a.fps:g} fps would need more than --max-frames {a.max_frames} "
              f"frames: rendering at {fps:.2f} fps")
    frame_ns = t_first + np.round((a.start_s + step_s * np.arange(n)) * 1e9).astype(np.int64)

    source = "smoothed" if n_smoothed == len(t) else (
        "filtered" if n_smoothed == 0 else f"smoothed where present ({n_smoothed} of {len(t)}), else filtered")
    panels_spec = [(f"estimate ({source})", t, est)]
    if tt is not None:
        panels_spec.append(("truth (simulator)", tt, tru))
    fig = plt.figure(figsize=(5 * len(panels_spec), 5))
    panels = [Panel(fig, (i + 1, len(panels_spec)), title, tx, vx, frame_ns, a.trail_s)
              for i, (title, tx, vx) in enumerate(panels_spec)]
    clock = fig.text(0.5, 0.02, "", ha="center", fontsize=9)
    fig.suptitle(f"{os.path.basename(a.recording)}: box = sensor (axes x red, y green, z blue), "
                 f"line = trail", fontsize=9)
    t_render = time.monotonic()
    tmp = a.output + ".part" + ext

    def set_frame(k):
        for panel in panels:
            panel.draw(k)
        clock.set_text(f"t = {(frame_ns[k] - t_first) * 1e-9:7.2f} s   (×{a.speed:g})")

    if ext == ".gif":
        write_gif(fig, panels, clock, set_frame, n, fps, a.dpi, tmp)
    else:
        # codec "h264": Matplotlib then rounds the frame to even sizes and picks yuv420p
        writer = animation.FFMpegWriter(fps=fps, codec="h264")
        with writer.saving(fig, tmp, a.dpi):
            for k in range(n):
                set_frame(k)
                writer.grab_frame()
    plt.close(fig)
    os.replace(tmp, a.output)
    print(f"wrote {a.output}: {n} frames at {fps:.4g} fps, t = {a.start_s:.2f} .. "
          f"{(frame_ns[-1] - t_first) * 1e-9:.2f} s, estimate {source}, "
          f"truth {'beside it' if tt is not None else 'none'}; rendered in {time.monotonic() - t_render:.1f} s")


if __name__ == "__main__":
    main()
