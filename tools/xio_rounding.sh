#!/usr/bin/env bash
# Whether x-io's short walk depends on the rest decisions or on rounding (issue 16,
# docs/accuracy.md#x-io-on-the-board). Filters short_walk.csv with configs/xio.toml on the host,
# then again with the host's own rest decisions fixed as labels (`--rest-from-truth`) in float on
# the host, in float on aarch64 under qemu (when an aarch64 build and qemu-aarch64 exist), and
# in double (jt_reference_filter). Then a small grid of the IMU rows' conditioning: the walks by
# the rule W = sigma * sqrt(rho / dt) (docs/filter.md#the-conditioning-cap-and-the-imu-noise)
# for rho 1e4 and 1e6, host against aarch64. Prints the final displacement (mm) of each.
#
#   tools/xio_rounding.sh [BUILD_DIR] [AARCH64_BUILD_DIR]   (default build/release, build/aarch64)
set -euo pipefail

source "$(dirname "$0")/lib.sh"
tool_setup xio_rounding.sh "${1:-}" xio_gait_tracking_ngimu
build="$(dirname "$(dirname "$jt")")"
a64_build="${2:-$repo/build/aarch64}"
csv="$data/xio_gait_tracking_ngimu/short_walk.csv"
[[ -f "$csv" ]] || { echo "xio_rounding.sh: $csv not found (JT_SHARED_DATA_DIR)" >&2; exit 1; }
ref="$build/tools/reference/jt_reference_filter"
[[ -x "$ref" ]] || { echo "xio_rounding.sh: $ref not found: cmake --build $build --target jt_reference_filter" >&2; exit 1; }
a64=()
if [[ -x "$a64_build/firmware/jumptrack" ]] && command -v qemu-aarch64 >/dev/null; then
  a64=(qemu-aarch64 -L /usr/aarch64-linux-gnu -E LD_LIBRARY_PATH=/usr/aarch64-linux-gnu/lib
       "$a64_build/firmware/jumptrack")
fi
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
config="$repo/configs/xio.toml"

# mm OUT.db: the final displacement (filtered) in mm
mm() { "$jt" eval "$1" --json | jq -r '.dataset.metrics.final_displacement_m.filtered * 1000 | . * 10 | round / 10'; }
# filt BINARY... -- ARGS: filter $work/in.db into $work/o.db and print mm
filt() {
  local bin=() a
  while [[ $1 != -- ]]; do bin+=("$1"); shift; done
  shift
  "${bin[@]}" filter "$work/in.db" -o "$work/o.db" --config "$config" --overwrite -q --no-smoother "$@" 2>/dev/null
  mm "$work/o.db"
}

"$jt" import xio "$csv" -o "$work/raw.db" --overwrite -q >/dev/null
cp "$work/raw.db" "$work/in.db"
echo "x-io short walk, final displacement (mm), configs/xio.toml; published 82"
echo "host, own detector: $(filt "$jt" --)"
[[ ${#a64[@]} -gt 0 ]] && echo "aarch64 (qemu), own detector: $(filt "${a64[@]}" --)"

# the host's rest decisions as labels
"$jt" filter "$work/raw.db" -o "$work/full.db" --config "$config" --overwrite -q --no-smoother \
  --set 'log.estimate_detail="full"' 2>/dev/null
sqlite3 "$work/in.db" "attach '$work/full.db' as f;
  insert into truth(time_ns, at_rest) select time_ns, zero_velocity != 0 from f.estimate;"
echo "the host's rest decisions fixed ($(sqlite3 "$work/in.db" 'select sum(at_rest) from truth') of $(sqlite3 "$work/in.db" 'select count(*) from truth') samples at rest):"
echo "  float, host: $(filt "$jt" -- --rest-from-truth)"
[[ ${#a64[@]} -gt 0 ]] && echo "  float, aarch64 (qemu): $(filt "${a64[@]}" -- --rest-from-truth)"
"$ref" "$work/in.db" "$config" 1e6 | awk '/final_displacement_(horizontal|vertical)_m/ {s += $2 * $2}
  END {printf "  double (jt_reference_filter, cap 1e6): %.1f\n", 1000 * sqrt(s)}'

cp "$work/raw.db" "$work/in.db"
dt=$(sqlite3 "$work/raw.db" 'select (max(time_ns) - min(time_ns)) / 1e9 / (count(*) - 1) from imu')
echo "IMU rows' prior/noise ratio rho (walks W = sigma sqrt(rho/dt), dt = $dt s), own detector:"
echo "| rho | accel sigma | gyro sigma | host | aarch64 |"
echo "|---|---|---|---|---|"
for rho in 1e4 1e6; do
  for sa in 0.2 0.5 1.0; do
    for sw in 0.02 0.05; do
      wa=$(awk -v s="$sa" -v r="$rho" -v d="$dt" 'BEGIN {printf "%.4g", s * sqrt(r / d)}')
      ww=$(awk -v s="$sw" -v r="$rho" -v d="$dt" 'BEGIN {printf "%.4g", s * sqrt(r / d)}')
      set_args=(--set "filter.measurement_noise.accel_xy_mps2=$sa" --set "filter.measurement_noise.accel_z_mps2=$sa"
                --set "filter.measurement_noise.rate_radps=$sw"
                --set "filter.process_noise.accel_walk_mps2_per_sqrts=$wa"
                --set "filter.process_noise.rate_walk_radps_per_sqrts=$ww")
      h=$(filt "$jt" -- "${set_args[@]}")
      a="-"
      [[ ${#a64[@]} -gt 0 ]] && a=$(filt "${a64[@]}" -- "${set_args[@]}")
      echo "| $rho | $sa | $sw | $h | $a |"
    done
  done
done
