#!/usr/bin/env bash
# End-to-end checks of `jumptrack import`: one file per shared dataset -> import -> filter ->
# export --csv; the csv round trip of our own export; bad input exits non-zero with the message
# and leaves no output behind.
#   import_test.sh JUMPTRACK_BINARY SHARED_DATA_DIR
# Exits 77 (ctest "Skipped") when a dataset is absent and nothing failed, 1 then with
# JT_REQUIRE_SHARED_DATA=1.
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"
D=$(shared_data_dir "$2")
q() { sqlite3 -readonly "$1" "$2"; }

# import FORMAT NAME EXPECTED_SAMPLES EXPECTED_TRUTH_ROWS INPUT... : import, filter, export.
import_chain() {
  local fmt=$1 name=$2 samples=$3 truth=$4; shift 4
  need_shared_data "$1" || return 0
  if ! "$J" import "$fmt" "$@" -o "$T/$name.db"; then check "$name: import" false; return; fi
  check "$name: $samples imu samples" test "$(q "$T/$name.db" 'select count(*) from imu')" = "$samples"
  check "$name: $truth truth rows" test "$(q "$T/$name.db" 'select count(*) from truth')" = "$truth"
  check "$name: meta source = import" test "$(q "$T/$name.db" "select value from meta where key='source'")" = import
  check "$name: filter runs" "$J" filter "$T/$name.db" -o "$T/$name.f.db" -q
  check "$name: one estimate per sample" test "$(qe "$T/$name.f.db" 'select count(*) from estimate')" = "$samples"
  check "$name: export --csv" "$J" export "$T/$name.f.db" --csv "$T/$name.csv" > /dev/null
  check "$name: imu.csv has every sample" test "$(($(wc -l < "$T/$name.csv/imu.csv") - 1))" = "$samples"
}

import_chain pyshoe pyshoe 6490 6490 "$D/pyshoe_vicon_foot/2017-11-22-11-22-03.csv"
import_chain xio xio 16539 0 "$D/xio_gait_tracking_ngimu/short_walk.csv"
import_chain broad broad14 55402 55402 "$D/broad_omc/14_undisturbed_slow_translation_with_breaks_B"
import_chain imutk imutk 51175 0 "$D/imu_tk_xsens_multiposition/xsens_mti_multiposition_raw_counts.csv"
import_chain csv ncsu_zplus 3058 0 "$D/ncsu_airbrakes_six_face/zplus.csv"
if [[ -e $T/xio.db ]]; then
  check "xio: loop closure recorded in meta" \
    test "$(q "$T/xio.db" "select value from meta where key='truth_loop_closure'")" = true
  check "xio: repeated timestamps kept (205 dt = 0)" \
    test "$(q "$T/xio.db" 'select count(*) from imu a join imu b on b.rowid = a.rowid + 1 where a.time_ns = b.time_ns')" = 205
  # Our own export round-trips through `import csv`: identical imu rows (repeated timestamps too).
  "$J" export "$T/xio.db" --csv "$T/xio_raw" > /dev/null
  "$J" import csv "$T/xio_raw/imu.csv" -o "$T/xio_rt.db" -q
  check "csv round trip of our export: imu identical" \
    test "$(q "$T/xio.db" 'select * from imu order by rowid' | md5sum)" = "$(q "$T/xio_rt.db" 'select * from imu order by rowid' | md5sum)"
fi

# Bad input: clear message, non-zero exit, no output file.
printf 't_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,baro_pa\n0,0,0,9.8,0,0,0,1\n' > "$T/unknown.csv"
expect_error "unknown column" "unknown.csv:1: column 8 'baro_pa': unknown column" "$J" import csv "$T/unknown.csv" -o "$T/bad1.db"
printf 't_s,acc_x_ms2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps\n0,0,0,9.8,0,0,0\n' > "$T/unit.csv"
expect_error "unknown unit" "unknown unit 'ms2'" "$J" import csv "$T/unit.csv" -o "$T/bad2.db"
printf 'Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)\n0,0,0,0,0,0,1\n0.01,0,0,0,0,0,1\n0.005,0,0,0,0,0,1\n' > "$T/back.csv"
expect_error "decreasing timestamps" "back.csv:4: column 1 'Time (s)': time goes backwards" "$J" import xio "$T/back.csv" -o "$T/bad3.db"
printf 'Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)\n0,0,0,0,0,x,1\n' > "$T/nonnum.csv"
expect_error "non-numeric field" "nonnum.csv:2: column 6 'Accelerometer Y (g)': expected a number, found 'x'" "$J" import xio "$T/nonnum.csv" -o "$T/bad4.db"
: > "$T/empty.csv"
expect_error "empty file" "empty.csv is empty" "$J" import pyshoe "$T/empty.csv" -o "$T/bad5.db"
expect_error "missing file" "no such file" "$J" import imutk "$T/none.csv" -o "$T/bad6.db"
expect_error "two files for pyshoe" "takes exactly one input file" "$J" import pyshoe "$T/unit.csv" "$T/unit.csv" -o "$T/bad7.db"
check "failed imports leave no output or temporary file" \
  test -z "$(ls "$T" | grep -E '^bad|importing')"
if [[ -e $T/xio.db ]]; then
  before=$(md5sum < "$T/xio.db")
  expect_error "refuses to overwrite" "already exists: refusing to overwrite" \
    "$J" import xio "$D/xio_gait_tracking_ngimu/short_walk.csv" -o "$T/xio.db"
  check "refused import leaves the existing file untouched" test "$(md5sum < "$T/xio.db")" = "$before"
  check "--overwrite replaces it" "$J" import xio "$D/xio_gait_tracking_ngimu/short_walk.csv" -o "$T/xio.db" --overwrite -q
fi

finish import_test
