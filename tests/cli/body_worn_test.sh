#!/usr/bin/env bash
# The belt recording (a real sacrum IMU at 128 Hz, ../shared/data/jump_belt_imu_mcginnis: the belt
# put on during 0-25 s, quiet standing, one countermovement jump with flight about 82.3-82.7 s)
# with configs/body-worn.toml, as a user would run it (docs/jumps.md):
# - the filter waits for the first quiet window instead of aligning while the belt is handled;
# - standing is found before and after the jump (a body's rest, soft v = 0), none in flight;
# - the jump's segment is smoothed (not rejected by the divergence guard);
# - with the defaults, the filter warns that it found no rest and names the configuration.
#   body_worn_test.sh JUMPTRACK_BINARY SHARED_DATA_DIR SOURCE_DIR
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"
D=$(shared_data_dir "$2")
SRC=$3
q() { sqlite3 -readonly "$1" "$2"; }
CSV=$D/jump_belt_imu_mcginnis/example_cmj.csv
if need_shared_data "$CSV"; then
  check "import csv" "$J" import csv "$CSV" -o "$T/belt.db" -q
  out=$("$J" filter "$T/belt.db" -o "$T/default.db" 2>&1)
  check "defaults: warns that no rest was found and names configs/body-worn.toml" \
    grep -q "no rest found.*configs/body-worn.toml" <<< "$out"
  check "filter --config configs/body-worn.toml" \
    "$J" filter "$T/belt.db" -o "$T/f.db" --config "$SRC/configs/body-worn.toml" -q
  start=$(qe "$T/f.db" "select min(time_ns) / 1e9 from estimate")
  check "the filter starts after the handling (first estimate at $start s, > 20 s)" \
    awk -v s="$start" 'BEGIN { exit !(s > 20 && s < 41) }'
  check "one init event says the recording starts moving" \
    test "$(q "$T/f.db" "select count(*) from event where kind = 'init' and text like '%starts moving%'")" = 1
  check "no gap event for the samples before the quiet window" \
    test "$(q "$T/f.db" "select count(*) from event where kind = 'gap'")" = 0
  # share of samples with a (soft) zero-velocity update in an interval
  zv() { qe "$T/f.db" "select avg(zero_velocity) from estimate where time_ns between $1e9 and $2e9"; }
  body() { qe "$T/f.db" "select avg((status & 128) != 0) from estimate where time_ns between $1e9 and $2e9"; }
  before=$(zv 80.0 81.0) after=$(zv 86.0 89.5) flight=$(zv 82.28 82.65) quiet=$(zv 42 63)
  echo "zero-velocity share: quiet standing 42-63 s $quiet, before the jump $before, after $after, flight $flight"
  check "quiet standing 42-63 s is rest ($quiet >= 0.9)" awk -v v="$quiet" 'BEGIN { exit !(v >= 0.9) }'
  check "standing before the jump (80-81 s) is rest ($before >= 0.8)" awk -v v="$before" 'BEGIN { exit !(v >= 0.8) }'
  check "standing after the jump (86-89.5 s) is rest ($after >= 0.8)" awk -v v="$after" 'BEGIN { exit !(v >= 0.8) }'
  check "no rest in flight ($flight)" awk -v v="$flight" 'BEGIN { exit !(v == 0) }'
  check "the standing rests are a body's (status bit 7)" \
    awk -v v="$(body 42 63)" 'BEGIN { exit !(v >= 0.9) }'
  seg=$(q "$T/f.db" "select smoothed from segment where time_ns < 82.3e9 and end_ns > 82.7e9")
  check "the jump's segment is smoothed (smoothed = '$seg')" test "$seg" = 1
fi
finish body_worn_test
