#!/usr/bin/env bash
# End to end on the 21 shared PyShoe trials (issue 18, docs/performance.md#end-to-end): `jumptrack
# import pyshoe` of every trial, then `jumptrack filter --config configs/pyshoe.toml` (forward
# filter + RTS smoother + SQLite out) of all of them, wall time of the whole batch. PyShoe's own
# numpy SHOE + EKF over the same trials took 18.9 s on this kind of machine (issue 18); the
# target is 10x that, under 1.9 s.
#
#   bench/pyshoe_batch.sh [BUILD_DIR] [MODE]      (default build/release, batch)
#     MODE batch:    imports two at a time, then one `filter A.db B.db ... -o DIR` (both cores)
#     MODE serial:   one import and one filter process per trial, one after another (as before)
# Data: JT_SHARED_DATA_DIR, else /work/shared/data or ../shared/data. Prints one line per part.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$repo/build/release}"
mode="${2:-batch}"
jt="$build/firmware/jumptrack"
[[ -x "$jt" ]] || { echo "pyshoe_batch.sh: $jt not found: build it first (cmake --build $build -j2 --target jumptrack)" >&2; exit 1; }
data="${JT_SHARED_DATA_DIR:-}"
for d in "$data" /work/shared/data "$repo/../shared/data"; do
  [[ -n "$d" && -d "$d/pyshoe_vicon_foot" ]] && { data="$d"; break; }
done
[[ -d "$data/pyshoe_vicon_foot" ]] || { echo "pyshoe_batch.sh: no pyshoe_vicon_foot in the shared data folder (set JT_SHARED_DATA_DIR)" >&2; exit 1; }
csvs=("$data"/pyshoe_vicon_foot/20*.csv)
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
cfg="$repo/configs/pyshoe.toml"

now() { date +%s.%N; }
t0=$(now)
if [[ $mode == serial ]]; then
  for csv in "${csvs[@]}"; do
    n="$(basename "$csv" .csv)"
    "$jt" import pyshoe "$csv" -o "$out/$n.db" -q > /dev/null
    "$jt" filter "$out/$n.db" -o "$out/$n.f.db" --config "$cfg" -q 2> /dev/null
  done
  t2=$(now)
  t1=$t2
else
  printf '%s\n' "${csvs[@]}" | xargs -P 2 -I{} sh -c \
    'n=$(basename "$1" .csv); "$2" import pyshoe "$1" -o "$3/$n.db" -q > /dev/null' _ {} "$jt" "$out"
  t1=$(now)
  mkdir "$out/f"
  dbs=()
  for csv in "${csvs[@]}"; do dbs+=("$out/$(basename "$csv" .csv).db"); done
  "$jt" filter "${dbs[@]}" -o "$out/f" --config "$cfg" -q 2> /dev/null
  t2=$(now)
fi
samples=0
for db in "$out"/2*[0-9].db; do samples=$((samples + $(sqlite3 "$db" 'select count(*) from imu'))); done
if [[ $mode == serial ]]; then
  printf 'pyshoe_batch (serial): %d trials, %d samples: import + filter %.2f s wall\n' \
    "${#csvs[@]}" "$samples" "$(echo "$t2 - $t0" | bc -l)"
else
  printf 'pyshoe_batch (batch): %d trials, %d samples: import %.2f s, filter %.2f s, total %.2f s wall\n' \
    "${#csvs[@]}" "$samples" "$(echo "$t1 - $t0" | bc -l)" "$(echo "$t2 - $t1" | bc -l)" \
    "$(echo "$t2 - $t0" | bc -l)"
fi
