#!/usr/bin/python3
"""Leave-one-trial-out cross-validation of configs/pyshoe.toml's tuning (issue 16).

What is tuned: the rest detector keys and the IMU's σ of GRID (configs/pyshoe.toml holds the
rest). Every grid
point runs on every shared trial with the production binary (`jumptrack filter --config
configs/pyshoe.toml --set ...`, scored by `jumptrack eval`: smoothed 2-D ARMSE), then

  in-sample:        the grid point with the lowest mean over all 21 trials (what ships, or a
                    point within 0.5 mm of it: docs/accuracy.md#pyshoe-cross-validated),
  cross-validated:  for each trial, the grid point with the lowest mean over the other 20,
                    scored on the left-out trial (a fold never sees its own trial),
  labels:           the dataset's zv_shoe_opt labels (--rest-from-truth): the filter alone,
                    with configs/pyshoe.toml; "labels, cross-validated": the same with the
                    filter keys of FILTER_GRID chosen per fold on the other 20 trials,
  shipped:          configs/pyshoe.toml as it is (within 0.5 mm of in-sample),
  before:           the detector before issue 16 (threshold 3e6, no adaptive cap), with
                    today's filter keys.

Prints the per-trial table in mm with PyShoe's published err_shoe_m, the means, each fold's
choice, and one `loocv:` summary line (tests/cli/loocv_test.sh reads it).

  tools/loocv_pyshoe.py [BUILD_DIR]         (default build/release; about 3 min on 2 cores)
  LOOCV_GRID=small tools/loocv_pyshoe.py    (2 points, for a quick look; not the tuning)
  LOOCV_GRID_JSON='{"KEY": ["V1", "V2"]}' ... (replaces or adds grid keys: a study, not the tuning)
  LOOCV_SCORES=FILE ...                     (also writes every run's score as JSON)

Data: JT_SHARED_DATA_DIR, /work/shared/data or ../shared/data (pyshoe_vicon_foot/); missing data
is a skip (exit 0), a missing binary an error (exit 1).
"""
import concurrent.futures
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
    return shared_dir("pyshoe_vicon_foot")


def run(cmd):
    return run_tool(cmd, "loocv_pyshoe.py")

# The tuned keys and their candidate values (the rest as configs/pyshoe.toml). The IMU's σ come
# with their random walks by configs/pyshoe.toml's rule: the largest walk whose update stays under
# the conditioning cap, W = σ·√(cap / dt) (200 Hz, cap 1e6), to two significant digits.
FILTER_GRID = {
    "rate_sigma": ["0.02", "0.04"],
    "accel_sigma": ["0.35", "0.7"],
    "filter.measurement_noise.zero_velocity_mps": ["0.01", "0.02", "0.04"],
}
# The adaptive cap stays at configs/pyshoe.toml's 50: every fold chose it in the 9- and 48-point
# grids of issue 16 (cap 50 / 70 / 100), and dropping it halves the run time (CI).
GRID = dict({
    "rest_detector.threshold": ["5e5", "1e6"],
    "rest_detector.threshold_per_radps": ["0", "1e6"],
}, **FILTER_GRID)
SMALL_FILTER_GRID = {
    "rate_sigma": ["0.04"],
    "accel_sigma": ["0.7"],
    "filter.measurement_noise.zero_velocity_mps": ["0.02"],
}
SMALL_GRID = dict({
    "rest_detector.threshold": ["5e5", "1e6"],
    "rest_detector.threshold_per_radps": ["1e6"],
}, **SMALL_FILTER_GRID)
WALK_PER_SIGMA = (1e6 * 200.0) ** 0.5  # √(cap / dt)


def sets_of(key, value):
    """The --set options of one grid coordinate."""
    if key == "rate_sigma":
        return ["--set", "filter.measurement_noise.rate_radps=" + value, "--set",
                "filter.process_noise.rate_walk_radps_per_sqrts=%.2g" % (
                    float(value) * WALK_PER_SIGMA)]
    if key == "accel_sigma":
        return ["--set", "filter.measurement_noise.accel_xy_mps2=" + value, "--set",
                "filter.measurement_noise.accel_z_mps2=" + value, "--set",
                "filter.process_noise.accel_walk_mps2_per_sqrts=%.2g" % (
                    float(value) * WALK_PER_SIGMA)]
    return ["--set", "%s=%s" % (key, value)]


# The detector before issue 16 (threshold 3e6, no cap, a trailing window), for comparison; not a
# grid point.
BEFORE = ["--set", "rest_detector.threshold=3e6", "--set", "rest_detector.adaptive_cap_ratio=0",
          "--set", "rest_detector.adaptive_center_samples=0", "--set",
          "rest_detector.lookahead_samples=4", "--set", "rest_detector.threshold_per_radps=0"]


def armse_mm(jt, db, work, args):
    out = db[:-3] + ".f.db"
    run([jt, "filter", db, "-o", out, "--config", os.path.join(REPO, "configs", "pyshoe.toml"),
         "--overwrite", "-q"] + args)
    m = json.loads(run([jt, "eval", out, "--json"]))["dataset"]["metrics"]["armse_2d_m"]
    return 1000.0 * m["smoothed"]


def main():
    build = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "build", "release")
    jt = os.path.join(build, "firmware", "jumptrack")
    if not os.access(jt, os.X_OK):
        sys.exit("loocv_pyshoe.py: %s not found: build it first (cmake --build %s -j2 --target "
                 "jumptrack)" % (jt, build))
    data = data_dir()
    if data is None:
        print("loocv_pyshoe.py: no shared data with pyshoe_vicon_foot (../shared/data, or set "
              "JT_SHARED_DATA_DIR): skipped")
        return 0
    small = os.environ.get("LOOCV_GRID") == "small"
    grid = dict(SMALL_GRID if small else GRID)
    # LOOCV_GRID_JSON='{"KEY": ["V", ...], ...}': replaces or adds grid keys (the studies of
    # docs/accuracy.md#pyshoe-cross-validated); rate_sigma / accel_sigma as in FILTER_GRID
    if os.environ.get("LOOCV_GRID_JSON"):
        grid.update(json.loads(os.environ["LOOCV_GRID_JSON"]))
    keys = list(grid)
    points = list(itertools.product(*(grid[k] for k in keys)))
    # The filter alone: the dataset's labels as the detector, the filter keys cross-validated.
    lgrid = SMALL_FILTER_GRID if small else FILTER_GRID
    lkeys = list(lgrid)
    lpoints = list(itertools.product(*(lgrid[k] for k in lkeys)))
    with open(os.path.join(data, "trials_summary.csv")) as f:
        published = {r["trial"]: 1000.0 * float(r["err_shoe_m"]) for r in csv.DictReader(f)}
    trials = sorted(published)
    work = tempfile.mkdtemp(prefix="loocv_pyshoe.")
    try:
        score = {}  # (trial, point index) -> mm
        lscore = {}  # (trial, label-grid point index) -> mm
        labels, shipped, before = {}, {}, {}

        def one_trial(t):
            db = os.path.join(work, t + ".db")
            run([jt, "import", "pyshoe", os.path.join(data, t + ".csv"), "-o", db, "-q"])
            r = {"labels": armse_mm(jt, db, work, ["--rest-from-truth"]),
                 "shipped": armse_mm(jt, db, work, []),
                 "before": armse_mm(jt, db, work, BEFORE)}
            for i, p in enumerate(points):
                sets = []
                for k, v in zip(keys, p):
                    sets += sets_of(k, v)
                r[i] = armse_mm(jt, db, work, sets)
            for i, p in enumerate(lpoints):
                sets = ["--rest-from-truth"]
                for k, v in zip(lkeys, p):
                    sets += sets_of(k, v)
                r[("labels", i)] = armse_mm(jt, db, work, sets)
            os.remove(db)
            return t, r

        # The trials on every core (each run is its own process).
        with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            for t, r in pool.map(one_trial, trials):
                labels[t], shipped[t], before[t] = r["labels"], r["shipped"], r["before"]
                for i in range(len(points)):
                    score[(t, i)] = r[i]
                for i in range(len(lpoints)):
                    lscore[(t, i)] = r[("labels", i)]
    finally:
        shutil.rmtree(work, ignore_errors=True)

    if os.environ.get("LOOCV_SCORES"):
        with open(os.environ["LOOCV_SCORES"], "w") as f:
            json.dump({"keys": keys, "points": points, "published": published, "labels": labels,
                       "shipped": shipped, "before": before,
                       "score": {"%s|%d" % k: v for k, v in score.items()}}, f, indent=1)

    def best(train, sc=score, n_points=len(points)):
        return min(range(n_points), key=lambda i: sum(sc[(t, i)] for t in train) / len(train))

    def lbest(train):
        return best(train, lscore, len(lpoints))

    def name(i):
        return " ".join("%s=%s" % (k.split(".")[-1], v) for k, v in zip(keys, points[i]))

    def lname(i):
        return " ".join("%s=%s" % (k.split(".")[-1], v) for k, v in zip(lkeys, lpoints[i]))

    chosen_all = best(trials)
    lchosen_all = lbest(trials)
    print("| trial | PyShoe | ours in-sample | ours cross-validated | ours with labels | "
          "labels, cross-validated | configs/pyshoe.toml | before issue 16 | fold's choice |")
    print("|---|---|---|---|---|---|---|---|---|")
    n = len(trials)
    s = {"p": 0.0, "in": 0.0, "cv": 0.0, "lab": 0.0, "lab_cv": 0.0, "ship": 0.0, "before": 0.0}
    over, worst, worst_t, le_cv, le_in, le_lab, le_lab_cv = 0, 0.0, "", 0, 0, 0, 0
    for t in trials:
        others = [u for u in trials if u != t]
        fold, lfold = best(others), lbest(others)
        p, i_in, cv = published[t], score[(t, chosen_all)], score[(t, fold)]
        lab_cv = lscore[(t, lfold)]
        choice = [] if fold == chosen_all else [name(fold)]
        if lfold != lchosen_all:
            choice.append("labels: " + lname(lfold))
        print("| %s | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %s |" % (
            t, p, i_in, cv, labels[t], lab_cv, shipped[t], before[t],
            "; ".join(choice) if choice else "same"))
        s["p"] += p
        s["in"] += i_in
        s["cv"] += cv
        s["lab"] += labels[t]
        s["lab_cv"] += lab_cv
        s["ship"] += shipped[t]
        s["before"] += before[t]
        over += cv > 2.0 * p
        le_cv += cv <= p
        le_in += i_in <= p
        le_lab += labels[t] <= p
        le_lab_cv += lab_cv <= p
        if cv / p > worst:
            worst, worst_t = cv / p, t
    m = {k: v / n for k, v in s.items()}
    print("| mean of %d | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | %.1f | |" % (
        n, m["p"], m["in"], m["cv"], m["lab"], m["lab_cv"], m["ship"], m["before"]))
    print()
    print("in-sample choice (all %d trials): %s" % (n, name(chosen_all)))
    print("labels, in-sample choice of the filter keys: %s" % lname(lchosen_all))
    print("cross-validated: %d/%d trials at or below PyShoe, %d above 2x PyShoe (worst %s, "
          "%.2fx); in-sample: %d/%d; labels: %d/%d, labels cross-validated: %d/%d" % (
              le_cv, n, over, worst_t, worst, le_in, n, le_lab, n, le_lab_cv, n))
    print("in-sample mean %.1f %% below the cross-validated one" % (100.0 * (1 - m["in"] / m["cv"])))
    print("loocv: trials=%d grid=%d pyshoe_mm=%.2f in_sample_mm=%.2f cv_mm=%.2f labels_mm=%.2f "
          "shipped_mm=%.2f before_mm=%.2f over_2x=%d worst_ratio=%.3f labels_grid=%d "
          "labels_cv_mm=%.2f labels_le=%d labels_cv_le=%d" % (
              n, len(points), m["p"], m["in"], m["cv"], m["lab"], m["ship"], m["before"], over,
              worst, len(lpoints), m["lab_cv"], le_lab, le_lab_cv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
