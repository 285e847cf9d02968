#!/usr/bin/env python3
"""Compares two folders of `jumptrack eval --json` files (tools/golden_outputs.sh).

    tools/compare_outputs.py BEFORE_DIR AFTER_DIR [--rel 1e-6]

Each file must exist in both folders. Files that are byte-identical pass; otherwise every number
must agree within the relative tolerance (absolute below 1e-12) and everything else exactly.
Prints one line per file that differs and exits 1 if any is outside the tolerance.
"""
import argparse
import json
import math
import pathlib
import sys


def walk(a, b, path, rel, diffs):
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            diffs.append(f"{path}: keys differ: {sorted(set(a) ^ set(b))}")
            return
        for k in a:
            walk(a[k], b[k], f"{path}.{k}", rel, diffs)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            diffs.append(f"{path}: length {len(a)} vs {len(b)}")
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, f"{path}[{i}]", rel, diffs)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if a == b or (math.isnan(a) and math.isnan(b)):
            return
        scale = max(abs(a), abs(b))
        if abs(a - b) > max(rel * scale, 1e-12):
            diffs.append(f"{path}: {a!r} vs {b!r} (rel {abs(a - b) / scale:.3g})")
    elif a != b:
        diffs.append(f"{path}: {a!r} vs {b!r}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--rel", type=float, default=1e-6, help="relative tolerance for numbers (default 1e-6)")
    args = ap.parse_args()
    before, after = pathlib.Path(args.before), pathlib.Path(args.after)
    names = sorted({p.name for p in before.glob("*.json")} | {p.name for p in after.glob("*.json")})
    if not names:
        print(f"compare_outputs.py: no .json files in {before} or {after}", file=sys.stderr)
        return 1
    identical, within, bad = 0, 0, 0
    for name in names:
        pa, pb = before / name, after / name
        if not pa.exists() or not pb.exists():
            print(f"{name}: only in {'after' if not pa.exists() else 'before'}")
            bad += 1
            continue
        if pa.read_bytes() == pb.read_bytes():
            identical += 1
            continue
        diffs = []
        walk(json.loads(pa.read_text()), json.loads(pb.read_text()), "", args.rel, diffs)
        if diffs:
            bad += 1
            print(f"{name}: {len(diffs)} differences beyond rel {args.rel:g}")
            for d in diffs[:10]:
                print(f"  {d}")
        else:
            within += 1
            print(f"{name}: not byte-identical, all numbers within rel {args.rel:g}")
    print(f"compare_outputs.py: {identical} identical, {within} within tolerance, {bad} different, of {len(names)}")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
