#!/usr/bin/python3
"""Leave-one-trial-out cross-validation of the BROAD motion aiding (issue 17).

What is tuned: the keys of GRID (configs/broad.toml holds the rest). Every grid point runs on
every shared BROAD trial with the production binary (`jumptrack filter --config
configs/broad.toml --set ...`, scored by `jumptrack eval`: inclination RMSE during movement,
smoothed, as a ratio to the best of Madgwick / Mahony 6D at BROAD's common setting,
published_6d.csv), then

  in-sample:        the grid point with the lowest mean ratio over all trials (what ships),
  cross-validated:  for each trial, the grid point with the lowest mean ratio over the others,
                    scored on the left-out trial (a fold never sees its own trial),
  shipped:          configs/broad.toml as it is (it should equal in-sample),
  before:           configs/broad.toml without the motion aiding (issue 17's starting point).

Prints the per-trial table (filtered / smoothed degrees, and in brackets the segments whose
smoothing the divergence guard rejected / all segments) with the peers' number, each fold's
choice, the in-sample choice and one `loocv:` summary line of mean ratios to the peers.

  tools/loocv_broad.py [BUILD_DIR]          (default build/release; about 4 min on 2 cores)
  LOOCV_GRID=small tools/loocv_broad.py     (2 points, a quick look; not the tuning)
  LOOCV_GRID=rate tools/loocv_broad.py      (36 points with the rate-dependent b_w walk, ~6 min)

Data: JT_SHARED_DATA_DIR, /work/shared/data or ../shared/data (broad_omc/); missing data is a
skip (exit 0), a missing binary an error (exit 1).
"""
import csv
import itertools
import json
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from loocv_common import REPO, data_dir as shared_dir, run as run_tool  # noqa: E402


def data_dir():
    return shared_dir("broad_omc")


def run(cmd):
    return run_tool(cmd, "loocv_broad.py")


GRID = {
    "filter.motion.velocity_sigma_mps": ["0.025", "0.05", "0.1", "0.2"],
    "filter.process_noise.bias_rate_walk_radps_per_sqrts": ["1e-5", "3e-5", "1e-4"],
    "filter.motion.accel_gate_nis": ["10.83", "30"],
}
# With the rate-dependent b_w walk as a fourth key (docs/accuracy.md: it does not generalise).
RATE_GRID = {
    "filter.motion.velocity_sigma_mps": ["0.025", "0.05", "0.1"],
    "filter.process_noise.bias_rate_walk_radps_per_sqrts": ["1e-5", "3e-5"],
    "filter.process_noise.bias_rate_walk_per_rate_per_sqrts": ["0", "1e-4", "3e-4"],
    "filter.motion.accel_gate_nis": ["10.83", "30"],
}
SMALL_GRID = {
    "filter.motion.velocity_sigma_mps": ["0.1"],
    "filter.process_noise.bias_rate_walk_radps_per_sqrts": ["3e-5", "1e-4"],
    "filter.motion.accel_gate_nis": ["30"],
}
BEFORE = ["--set", "filter.motion.velocity_sigma_mps=0", "--set", "filter.motion.accel_gate_nis=0",
          "--set", "filter.motion.accel_clip_mps2=0", "--set",
          "filter.process_noise.bias_rate_walk_radps_per_sqrts=1e-5", "--set",
          "filter.process_noise.bias_rate_walk_per_rate_per_sqrts=0"]


def score(jt, db, out, args):
    run([jt, "filter", db, "-o", out, "--config", os.path.join(REPO, "configs", "broad.toml"),
         "--overwrite", "-q"] + args)
    d = json.loads(run([jt, "eval", out, "--json"]))["dataset"]
    m = d["metrics"]["inclination_rmse_deg"]
    return {"filtered": m["filtered"], "smoothed": m["smoothed"],
            "rejected": d["rejected_segments"], "segments": d["segments"]}


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "build", "release")
    jt = os.path.join(build, "firmware", "jumptrack")
    if not os.access(jt, os.X_OK):
        print("loocv_broad.py: %s not found: build it first" % jt, file=sys.stderr)
        return 1
    data = data_dir()
    if data is None:
        print("loocv_broad.py: SKIP: broad_omc data not found (set JT_SHARED_DATA_DIR)")
        return 0
    with open(os.path.join(data, "published_6d.csv")) as f:
        peers = {r["trial"]: float(r["best_common_deg"]) for r in csv.DictReader(f)}
    trials = sorted(t for t in os.listdir(data) if os.path.isdir(os.path.join(data, t)))
    grid = {"small": SMALL_GRID, "rate": RATE_GRID}.get(os.environ.get("LOOCV_GRID", ""), GRID)
    keys = list(grid)
    points = list(itertools.product(*(grid[k] for k in keys)))
    tmp = tempfile.mkdtemp(prefix="loocv_broad.")
    try:
        dbs = {}
        for t in trials:
            dbs[t] = os.path.join(tmp, t[:2] + ".db")
            run([jt, "import", "broad", os.path.join(data, t), "-o", dbs[t], "--overwrite", "-q"])
        out = os.path.join(tmp, "f.db")
        res = {}  # (point index or name, trial) -> score
        for i, p in enumerate(points):
            args = sum((["--set", "%s=%s" % (k, v)] for k, v in zip(keys, p)), [])
            for t in trials:
                res[(i, t)] = score(jt, dbs[t], out, args)
        for t in trials:
            res[("shipped", t)] = score(jt, dbs[t], out, [])
            res[("before", t)] = score(jt, dbs[t], out, BEFORE)
    finally:
        shutil.rmtree(tmp)

    def ratio(i, t):
        return res[(i, t)]["smoothed"] / peers[t]

    def mean_ratio(i, ts):
        return sum(ratio(i, t) for t in ts) / len(ts)

    best = min(range(len(points)), key=lambda i: mean_ratio(i, trials))
    cv = {}
    for t in trials:
        others = [u for u in trials if u != t]
        cv[t] = min(range(len(points)), key=lambda i: mean_ratio(i, others))

    def cell(s):
        return "%.2f / %.2f (%d/%d)" % (s["filtered"], s["smoothed"], s["rejected"], s["segments"])

    print("| trial | peers 6D (°) | before | in-sample | cross-validated | shipped | fold's choice |")
    print("|---|---|---|---|---|---|---|")
    for t in trials:
        print("| %s | %.2f | %s | %s | %s | %s | %s |" % (
            t[:2], peers[t], cell(res[("before", t)]), cell(res[(best, t)]),
            cell(res[(cv[t], t)]), cell(res[("shipped", t)]),
            ", ".join("%s=%s" % (k.split(".")[-1], v) for k, v in zip(keys, points[cv[t]]))))
    n = len(trials)
    cv_ratio = sum(ratio(cv[t], t) for t in trials) / n
    met = sum(1 for t in trials if res[(cv[t], t)]["smoothed"] <= peers[t])
    print("\nin-sample choice: " + ", ".join("%s = %s" % (k, v) for k, v in zip(keys, points[best])))
    print("loocv: cv_mean_ratio %.3f in_sample_mean_ratio %.3f shipped_mean_ratio %.3f "
          "before_mean_ratio %.3f cv_at_or_below_peers %d/%d" % (
              cv_ratio, mean_ratio(best, trials), mean_ratio("shipped", trials),
              mean_ratio("before", trials), met, n))
    return 0


if __name__ == "__main__":
    sys.exit(main())
