#!/usr/bin/env bash
# Writes `jumptrack eval --json` of every shared recording (with its dataset's configuration,
# with and without the dataset's rest labels where it has them) and of `sim cube` / `sim jump`
# seeds 1-3 (filtered with --calibration-from-truth) into OUT_DIR, one file per run. A
# refactoring that must not change any result is checked by running this before and after and
# comparing the two folders (tools/compare_outputs.py: byte-identical, or within a relative
# tolerance where float summation order changed).
#
#   tools/golden_outputs.sh OUT_DIR [BUILD_DIR]     (default build/release)
set -euo pipefail

out="${1:?usage: tools/golden_outputs.sh OUT_DIR [BUILD_DIR]}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
source "$(dirname "$0")/lib.sh"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# eval_of NAME FILTER_ARGS...: filter $work/NAME.db and write eval --json to $out/NAME.json
eval_of() {
  local name="$1"
  shift
  "$jt" filter "$work/$name.db" -o "$work/$name.f.db" --overwrite -q "$@" 2>/dev/null
  "$jt" eval "$work/$name.f.db" --json >"$out/$name.json"
}

# The simulator needs no shared data.
repo="$(cd "$(dirname "$0")/.." && pwd)"
jt="${2:-$repo/build/release}/firmware/jumptrack"
[[ -x "$jt" ]] || { echo "golden_outputs.sh: $jt not found: build it first" >&2; exit 1; }
for motion in cube jump; do
  for seed in 1 2 3; do
    name="sim_${motion}_$seed"
    # still rests, as before issue 15's realism (sway, wobble), so the values stay comparable
    "$jt" sim "$motion" --seed "$seed" -o "$work/$name.db" --overwrite \
      --set sim.jump.sway=false --set sim.jump.wobble=false >/dev/null
    eval_of "$name" --calibration-from-truth
  done
done

tool_setup golden_outputs.sh "${2:-}" pyshoe_vicon_foot
for csv in "$data"/pyshoe_vicon_foot/20*.csv; do
  name="pyshoe_$(basename "$csv" .csv)"
  "$jt" import pyshoe "$csv" -o "$work/$name.db" --overwrite -q >/dev/null
  eval_of "$name" --config "$repo/configs/pyshoe.toml"
  cp "$work/$name.db" "$work/$name.labels.db"
  eval_of "$name.labels" --config "$repo/configs/pyshoe.toml" --rest-from-truth
done
if [[ -f "$data/xio_gait_tracking_ngimu/short_walk.csv" ]]; then
  "$jt" import xio "$data/xio_gait_tracking_ngimu/short_walk.csv" -o "$work/xio_short_walk.db" --overwrite -q >/dev/null
  eval_of xio_short_walk --config "$repo/configs/xio.toml"
fi
for dir in "$data"/broad_omc/*/; do
  trial="$(basename "$dir")"
  name="broad_${trial%%_*}"
  "$jt" import broad "$dir" -o "$work/$name.db" --overwrite -q >/dev/null
  eval_of "$name" --config "$repo/configs/broad.toml"
done
if [[ -f "$data/jump_belt_imu_mcginnis/example_cmj.csv" ]]; then
  "$jt" import csv "$data/jump_belt_imu_mcginnis/example_cmj.csv" -o "$work/jump_belt.db" --overwrite -q >/dev/null
  # no truth: its segments (start, end, displacement, each with sigma) instead of eval
  "$jt" filter "$work/jump_belt.db" -o "$work/jump_belt.f.db" --overwrite -q 2>/dev/null
  "$jt" segments "$work/jump_belt.f.db" --json >"$out/jump_belt.segments.json"
  # and a digest of every estimate: the sum of each state column and the last row
  /usr/bin/python3 "$repo/tools/jt_recording.py" --json "$work/jump_belt.f.db" "select count(*) as rows, sum(q_w) as q_w, sum(vel_x_mps) as vx,
    sum(vel_z_mps) as vz, sum(pos_x_m) as px, sum(pos_z_m) as pz, sum(bias_accel_x_mps2) as bax,
    sum(scale_accel_z) as saz, sum(status) as status from estimate" >"$out/jump_belt.estimate.json"
fi
echo "golden_outputs.sh: $(ls "$out" | wc -l) eval files in $out"
