#!/usr/bin/env bash
# End-to-end checks of calibration on the command line: sim cube -> calibrate -> filter
# --calibration -> eval (sensor errors against the simulator's truth); filter --calibrate; the
# errors for missing faces and bad calibration files (message and exit status).
#   calibrate_test.sh JUMPTRACK_BINARY
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"
# Sensor errors of an eval --json within issue 5's targets (accel bias 0.01 m/s^2, gyro bias
# 0.02 deg/s, sensitivity 0.2 %).
errors_small() {
  /usr/bin/python3 - "$1" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
lim = {"bias_accel": 0.01, "bias_rate": 0.02 * math.pi / 180, "scale_accel": 0.002}
bad = [(k, v["error"]) for k, v in d["sensor_errors"].items() for p, l in lim.items() if k.startswith(p) and abs(v["error"]) > l]
print("sensor errors:", {k: "%.2e" % v["error"] for k, v in d["sensor_errors"].items()})
sys.exit(1 if bad or not d["sensor_errors"] else 0)
PY
}

"$J" sim cube --seed 5 -o "$T/cube.db" > /dev/null
"$J" calibrate "$T/cube.db" -o "$T/cal.toml" > "$T/summary.txt"
check "calibrate writes calibration.toml" test -s "$T/cal.toml"
check "summary names the poses and faces" grep -q "7 static poses" "$T/summary.txt"
check "summary reports no missing face" grep -q "faces missing: none" "$T/summary.txt"
check "file has every section" bash -c "grep -q '^\[calibration\]' '$T/cal.toml' && grep -q '^\[accel\]' '$T/cal.toml' && grep -q '^\[gyro\]' '$T/cal.toml'"
expect_error "refuses to overwrite the calibration" "already exists" "$J" calibrate "$T/cube.db" -o "$T/cal.toml"
"$J" calibrate "$T/cube.db" -o "$T/cal.toml" --overwrite --json > "$T/cal.json"
check "--json is one JSON object with the parameters" /usr/bin/python3 -c "import json; d=json.load(open('$T/cal.json')); assert d['poses']==7 and len(d['sigma_bias_accel_mps2'])==3 and d['faces_missing']==[]"

"$J" filter "$T/cube.db" -o "$T/f.db" --calibration "$T/cal.toml" -q
"$J" eval "$T/f.db" --json > "$T/f.json"
check "filter --calibration: sensor errors within the targets" errors_small "$T/f.json"
check "filter --calibration is recorded in meta" \
  test "$(sqlite3 "$T/f.db" "select value from meta where key='filter_calibration'")" = "$T/cal.toml"

"$J" filter "$T/cube.db" -o "$T/s.db" --calibrate -q
"$J" eval "$T/s.db" --json > "$T/s.json"
check "filter --calibrate: sensor errors within the targets" errors_small "$T/s.json"
check "filter --calibrate is recorded in meta as self" \
  test "$(sqlite3 "$T/s.db" "select value from meta where key='filter_calibration'")" = self

# The first 20 s of the cube hold +z, +y, -x and -z up only.
"$J" sim cube --seed 5 --duration-s 20 -o "$T/short.db" > /dev/null
expect_error "missing faces are named with the fix" "no pose with -y up (+y face down); turn the sensor so that its +y face points down" \
  "$J" calibrate "$T/short.db" -o "$T/short.toml"
check "no file is written when the fit fails" test ! -e "$T/short.toml"
expect_error "filter --calibrate fails the same way" "no pose with +x up" "$J" filter "$T/short.db" -o "$T/x.db" --calibrate
"$J" calibrate "$T/short.db" -o "$T/short.toml" --observable-only > "$T/short.txt"
check "--observable-only fits the rest and says what is not estimated" grep -q "not estimated" "$T/short.txt"

sed 's/^poses = .*/poses = "seven"/' "$T/cal.toml" > "$T/bad.toml"
expect_error "bad value in calibration.toml" "key 'calibration.poses' expects an integer, found a string" \
  "$J" filter "$T/cube.db" -o "$T/y.db" --calibration "$T/bad.toml"
sed 's/^\[gyro\]/[gyro]\nbias_dps = [0, 0, 0]/' "$T/cal.toml" > "$T/unknown.toml"
expect_error "unknown key in calibration.toml" "unknown key 'gyro.bias_dps'" \
  "$J" filter "$T/cube.db" -o "$T/z.db" --calibration "$T/unknown.toml"
expect_error "missing calibration file" "no such file" "$J" filter "$T/cube.db" -o "$T/w.db" --calibration "$T/none.toml"
sed 's/^temperature_c = .*/temperature_c = 60.0/' "$T/cal.toml" > "$T/hot.toml"
out=$("$J" filter "$T/cube.db" -o "$T/h.db" --calibration "$T/hot.toml" -q 2>&1)
check "warns when the recording is far from the calibration temperature" bash -c "[[ '$out' == *'recorded at 25.0 C, the calibration at 60.0 C'* ]]"
expect_error "calibrate needs an input" "needs an input recording" "$J" calibrate -o "$T/v.toml"

"$J" calibrate --live -o "$T/live.toml" > "$T/live.txt"
check "--live guides through six faces and fits" bash -c "grep -q 'face 6 of 6' '$T/live.txt' && grep -q 'all six faces done' '$T/live.txt' && test -s '$T/live.toml'"

# --live from a sensor source: the cube recording replayed through the same loop as a board's chip
# (hal::ImuSource). Every face is found; the calibration it writes is that of the offline fit
# within the targets (filter with it, sensor errors against the simulator's truth).
"$J" calibrate --live --source "replay:$T/cube.db" -o "$T/live_replay.toml" > "$T/live_replay.txt"
check "--live --source replay: guides through six faces and fits" \
  bash -c "grep -q 'all six faces done' '$T/live_replay.txt' && grep -q 'faces missing: none' '$T/live_replay.txt'"
"$J" filter "$T/cube.db" -o "$T/lr.db" --calibration "$T/live_replay.toml" -q
"$J" eval "$T/lr.db" --json > "$T/lr.json"
check "--live --source replay: sensor errors within the targets" errors_small "$T/lr.json"
expect_error "--live: a recording without all faces says how many were done" "ran out of samples with 4 of 6 faces done" \
  "$J" calibrate --live --source "replay:$T/short.db" -o "$T/live_short.toml"
check "--live: nothing written when it does not finish" test ! -e "$T/live_short.toml"
printf '[device]\nchip = "icm42688"\nbus = "spi"\npath = "/dev/spidev9.9"\n' > "$T/dev.toml"
expect_error "--live --config: a missing device is named before anything starts" "/dev/spidev9.9" \
  "$J" calibrate --live --config "$T/dev.toml" -o "$T/live_dev.toml"
printf '[filter]\ngravity_mps2 = 9.81\n' > "$T/nodev.toml"
expect_error "--live --config without [device]" "no [device] table" \
  "$J" calibrate --live --config "$T/nodev.toml" -o "$T/live_dev.toml"
expect_error "--source without --live" "are for calibrate --live" \
  "$J" calibrate "$T/cube.db" --source "replay:$T/cube.db" -o "$T/x.toml"
expect_error "--live --source: only replay" "expects replay:REC.db" "$J" calibrate --live --source sim:cube -o "$T/x.toml"

echo "$pass passed, $failures failed"
[[ $failures -eq 0 ]]
