#!/usr/bin/env bash
# Accuracy of the forward filter on simulated recordings (the table in docs/accuracy.md).
#   tools/accuracy_sim.sh [BUILD_DIR]     (default build/release)
# For each motion and seed: sim, filter (seed setup, and with the true sensor errors as
# calibration; forward filter and RTS smoother), eval --json; one markdown table row per run.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
B=${1:-build/release}
J=$B/firmware/jumptrack
[[ -x $J ]] || { echo "accuracy_sim.sh: $J not found: build first (scripts/demo.sh or cmake --build $B)" >&2; exit 1; }
OUT=$(mktemp -d)
trap 'rm -rf "$OUT"' EXIT
echo "| motion | seed | calibration | orientation RMS (deg) | inclination RMS (deg) | position RMS (m) | position max (m) | velocity RMS (m/s) | smoothed position RMS (m) | smoothed velocity RMS (m/s) |"
echo "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"
for motion in cube jump; do
  for seed in 1 2 3; do
    "$J" sim "$motion" --seed "$seed" -o "$OUT/$motion$seed.db" > /dev/null
    for cal in none truth; do
      flag=(); [[ $cal == truth ]] && flag=(--calibration-from-truth)
      "$J" filter "$OUT/$motion$seed.db" -o "$OUT/$motion$seed-$cal.db" -q "${flag[@]}"
      "$J" eval "$OUT/$motion$seed-$cal.db" --json | /usr/bin/python3 -c '
import json, sys
r = json.load(sys.stdin)
m, s, c = sys.argv[1:4]
k = ["orientation_rms_deg", "inclination_rms_deg", "position_rms_m", "position_max_m", "velocity_rms_mps"]
sm = r.get("smoothed", r)
print("| %s | %s | %s | %.3f | %.3f | %.4f | %.4f | %.4f | %.4f | %.4f |" % (m, s, c, *[r[x] for x in k], sm["position_rms_m"], sm["velocity_rms_mps"]))
' "$motion" "$seed" "$cal"
    done
  done
done
