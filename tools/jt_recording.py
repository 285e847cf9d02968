#!/usr/bin/python3
"""Read a jumptrack recording's tables into numpy arrays by column name (docs/recording-format.md).

    from jt_recording import read_table
    est = read_table(con, "estimate")   # {"time_ns": ..., "pos_x_m": ..., "var_pos_x_m2": ...} or None

`estimate` and `smoothed` come from either store: the REAL columns of `estimate` / `smoothed`
(log.estimate_detail = "full", and every file before format_version 4) or the float32 blocks of
`estimate_packed` / `smoothed_packed` (the default from format_version 4), decoded the way the C++
reader decodes them: q, vel, pos per sample; the other states and the variances linear between
the key samples. NULL reads as NaN. Rows in time order.

As a command, it runs SQL on a recording with `estimate` and `smoothed` decoded into their
columns, whichever store holds them (output as the sqlite3 tool's: values separated by |):

    tools/jt_recording.py REC.db "SELECT avg(zero_velocity) FROM estimate WHERE time_ns < 5e9"
    tools/jt_recording.py --json REC.db "SELECT ..."     # as sqlite3 -json: a list of objects
"""
import sqlite3
import sys

import numpy as np

FAST_STATES = [0, 1, 2, 3, 7, 8, 9, 10, 11, 12]  # packed.hpp kFastStates: q, vel, pos
N_STATES = 25
ZERO_VELOCITY_BIT = 1 << 15
STATUS_MASK = ZERO_VELOCITY_BIT - 1


def _tables(con):
    return {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}


def _columns(con, name):
    return [r[1] for r in con.execute(f"PRAGMA table_info({name})")]


def _sql_table(con, name, where="", args=()):
    cols = _columns(con, name)
    rows = con.execute(f"SELECT * FROM {name} {where} ORDER BY time_ns, rowid", args).fetchall()
    out = {}
    for i, c in enumerate(cols):
        col = [r[i] for r in rows]
        try:
            out[c] = np.array([np.nan if v is None else v for v in col], dtype=float)
        except (TypeError, ValueError):
            out[c] = col
    return out


def _decode_packed(con, packed, cols):
    """Column arrays of the rows of a packed table, named as the row table `cols`."""
    states = cols[1:1 + N_STATES]
    variances = cols[1 + N_STATES:1 + 2 * N_STATES]
    slow_names = [s for i, s in enumerate(states) if i not in FAST_STATES] + variances
    parts = {c: [] for c in cols}
    for t0, n, seg, key_blob, off, flags, fast, slow in con.execute(
            f"SELECT time_ns, samples, segment_id, keys, offset_ns, flags, fast, slow "
            f"FROM {packed} ORDER BY time_ns, rowid"):
        keys = np.frombuffer(key_blob, "<u2").astype(np.int64)
        f = np.frombuffer(fast, "<f4", n * len(FAST_STATES)).reshape(n, len(FAST_STATES))
        s = np.frombuffer(slow, "<f4", len(keys) * len(slow_names)).reshape(len(keys), len(slow_names))
        fl = np.frombuffer(flags, "<u2", n).astype(np.int64)
        parts["time_ns"].append(np.int64(t0) + np.frombuffer(off, "<u4", n).astype(np.int64))
        for j, i in enumerate(FAST_STATES):
            parts[states[i]].append(f[:, j].astype(float))
        idx = np.arange(n)
        for j, c in enumerate(slow_names):
            parts[c].append(np.interp(idx, keys, s[:, j].astype(float)))
        parts["zero_velocity"].append(((fl & ZERO_VELOCITY_BIT) != 0).astype(np.int64))
        parts["status"].append(fl & STATUS_MASK)
        if "segment_id" in parts:
            parts["segment_id"].append(np.full(n, seg, dtype=np.int64))
    return {c: (np.concatenate(v) if v else np.zeros(0)) for c, v in parts.items()}


def read_table(con, name, where="", args=()):
    """The table's columns as arrays (None when the file has no such table). For estimate and
    smoothed, `where` applies to the row table only; filter packed rows after reading."""
    tables = _tables(con)
    if name not in tables:
        return None
    out = _sql_table(con, name, where, args)
    packed = name + "_packed"
    if name in ("estimate", "smoothed") and packed in tables and len(out.get("time_ns", [])) == 0:
        out = _decode_packed(con, packed, _columns(con, name))
    return out


INTEGER_COLUMNS = ("time_ns", "zero_velocity", "status", "segment_id")


def open_decoded(path):
    """An in-memory connection where every table of `path` can be queried by its name, with
    estimate and smoothed decoded (temporary tables) from whichever store holds them."""
    con = sqlite3.connect(":memory:")
    src = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    con.execute(f"ATTACH DATABASE 'file:{path}?mode=ro' AS rec")
    for (name,) in src.execute("SELECT name FROM sqlite_master WHERE type = 'table'").fetchall():
        if name in ("estimate", "smoothed"):
            cols = _columns(src, name)
            d = read_table(src, name)
            con.execute(f"CREATE TEMP TABLE {name} ({', '.join(cols)})")
            n = len(d["time_ns"])
            data = [d[c].astype(np.int64).tolist() if c in INTEGER_COLUMNS
                    else [None if v != v else v for v in d[c].tolist()] for c in cols]
            con.executemany(f"INSERT INTO {name} VALUES ({', '.join('?' * len(cols))})",
                            zip(*data) if n else [])
        else:
            con.execute(f"CREATE TEMP VIEW {name} AS SELECT * FROM rec.{name}")
    src.close()
    return con


def _cell(v):
    return "" if v is None else str(v)


def main(argv):
    as_json = len(argv) > 1 and argv[1] == "--json"
    if as_json:
        argv = argv[:1] + argv[2:]
    if len(argv) != 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        con = open_decoded(argv[1])
        cur = con.execute(argv[2])
        if as_json:
            import json
            names = [d[0] for d in cur.description]
            print(json.dumps([dict(zip(names, row)) for row in cur]))
            return 0
        for row in cur:
            print("|".join(_cell(v) for v in row))
    except sqlite3.Error as e:
        print(f"jt_recording.py: {argv[1]}: {e}", file=sys.stderr)
        return 3
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
