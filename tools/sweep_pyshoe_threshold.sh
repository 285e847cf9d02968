#!/usr/bin/env bash
# How far one configuration is from per-trial tuning on PyShoe (docs/accuracy.md, "What the
# detector can still gain"): every shared trial is filtered with configs/pyshoe.toml, with the
# dataset's own labels, and with fixed SHOE thresholds (adaptive threshold off) via --set. Prints
# the smoothed 2-D ARMSE (mm) per trial, the mean, and the per-trial best fixed threshold (an
# oracle: it needs the ground truth of each trial, which no live detector has).
#
#   tools/sweep_pyshoe_threshold.sh [BUILD_DIR]     (default build/release; data as eval_datasets.sh)
#   THRESHOLDS="1e6 3e6 1e7" tools/sweep_pyshoe_threshold.sh   (default 1e6 2e6 3e6 5e6 1e7 2e7 3e7 5e7 1e8 2e8)
#   THRESHOLDS=none ...                       (the configured and labelled rows only)
#   EXTRA_SETS="rest_detector.exit_factor=1" ...  (--set KEY=VALUE ... for the configured row)
set -euo pipefail

source "$(dirname "$0")/lib.sh"
tool_setup sweep_pyshoe_threshold.sh "${1:-}" pyshoe_vicon_foot
data="$data/pyshoe_vicon_foot"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
read -r -a thresholds <<<"${THRESHOLDS:-1e6 2e6 3e6 5e6 1e7 2e7 3e7 5e7 1e8 2e8}"
[[ "${thresholds[0]:-}" == none ]] && thresholds=()
read -r -a extra <<<"${EXTRA_SETS:-}"

trials=()
for csv in "$data"/20*.csv; do
  t="$(basename "$csv" .csv)"
  trials+=("$t")
  "$jt" import pyshoe "$csv" -o "$out/$t.db" --overwrite -q >/dev/null
done

# armse TRIAL ARGS...: smoothed 2-D ARMSE in mm of one filter run
armse() {
  local t="$1"; shift
  "$jt" filter "$out/$t.db" -o "$out/$t.f.db" --config "$repo/configs/pyshoe.toml" --overwrite -q "$@" 2>/dev/null
  "$jt" eval "$out/$t.f.db" --json | jq '.dataset.metrics.armse_2d_m.smoothed * 1000'
}

declare -A best best_at
header="| detector |"; rule="|---|"
for t in "${trials[@]}"; do header+=" ${t:5} |"; rule+="---|"; done
echo "$header mean |"; echo "$rule---|"
row() {  # row LABEL ARGS...: one line of the table
  local label="$1"; shift
  local line="| $label |" sum=0 v
  for t in "${trials[@]}"; do
    v="$(armse "$t" "$@")"
    line+=" $(printf %.1f "$v") |"; sum="$(awk -v a="$sum" -v b="$v" 'BEGIN{print a + b}')"
    if [[ -n "${track:-}" ]] && { [[ -z "${best[$t]:-}" ]] || awk -v a="$v" -v b="${best[$t]}" 'BEGIN{exit !(a < b)}'; }; then
      best[$t]="$v"; best_at[$t]="$track"
    fi
  done
  echo "$line $(awk -v s="$sum" -v n="${#trials[@]}" 'BEGIN{printf "%.1f", s / n}') |"
}
sets=()
for e in "${extra[@]}"; do sets+=(--set "$e"); done
track="" row "configs/pyshoe.toml${EXTRA_SETS:+ + $EXTRA_SETS}" "${sets[@]}"
track="" row "dataset labels (zv_shoe_opt)" --rest-from-truth
for g in "${thresholds[@]}"; do
  track="$g" row "fixed threshold $g" --set "rest_detector.threshold=$g" --set rest_detector.adaptive_factor=0
done
((${#thresholds[@]} > 0)) || exit 0
line="| best fixed threshold per trial (oracle) |" sum=0
for t in "${trials[@]}"; do
  line+=" $(printf %.1f "${best[$t]}") (${best_at[$t]}) |"; sum="$(awk -v a="$sum" -v b="${best[$t]}" 'BEGIN{print a + b}')"
done
echo "$line $(awk -v s="$sum" -v n="${#trials[@]}" 'BEGIN{printf "%.1f", s / n}') |"
