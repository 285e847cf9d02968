#!/usr/bin/env bash
# End-to-end checks of the jumptrack command line: the simulate -> filter -> eval -> export
# chain, determinism of `sim`, and the clear errors of bad input (message and exit status).
#   cli_test.sh JUMPTRACK_BINARY
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"

"$J" sim cube --seed 5 --duration-s 12 -o "$T/a.db" > /dev/null
"$J" sim cube --seed 5 --duration-s 12 -o "$T/b.db" > /dev/null
check "sim is deterministic (imu and truth tables identical)" \
  test "$(sqlite3 "$T/a.db" 'select * from imu; select * from truth' | md5sum)" = \
       "$(sqlite3 "$T/b.db" 'select * from imu; select * from truth' | md5sum)"
"$J" filter "$T/a.db" -o "$T/f.db" --calibration-from-truth -q
check "filter writes one estimate per imu sample" \
  test "$(qe "$T/f.db" 'select count(*) from estimate')" = "$(sqlite3 "$T/a.db" 'select count(*) from imu')"
check "filter copies the truth" \
  test "$(sqlite3 "$T/f.db" 'select count(*) from truth')" = "$(sqlite3 "$T/a.db" 'select count(*) from truth')"
check "filter smooths the movements (smoothed table has rows)" \
  test "$(qe "$T/f.db" 'select count(*) > 0 from smoothed')" = 1
"$J" filter "$T/a.db" -o "$T/n.db" --calibration-from-truth --no-smoother -q
check "--no-smoother leaves the smoothed table empty" test "$(qe "$T/n.db" 'select count(*) from smoothed')" = 0
json=$("$J" eval "$T/f.db" --json)
check "eval --json reports smoothed errors beside filtered" bash -c "[[ '$json' == *'\"smoothed\": {'* ]]"
check "eval --json has the documented keys" bash -c "[[ '$json' == *'\"orientation_rms_deg\"'* && '$json' == *'\"position_rms_m\"'* && '$json' == *'\"sensor_errors\"'* ]]"
check "calibrated filter: orientation RMS below 0.5 deg" /usr/bin/python3 -c "import json,sys; sys.exit(0 if json.loads('''$json''')['orientation_rms_deg'] < 0.5 else 1)"
"$J" export "$T/f.db" --csv "$T/csv" > /dev/null
check "export writes imu.csv with a unit header" bash -c "head -1 '$T/csv/imu.csv' | grep -q accel_x_mps2"
check "export writes one line per estimate plus the header" \
  test "$(($(wc -l < "$T/csv/estimate.csv") - 1))" = "$(qe "$T/f.db" 'select count(*) from estimate')"
"$J" segments "$T/f.db" > "$T/segments.txt"
check "segments prints one line per segment row" \
  test "$(grep -c ' smoothed' "$T/segments.txt")" = "$(sqlite3 "$T/f.db" 'select count(*) from segment where smoothed = 1')"
check "filter writes a segment row per closed movement (12 s cube: at least 1)" \
  test "$(sqlite3 "$T/f.db" 'select count(*) >= 1 from segment')" = 1
seg_json=$("$J" segments "$T/f.db" --json)
check "segments --json: displacement and peak height with sigmas" /usr/bin/python3 -c "
import json, sys
s = json.loads(sys.argv[1])['segments']
ok = len(s) >= 1 and all(k in s[0] for k in ('start_s', 'end_s', 'duration_s', 'displacement_m', 'sigma_displacement_m', 'peak_height_m', 'sigma_peak_height_m', 'displacement_global_m'))
ok = ok and all(g['end_s'] > g['start_s'] and g['sigma_displacement_m'] >= 0 for g in s)
sys.exit(0 if ok else 1)" "$seg_json"
check "--no-smoother: no segment rows, segments says why" bash -c "'$J' segments '$T/n.db' | grep -q 'no movement segments'"
expect_error "segments of an unfiltered recording" "run \`jumptrack filter" "$J" segments "$T/a.db"

expect_error "missing input file" "no such file" "$J" filter "$T/none.db" -o "$T/x.db"
# batch: several inputs into a directory, both cores; a failing input named with its exit code,
# the others written, exit = the first failure's (3: an input that cannot be read)
mkdir "$T/in" && cp "$T/a.db" "$T/in/one.db" && cp "$T/b.db" "$T/in/two.db"
expect_exit "batch filter: a missing input is named with its exit code" 3 "$T/none.db: no such file: $T/none.db (exit 3)" \
  "$J" filter "$T/in/one.db" "$T/none.db" "$T/in/two.db" -o "$T/out" --calibration-from-truth -q
check "batch filter: the other inputs are written, each as filtered alone" \
  test "$(qe "$T/out/one.db" 'select * from estimate' | md5sum)" = "$(qe "$T/f.db" 'select * from estimate' | md5sum)"
check "batch filter: a directory filters its recordings" \
  bash -c "'$J' filter '$T/in' -o '$T/out2' --calibration-from-truth --jobs 2 | grep -q 'filtered 2 of 2 recordings into $T/out2'"
check "batch filter: two.db from the directory" test -s "$T/out2/two.db"
# log.estimate_detail: the packed default is a fraction of the full REAL columns, same counts
"$J" filter "$T/a.db" -o "$T/full.db" --calibration-from-truth -q --set 'log.estimate_detail="full"'
check "estimate_detail default is at most a fifth of full (estimate bytes)" bash -c \
  "(( \$(sqlite3 '$T/f.db' \"select sum(pgsize) from dbstat where name like 'estimate%'\") * 5 < \$(sqlite3 '$T/full.db' \"select sum(pgsize) from dbstat where name like 'estimate%'\") ))"
check "estimate_detail full and default: the same rows" \
  test "$(qe "$T/f.db" 'select count(*), sum(zero_velocity), sum(status) from estimate')" = "$(sqlite3 "$T/full.db" 'select count(*), sum(zero_velocity), sum(status) from estimate')"
expect_exit "estimate_detail: a bad value names the key" 2 "log.estimate_detail' expects one of \"default\", \"full\"" \
  "$J" filter "$T/a.db" -o "$T/bad_detail.db" --set 'log.estimate_detail="some"'
# smoother.precision: double runs the same segments; a bad value names the key and the choices
"$J" filter "$T/a.db" -o "$T/double.db" --calibration-from-truth -q --set 'smoother.precision="double"'
check "smoother.precision double: the same smoothed rows" \
  test "$(qe "$T/f.db" 'select count(*) from smoothed')" = "$(qe "$T/double.db" 'select count(*) from smoothed')"
expect_exit "smoother.precision: a bad value names the key" 2 "smoother.precision' expects one of \"double\", \"float\", found \"half\"" \
  "$J" filter "$T/a.db" -o "$T/bad_precision.db" --set 'smoother.precision="half"'
# smoother.covariance: "filtered" smooths the state alone; its rows carry the filter's variance
"$J" filter "$T/a.db" -o "$T/state_alone.db" --calibration-from-truth -q --set 'smoother.covariance="filtered"' \
  --set 'log.estimate_detail="full"'
check "smoother.covariance filtered: the same smoothed rows" \
  test "$(qe "$T/f.db" 'select count(*) from smoothed')" = "$(qe "$T/state_alone.db" 'select count(*) from smoothed')"
check "smoother.covariance filtered: the smoothed position RMS within 1 % of the covariance pass's" \
  /usr/bin/python3 -c "import json,subprocess as s; r=[json.loads(s.check_output(['$J','eval',f,'--json']))['smoothed']['position_rms_m'] for f in ('$T/f.db','$T/state_alone.db')]; print(r); exit(0 if abs(r[0]-r[1]) <= 0.01*r[0] else 1)"
check "smoother.covariance filtered: every smoothed row's variance is the filtered one" \
  test "$(qe "$T/state_alone.db" 'select count(*) from smoothed s join estimate e using(time_ns) where s.var_pos_z_m2 != e.var_pos_z_m2 or s.var_q_x != e.var_q_x or s.var_bias_accel_x_m2ps4 != e.var_bias_accel_x_m2ps4')" = 0
check "smoother.covariance: meta says which" \
  test "$(qe "$T/state_alone.db" "select value from meta where key = 'smoother_covariance'") $(qe "$T/f.db" "select value from meta where key = 'smoother_covariance'")" = "filtered smoothed"
expect_exit "smoother.covariance: a bad value names the key" 2 "smoother.covariance' expects one of \"smoothed\", \"filtered\", found \"none\"" \
  "$J" filter "$T/a.db" -o "$T/bad_covariance.db" --set 'smoother.covariance="none"'
printf 'hello' > "$T/text.db"
expect_error "not a recording" "not a jumptrack recording" "$J" eval "$T/text.db"
expect_error "refuses to overwrite" "already exists" "$J" sim cube -o "$T/a.db"
expect_error "eval without estimates" "jumptrack filter" "$J" eval "$T/a.db"
printf '[filter.process_noise]\nrate_walk = 1\n' > "$T/bad.toml"
expect_error "unknown configuration key" "bad.toml:2: unknown key 'filter.process_noise.rate_walk'" \
  "$J" filter "$T/a.db" -o "$T/y.db" --config "$T/bad.toml"
# --set KEY=VALUE overrides a key of --config (or of the defaults); the recording keeps what ran
"$J" filter "$T/a.db" -o "$T/set.db" -q --no-smoother --set rest_detector.threshold=4.5 \
  --set 'filter.measurement_noise.fuse_zero_rate=false'
check "--set is applied and stored in the recording's configuration" bash -c \
  "sqlite3 '$T/set.db' \"select value from meta where key='filter_config_toml'\" | grep -qx 'threshold = 4.5'"
expect_error "--set of an unknown key" "--set rest_detector.thresh=1: unknown key 'rest_detector.thresh'" \
  "$J" filter "$T/a.db" -o "$T/set2.db" --set rest_detector.thresh=1
expect_error "--set without a value" "expects KEY=VALUE" "$J" filter "$T/a.db" -o "$T/set2.db" --set threshold
check "--set errors create no output" test ! -e "$T/set2.db"
sqlite3 "$T/a.db" "update meta set value='99' where key='format_version'"
expect_error "unsupported format version" "format_version 99" "$J" filter "$T/a.db" -o "$T/z.db"
sqlite3 "$T/b.db" "delete from imu"
expect_error "empty imu table" "no IMU samples" "$J" filter "$T/b.db" -o "$T/w.db"
expect_error "unknown motion" "walk" "$J" sim walk -o "$T/v.db"

echo "$pass passed, $failures failed"
[[ $failures -eq 0 ]]
