#!/usr/bin/env bash
# Imports every shared recording (../shared/data), filters it with configs/<dataset>.toml,
# evaluates it, and prints one markdown table: our filtered and smoothed metric beside the
# published peer number (docs/accuracy.md, "Real recordings", holds its output).
#
#   tools/eval_datasets.sh [BUILD_DIR]      (default build/release; data: JT_SHARED_DATA_DIR,
#                                            /work/shared/data or ../shared/data)
# Work files go to EVAL_OUT (default: a fresh temporary directory, removed at the end unless
# EVAL_OUT is given).
# EVAL_SET: configuration overrides for every `filter`, ';'-separated KEY=VALUE as for --set,
# e.g. EVAL_SET='smoother.precision="double"' (docs/filter.md#smoother-precision).
set -euo pipefail

source "$(dirname "$0")/lib.sh"
tool_setup eval_datasets.sh "${1:-}" .

if [[ -n "${EVAL_OUT:-}" ]]; then out="$EVAL_OUT"; mkdir -p "$out"; else out="$(mktemp -d)"; trap 'rm -rf "$out"' EXIT; fi

FILTER_FLAGS=()
SET_FLAGS=()
if [[ -n "${EVAL_SET:-}" ]]; then
  IFS=';' read -ra sets <<<"$EVAL_SET"
  for kv in "${sets[@]}"; do SET_FLAGS+=(--set "$kv"); done
fi
# run FORMAT CONFIG NAME INPUT...: import, filter, eval --json -> $out/NAME.json
# FILTER_FLAGS (an array) adds options to `jumptrack filter`, e.g. --rest-from-truth.
run() {
  local format="$1" config="$2" name="$3"
  shift 3
  "$jt" import "$format" "$@" -o "$out/$name.db" --overwrite -q >/dev/null
  "$jt" filter "$out/$name.db" -o "$out/$name.f.db" --config "$repo/configs/$config.toml" --overwrite -q \
    "${FILTER_FLAGS[@]}" "${SET_FLAGS[@]}" 2>/dev/null
  "$jt" eval "$out/$name.f.db" --json >"$out/$name.json"
}

# row DATASET JSON METRIC_KEY LABEL DECIMALS [SCALE]: one table row from an eval --json file
row() {
  local dataset="$1" json="$2" key="$3" label="$4" dec="$5" scale="${6:-1}"
  jq -r --arg k "$key" --arg ds "$dataset" --arg lab "$label" --argjson d "$dec" --argjson s "$scale" '
    def f: if . == null then "n/a" else (. * $s * pow(10; $d) | round / pow(10; $d) | tostring) end;
    def r: if . == null then "n/a" else (. * 100 | round / 100 | tostring) end;
    .dataset as $x | $x.metrics[$k] as $m |
    "| \($ds) | \($x.trial) | \($lab) | \($m.filtered | f) | \($m.smoothed | f) | \($m.published | f) | \($m.ratio_filtered | r) | \($m.ratio_smoothed | r) | \($x.rejected_segments)/\($x.segments) | \(if .rest_agreement == null then "n/a" else (.rest_agreement.f1 * 1000 | round / 1000 | tostring) end) |"
  ' "$json"
}

echo "| dataset | trial | metric | filtered | smoothed | published | ratio filt. | ratio smooth. | smoothing rejected | rest F1 |"
echo "|---|---|---|---|---|---|---|---|---|---|"

pyshoe_f=() pyshoe_s=() pyshoe_p=()
for csv in "$data"/pyshoe_vicon_foot/20*.csv; do
  name="pyshoe_$(basename "$csv" .csv)"
  run pyshoe pyshoe "$name" "$csv"
  row pyshoe "$out/$name.json" armse_2d_m "2-D ARMSE (mm)" 1 1000
  pyshoe_f+=("$(jq '.dataset.metrics.armse_2d_m.filtered' "$out/$name.json")")
  pyshoe_s+=("$(jq '.dataset.metrics.armse_2d_m.smoothed' "$out/$name.json")")
  pyshoe_p+=("$(jq '.dataset.metrics.armse_2d_m.published' "$out/$name.json")")
done
mean() { printf '%s\n' "$@" | awk '{s += $1; n += 1} END {printf "%.1f", 1000 * s / n}'; }
if ((${#pyshoe_f[@]} > 0)); then
  mf="$(mean "${pyshoe_f[@]}")" ms="$(mean "${pyshoe_s[@]}")" mp="$(mean "${pyshoe_p[@]}")"
  echo "| pyshoe | mean of ${#pyshoe_f[@]} | 2-D ARMSE (mm) | $mf | $ms | $mp | $(awk -v a="$mf" -v b="$mp" 'BEGIN{printf "%.2f", a/b}') | $(awk -v a="$ms" -v b="$mp" 'BEGIN{printf "%.2f", a/b}') | | |"
fi

if [[ -f "$data/xio_gait_tracking_ngimu/short_walk.csv" ]]; then
  run xio xio xio_short_walk "$data/xio_gait_tracking_ngimu/short_walk.csv"
  row xio "$out/xio_short_walk.json" final_displacement_m "final displacement (mm)" 1 1000
  row xio "$out/xio_short_walk.json" final_displacement_vertical_m "  vertical part, end − start (mm)" 1 1000
  row xio "$out/xio_short_walk.json" final_displacement_horizontal_m "  horizontal part (mm)" 1 1000
fi

for dir in "$data"/broad_omc/*/; do
  trial="$(basename "$dir")"
  name="broad_${trial%%_*}"
  run broad broad "$name" "$dir"
  row broad "$out/$name.json" inclination_rmse_deg "inclination RMSE, movement (°)" 2
  row broad "$out/$name.json" total_rmse_deg "  total RMSE, heading aligned at start (°)" 2
  row broad "$out/$name.json" rest_position_max_m "  worst rest position error (mm)" 1 1000
done

echo
echo "'rest F1': our detector's per-sample F1 against the dataset's labels (PyShoe zv_shoe_opt)."
echo
echo "PyShoe with the dataset's own zero-velocity labels (zv_shoe_opt) as the rest detector"
echo "(jumptrack filter --rest-from-truth): the filter-only comparison."
echo
echo "| trial | filtered (mm) | smoothed (mm) | published err_shoe_m (mm) |"
echo "|---|---|---|---|"
FILTER_FLAGS=(--rest-from-truth)
lf=() ls=() lp=()
for csv in "$data"/pyshoe_vicon_foot/20*.csv; do
  name="pyshoe_labels_$(basename "$csv" .csv)"
  run pyshoe pyshoe "$name" "$csv"
  f="$(jq '.dataset.metrics.armse_2d_m.filtered * 1000' "$out/$name.json")"
  s="$(jq '.dataset.metrics.armse_2d_m.smoothed * 1000' "$out/$name.json")"
  p="$(jq '.dataset.metrics.armse_2d_m.published * 1000' "$out/$name.json")"
  lf+=("$(jq '.dataset.metrics.armse_2d_m.filtered' "$out/$name.json")")
  ls+=("$(jq '.dataset.metrics.armse_2d_m.smoothed' "$out/$name.json")")
  lp+=("$(jq '.dataset.metrics.armse_2d_m.published' "$out/$name.json")")
  printf '| %s | %.1f | %.1f | %.0f |\n' "$(basename "$csv" .csv)" "$f" "$s" "$p"
done
((${#lf[@]} > 0)) && printf '| mean of %d | %.1f | %.1f | %.1f |\n' "${#lf[@]}" "$(mean "${lf[@]}")" "$(mean "${ls[@]}")" "$(mean "${lp[@]}")"
FILTER_FLAGS=()
