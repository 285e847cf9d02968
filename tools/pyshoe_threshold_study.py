#!/usr/bin/python3
"""How far a per-trial choice of the rest threshold could take configs/pyshoe.toml (issue 16).

For each shared PyShoe trial: the smoothed 2-D ARMSE with configs/pyshoe.toml at each floor
threshold of THRESHOLDS (everything else as shipped, the motion-intensity floor included), the
best of them (an oracle that knows the trial's truth), and two numbers from the truth alone:

  still:   the ARMSE of an estimate that never moves (the first position held; PyShoe's metric
           with no rotation), i.e. what calling the whole trial rest scores at best,
  labels:  the fraction of samples the dataset's zv_shoe_opt labels call rest.

Prints the per-trial table in mm, the oracle's mean and the shipped mean. The oracle is a bound
for any rule that picks one threshold per trial (a motion-type classifier, as issue 16 suggests),
not a result: it is tuned on each trial's own truth.

--fit also tries such rules: log10 threshold = c0 + c1 x (log10 feature - its mean over the 21),
one per-trial motion feature at a time (percentiles of |w|, of ||f| - g|, of the SHOE statistic
over 5 samples, the mean |w|, the fraction of samples above 1 rad/s), the ARMSE between grid
thresholds interpolated in log threshold, c0 and c1 on a grid; each is scored by
leave-one-trial-out (c0, c1 chosen on the other 20), as is one threshold chosen from the same
grid. STUDY_SET='KEY=VALUE;...' adds --set overrides to every filter run (e.g.
'rest_detector.threshold_per_radps=0': the detector without the intensity floor).

  tools/pyshoe_threshold_study.py [--fit] [BUILD_DIR]   (default build/release; 30-60 s, 2 cores)

Data: JT_SHARED_DATA_DIR, /work/shared/data or ../shared/data; missing data is a skip (exit 0).
"""
import concurrent.futures
import csv
import json
import math
import os
import shutil
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from loocv_common import REPO, data_dir, run as run_tool  # noqa: E402

THRESHOLDS = ["1.25e5", "2.5e5", "5e5", "1e6", "2e6", "4e6", "1e7", "3e7", "1e8"]
SHIPPED = "5e5"  # configs/pyshoe.toml's rest_detector.threshold


def run(cmd):
    return run_tool(cmd, "pyshoe_threshold_study.py")


def still_and_labels(path):
    """ARMSE of the never-moving estimate (m) and the labels' rest fraction, from the CSV."""
    with open(path) as f:
        rows = csv.DictReader(f)
        x0 = y0 = None
        total, n, rest = 0.0, 0, 0
        for r in rows:
            x, y = float(r["vicon_x_m"]), float(r["vicon_y_m"])
            if x0 is None:
                x0, y0 = x, y
            total += math.sqrt(((x - x0) ** 2 + (y - y0) ** 2) / 2.0)
            rest += int(float(r["zv_shoe_opt"]))
            n += 1
    return total / n, rest / n


def features(path):
    """Per-trial motion features of one CSV (numpy)."""
    import numpy as np
    cols = ["acc_x_mps2", "acc_y_mps2", "acc_z_mps2", "gyro_x_radps", "gyro_y_radps",
            "gyro_z_radps"]
    with open(path) as f:
        header = f.readline().strip().split(",")
    a = np.loadtxt(path, delimiter=",", skiprows=1, usecols=[header.index(c) for c in cols])
    acc, gyr = a[:, 0:3], a[:, 3:6]
    w = np.linalg.norm(gyr, axis=1)
    f = np.linalg.norm(acc, axis=1)
    # SHOE over 5 samples with configs/pyshoe.toml's sigmas and g (rest_detector.hpp)
    k, g = 5, 9.8029
    win_a = np.lib.stride_tricks.sliding_window_view(acc, k, axis=0)  # (n-k+1, 3, k)
    win_w = np.lib.stride_tricks.sliding_window_view(gyr, k, axis=0)
    mean = win_a.mean(axis=2)
    mean /= np.linalg.norm(mean, axis=1, keepdims=True)
    dev = win_a - g * mean[:, :, None]
    t = ((dev ** 2).sum(axis=(1, 2)) / 0.00098 ** 2 +
         (win_w ** 2).sum(axis=(1, 2)) / 8.7266463e-5 ** 2) / k
    return {"|w| p95": np.percentile(w, 95), "|w| p99": np.percentile(w, 99),
            "||f|-g| p95": np.percentile(np.abs(f - g), 95), "T p10": np.percentile(t, 10),
            "T p50": np.median(t), "T p90": np.percentile(t, 90), "mean |w|": w.mean(),
            "|w| > 1 rad/s": (w > 1.0).mean()}


def fit(scores, data):
    """Leave-one-trial-out of one threshold per grid, and of log-linear rules on each feature."""
    import numpy as np
    trials = sorted(scores)
    lt = np.log10([float(th) for th in THRESHOLDS])
    y = {t: np.array([scores[t][th] for th in THRESHOLDS]) for t in trials}

    def at(t, l):
        return float(np.interp(np.clip(l, lt[0], lt[-1]), lt, y[t]))

    def loo(choose, score):
        return np.mean([score(t, choose([u for u in trials if u != t])) for t in trials])

    one = loo(lambda tr: min(lt, key=lambda l: np.mean([at(u, l) for u in tr])), at)
    print("\nfit: one threshold of the grid: cross-validated %.1f mm" % one)
    feats = {t: features(os.path.join(data, t + ".csv")) for t in trials}
    names = list(feats[trials[0]])
    print("\n| trial | " + " | ".join(names) + " |")
    print("|---|" + "---|" * len(names))
    for t in trials:
        print("| %s | %s |" % (t, " | ".join("%.3g" % feats[t][n] for n in names)))
    print()
    c0s, c1s = np.linspace(4.0, 9.0, 51), np.linspace(-4.0, 4.0, 81)
    for name in names:
        x = {t: np.log10(feats[t][name]) for t in trials}
        xm = np.mean(list(x.values()))

        def best(tr):
            return min(((c0, c1) for c0 in c0s for c1 in c1s),
                       key=lambda c: np.mean([at(u, c[0] + c[1] * (x[u] - xm)) for u in tr]))

        c0, c1 = best(trials)
        ins = np.mean([at(u, c0 + c1 * (x[u] - xm)) for u in trials])
        cv = loo(best, lambda t, c: at(t, c[0] + c[1] * (x[t] - xm)))
        print("fit: %-14s in-sample %.1f mm (c0 %.2f, c1 %+.2f), cross-validated %.1f mm" % (
            name, ins, c0, c1, cv))


def main():
    args = [a for a in sys.argv[1:] if a != "--fit"]
    do_fit = len(args) < len(sys.argv) - 1
    build = args[0] if args else os.path.join(REPO, "build", "release")
    jt = os.path.join(build, "firmware", "jumptrack")
    if not os.access(jt, os.X_OK):
        sys.exit("pyshoe_threshold_study.py: %s not found: build it first (cmake --build %s -j2 "
                 "--target jumptrack)" % (jt, build))
    data = data_dir("pyshoe_vicon_foot")
    if data is None:
        print("pyshoe_threshold_study.py: no shared data with pyshoe_vicon_foot: skipped")
        return 0
    with open(os.path.join(data, "trials_summary.csv")) as f:
        published = {r["trial"]: 1000.0 * float(r["err_shoe_m"]) for r in csv.DictReader(f)}
    extra = []
    for kv in filter(None, os.environ.get("STUDY_SET", "").split(";")):
        extra += ["--set", kv.strip()]
    work = tempfile.mkdtemp(prefix="pyshoe_threshold_study.")

    def one_trial(t):
        db = os.path.join(work, t + ".db")
        out = os.path.join(work, t + ".f.db")
        run([jt, "import", "pyshoe", os.path.join(data, t + ".csv"), "-o", db, "-q"])
        score = {}
        for th in THRESHOLDS:
            run([jt, "filter", db, "-o", out, "--config",
                 os.path.join(REPO, "configs", "pyshoe.toml"), "--overwrite", "-q", "--set",
                 "rest_detector.threshold=" + th] + extra)
            m = json.loads(run([jt, "eval", out, "--json"]))["dataset"]["metrics"]
            score[th] = 1000.0 * m["armse_2d_m"]["smoothed"]
        os.remove(db)
        return t, score

    try:
        with concurrent.futures.ThreadPoolExecutor(max_workers=os.cpu_count() or 2) as pool:
            scores = dict(pool.map(one_trial, sorted(published)))
    finally:
        shutil.rmtree(work, ignore_errors=True)

    print("| trial | PyShoe | " + " | ".join(THRESHOLDS) + " | best | still | labels rest |")
    print("|---|---|" + "---|" * len(THRESHOLDS) + "---|---|---|")
    oracle = shipped = 0.0
    for t in sorted(scores):
        s = scores[t]
        best = min(THRESHOLDS, key=lambda th: s[th])
        still, rest = still_and_labels(os.path.join(data, t + ".csv"))
        oracle += s[best]
        shipped += s[SHIPPED]
        print("| %s | %.1f | %s | %s: %.1f | %.1f | %.2f |" % (
            t, published[t], " | ".join("%.1f" % s[th] for th in THRESHOLDS), best, s[best],
            1000.0 * still, rest))
    n = len(scores)
    print("\nthreshold_study: trials=%d pyshoe_mm=%.2f shipped_mm=%.2f oracle_mm=%.2f" % (
        n, sum(published.values()) / n, shipped / n, oracle / n))
    if do_fit:
        fit(scores, data)
    return 0


if __name__ == "__main__":
    sys.exit(main())
