#!/usr/bin/env python3
"""Issue 13's layout move, re-runnable: moves files to their new folders (git mv, skipped when
already moved) and rewrites every include of a moved header in the tree (idempotent).

    scripts/codemods/issue13_layout.py [--includes-only]

Kept for merging branches made before the move: run it again after a merge to fix their includes.
"""
import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[2]

# (old path, new path) of files; headers also give the include rewrite.
MOVES = [
    ("core/include/jumptrack/core/ekf_reference.hpp", "analysis/include/jumptrack/analysis/ekf_reference.hpp"),
    ("core/include/jumptrack/core/calibration.hpp", "analysis/include/jumptrack/analysis/calibration.hpp"),
    ("core/include/jumptrack/core/allan.hpp", "analysis/include/jumptrack/analysis/allan.hpp"),
    ("core/src/ekf_reference.cpp", "analysis/src/ekf_reference.cpp"),
    ("core/src/calibration.cpp", "analysis/src/calibration.cpp"),
    ("core/src/allan.cpp", "analysis/src/allan.cpp"),
    ("firmware/include/jumptrack/app/eval.hpp", "analysis/include/jumptrack/analysis/eval.hpp"),
    ("firmware/include/jumptrack/app/segment_summary.hpp", "analysis/include/jumptrack/analysis/segment_summary.hpp"),
    ("firmware/src/eval.cpp", "analysis/src/eval.cpp"),
    ("firmware/src/segment_summary.cpp", "analysis/src/segment_summary.cpp"),
    ("firmware/include/jumptrack/app/dataset_metrics.hpp", "datasets/include/jumptrack/datasets/dataset_metrics.hpp"),
    ("firmware/src/dataset_metrics.cpp", "datasets/src/dataset_metrics.cpp"),
    ("recording/include/jumptrack/recording/import.hpp", "datasets/include/jumptrack/datasets/import.hpp"),
    ("recording/src/import_internal.hpp", "datasets/src/import_internal.hpp"),
    ("recording/src/import_common.cpp", "datasets/src/import_common.cpp"),
    ("recording/src/import_csv.cpp", "datasets/csv/import_csv.cpp"),
    ("recording/src/import_pyshoe.cpp", "datasets/pyshoe/import_pyshoe.cpp"),
    ("recording/src/import_xio.cpp", "datasets/xio/import_xio.cpp"),
    ("recording/src/import_broad.cpp", "datasets/broad/import_broad.cpp"),
    ("recording/src/import_imutk.cpp", "datasets/imutk/import_imutk.cpp"),
    ("firmware/src/main.cpp", "firmware/cli/main.cpp"),
    # the one JSON writer: eval (analysis) and the dataset metrics use it as well as firmware
    ("firmware/include/jumptrack/app/json.hpp", "analysis/include/jumptrack/analysis/json.hpp"),
    ("firmware/src/json.cpp", "analysis/src/json.cpp"),
]
CLI_DIR_OLD, CLI_DIR_NEW = "firmware/src/cli", "firmware/cli"


def git(*args):
    subprocess.run(["git", "-C", str(ROOT), *args], check=True)


def move(old, new):
    o, n = ROOT / old, ROOT / new
    if o.exists() and not n.exists():
        n.parent.mkdir(parents=True, exist_ok=True)
        git("mv", old, new)


def include_map():
    m = {}
    for old, new in MOVES:
        for prefix in ("core/include/", "firmware/include/", "recording/include/", "analysis/include/",
                       "datasets/include/"):
            if old.startswith(prefix):
                old_inc = old[len(prefix):]
            if new.startswith(prefix):
                new_inc = new[len(prefix):]
        if old.endswith(".hpp") and "/include/" in old:
            m[old_inc] = new_inc
    m["jumptrack/app/status.hpp"] = "jumptrack/core/result.hpp"  # the one result type
    m["cli/commands.hpp"] = "commands.hpp"  # firmware/cli/ includes its own header directly
    return m


def rewrite_includes():
    m = include_map()
    pat = re.compile(r'#include "(' + "|".join(re.escape(k) for k in m) + r')"')
    changed = 0
    for p in ROOT.rglob("*"):
        if p.suffix not in (".cpp", ".hpp", ".h", ".cc") or "build" in p.relative_to(ROOT).parts[:1]:
            continue
        if any(part.startswith(".") for part in p.relative_to(ROOT).parts):
            continue
        s = p.read_text()
        t = pat.sub(lambda mo: f'#include "{m[mo.group(1)]}"', s)
        if t != s:
            p.write_text(t)
            changed += 1
    return changed


SAMPLE = re.compile(r"\b(?:jt::)?hal::(ImuSample|kFlag[A-Za-z]+)\b")


def rewrite_sample_names():
    """ImuSample and its flags live in core (jt::); hal/ keeps using-declarations for its own code."""
    changed = 0
    for top in ("core", "analysis", "datasets", "recording", "firmware", "host_sim", "tests", "bench", "tools"):
        for p in (ROOT / top).rglob("*"):
            if p.suffix not in (".cpp", ".hpp"):
                continue
            s = p.read_text()
            t = SAMPLE.sub(lambda mo: "jt::" + mo.group(1), s)
            t = t.replace('#include "jumptrack/hal/imu_sample.hpp"', '#include "jumptrack/core/imu_sample.hpp"')
            if t != s:
                p.write_text(t)
                changed += 1
    return changed


def main():
    if "--includes-only" not in sys.argv:
        for old, new in MOVES:
            move(old, new)
        cli_old = ROOT / CLI_DIR_OLD
        if cli_old.is_dir():
            for f in sorted(cli_old.iterdir()):
                move(f"{CLI_DIR_OLD}/{f.name}", f"{CLI_DIR_NEW}/{f.name}")
    print(f"issue13_layout.py: includes rewritten in {rewrite_includes()} files, "
          f"hal::ImuSample names in {rewrite_sample_names()}")


if __name__ == "__main__":
    main()
