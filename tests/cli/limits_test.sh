#!/usr/bin/env bash
# Issue 14 items 3 and 4: every configuration value and every imported value checked, with
# bounded memory. Each case of the issue's table with real files (the big ones generated here);
# exit codes as in README.md#exit-codes: 2 usage (configuration, --set, options), 3 bad input.
#   tests/cli/limits_test.sh JUMPTRACK
set -uo pipefail
J=${1:?usage: limits_test.sh JUMPTRACK}
source "$(dirname "$0")/lib.sh"

# Virtual memory bound for the "bounded memory" cases: 300 MB (the issue saw 705 MB, 1.49 GB
# and 428 MB resident before).
limited() { (ulimit -v 307200 && exec "$@"); }

"$J" sim static --duration-s 2 -o "$T/s.db" > /dev/null || { echo "FAIL: sim"; exit 1; }

# ---- configuration: one case per row of the issue's table --------------------------------
filt() { "$J" filter "$T/s.db" -o "$T/out.db" --overwrite -q "$@"; }
expect_exit "gravity nan" 2 "key 'filter.gravity_mps2' = nan is out of range: expects [9.7, 9.9] m/s²" \
  filt --set filter.gravity_mps2=nan
for key in filter.process_noise.rate_walk_radps_per_sqrts filter.process_noise.accel_walk_mps2_per_sqrts \
  filter.process_noise.bias_accel_walk_mps2_per_sqrts filter.process_noise.bias_rate_walk_radps_per_sqrts \
  filter.process_noise.scale_accel_walk_per_sqrts filter.measurement_noise.accel_xy_mps2 \
  filter.measurement_noise.accel_z_mps2 filter.measurement_noise.rate_radps \
  filter.measurement_noise.zero_velocity_mps filter.measurement_noise.zero_rate_radps; do
  for v in 0 -1 nan inf 1e300; do
    expect_exit "$key=$v" 2 "key '$key' = " filt --set "$key=$v"
  done
done
expect_exit "threshold 0" 2 "key 'rest_detector.threshold' = 0 is out of range: expects (0, 1e12]" \
  filt --set rest_detector.threshold=0
expect_exit "threshold -5" 2 "key 'rest_detector.threshold' = -5 is out of range" \
  filt --set rest_detector.threshold=-5
expect_exit "init.duration_s -1" 2 "key 'init.duration_s' = -1 is out of range: expects [0, 60] s" \
  filt --set init.duration_s=-1
expect_exit "max_dt_s nan" 2 "key 'filter.safeguards.max_dt_s' = nan is out of range: expects (0, 60] s" \
  filt --set filter.safeguards.max_dt_s=nan
expect_exit "window_samples does not wrap" 2 \
  "key 'rest_detector.window_samples' = 4294967306 is out of range: expects [1, 256]" \
  filt --set rest_detector.window_samples=4294967306
expect_exit "capacity does not wrap" 2 \
  "key 'smoother.capacity_samples' = 4294967298 is out of range: expects [2, 120000]" \
  filt --set smoother.capacity_samples=4294967298
rm -f "$T/out.db"
expect_exit "capacity 1e7 refused before allocating" 2 \
  "key 'smoother.capacity_samples' = 10000000 is out of range" \
  limited "$J" filter "$T/s.db" -o "$T/out.db" -q --set smoother.capacity_samples=10000000
check "no output after a refused configuration" test ! -e "$T/out.db"
# within the range but more than this machine gives: the allocation failure names the key (a
# recording longer than the history: filter sizes the history to a shorter recording)
"$J" sim static --duration-s 125 -o "$T/long.db" > /dev/null || { echo "FAIL: sim long"; exit 1; }
expect_exit "history ring that does not fit names the key" 2 \
  "out of memory for the smoother's history: smoother.capacity_samples = 120000 needs 170 MB" \
  bash -c "ulimit -v 150000 && exec \"\$0\" filter \"$T/long.db\" -o \"$T/oom.db\" -q --set smoother.capacity_samples=120000" "$J"
printf '[filter]\ngravity_mps2 = 9.81\n\n[init]\nduration_s = -1.0\n' > "$T/neg.toml"
expect_exit "a file's value names file:line" 2 "neg.toml:5: key 'init.duration_s' = -1 is out of range" \
  filt --config "$T/neg.toml"
expect_exit "sim checks too" 2 "key 'sim.rate_hz' = 0 is out of range" \
  "$J" sim static -o "$T/sim0.db" --set sim.rate_hz=0
check "the limits keep valid values" filt --set filter.gravity_mps2=9.81 --set rest_detector.threshold=1e7 \
  --set smoother.capacity_samples=120000

deep=$(printf 'a.%.0s' $(seq 30000))b
expect_exit "30000-part key in --set" 2 "nests deeper than 4 levels" limited "$J" filter "$T/s.db" \
  -o "$T/out.db" --overwrite -q --set "$deep=1"
printf '%s = 1\n' "$deep" > "$T/deep.toml"
expect_exit "30000-part key in --config" 2 "deep.toml:1: more than 64 '.' on one line" \
  limited "$J" filter "$T/s.db" -o "$T/out.db" --overwrite -q --config "$T/deep.toml"
printf '[sim]\n%s = 1\n' "$(printf 'a.%.0s' $(seq 300000))b" > "$T/deeper.toml"  # crashed the parser
expect_exit "300000-part key in --config" 2 "deeper.toml:2: more than 64 '.'" \
  filt --config "$T/deeper.toml"

{ printf '[filter.initial]\nbias_accel_mps2 = ['; head -c 80000000 /dev/zero | tr '\0' ' '; printf '0.0, 0.0, 0.0]\n'; } > "$T/array.toml"
expect_exit "80 MB TOML array refused in bounded memory" 2 "configuration file is larger than 1048576 bytes" \
  limited "$J" filter "$T/s.db" -o "$T/out.db" --overwrite -q --config "$T/array.toml"
{ printf '[log]\npath = "'; head -c 100000000 /dev/zero | tr '\0' x; printf '"\n'; } > "$T/string.toml"
expect_exit "100 MB TOML string refused in bounded memory" 2 "configuration file is larger than 1048576 bytes" \
  limited "$J" filter "$T/s.db" -o "$T/out.db" --overwrite -q --config "$T/string.toml"
rm -f "$T/array.toml" "$T/string.toml"
printf '[log]\npath = "%s"\n' "$(head -c 5000 /dev/zero | tr '\0' x)" > "$T/long.toml"
expect_exit "a string longer than its bound" 2 \
  "long.toml:2: key 'log.path' = a string of 5000 bytes is out of range: expects at most 4096 bytes" \
  filt --config "$T/long.toml"

# calibration file: the same rules, bad values exit 3
"$J" calibrate --help > /dev/null 2>&1
cat > "$T/cal.toml" << 'EOF'
[calibration]
format_version = 1
sensor_id = "test"
source = "test"
date_utc = "2025-03-01T12:00:00Z"
gravity_mps2 = 9.81
poses = 6
residual_rms_mps2 = 0.001
not_estimated = []

[accel]
bias_mps2 = [0.0, 0.0, 0.0]
sigma_bias_mps2 = [0.01, 0.01, 0.01]
scale = [1.0, 1.0, 1.0]
sigma_scale = [0.001, 0.001, 0.001]
misalignment_rad = [0.0, 0.0, 0.0]
sigma_misalignment_rad = [0.001, 0.001, 0.001]

[gyro]
bias_radps = [0.0, 0.0, 0.0]
sigma_bias_radps = [0.001, 0.001, 0.001]
scale = [1.0, 1.0, 1.0]
sigma_scale = [0.001, 0.001, 0.001]
EOF
check "a valid calibration file is applied" filt --calibration "$T/cal.toml"
sed 's/^bias_radps = .*/bias_radps = [0.0, nan, 0.0]/' "$T/cal.toml" > "$T/cal_nan.toml"
expect_exit "calibration nan" 3 "cal_nan.toml:20: key 'gyro.bias_radps' entry 2 = nan is out of range" \
  filt --calibration "$T/cal_nan.toml"
sed 's/^scale = \[1.0, 1.0, 1.0\]/scale = [1e300, 1.0, 1.0]/' "$T/cal.toml" > "$T/cal_big.toml"
expect_exit "calibration scale 1e300" 3 "entry 1 = 1e+300 is out of range: expects [0.5, 2.0]" \
  filt --calibration "$T/cal_big.toml"
{ cat "$T/cal.toml"; head -c 100000 /dev/zero | tr '\0' '#'; echo; } > "$T/cal_huge.toml"
expect_exit "calibration file size" 3 "larger than 65536 bytes" filt --calibration "$T/cal_huge.toml"

# sim's own options are [sim] keys, checked by the same ranges (a day, 100 kHz at most)
expect_exit "sim --duration-s 1e300" 2 "key 'sim.duration_s' = 1e+300 is out of range: expects [0, 86400] s" \
  "$J" sim cube -o "$T/simlong.db" --duration-s 1e300
check "sim --duration-s 1e300: no file" test ! -e "$T/simlong.db"
expect_exit "sim --rate-hz 1e9" 2 "key 'sim.rate_hz' = 1e+09 is out of range" "$J" sim cube -o "$T/simlong.db" --rate-hz 1e9

# ---- imported values ---------------------------------------------------------------------
H=t_s,accel_x_mps2,accel_y_mps2,accel_z_mps2,rate_x_radps,rate_y_radps,rate_z_radps
row() { printf '%s,0.1,0.2,9.8,0.01,0.02,0.03\n' "$1"; }
csv_with() {  # NAME CELL: a csv whose line 3, column 2 is CELL
  { echo "$H"; row 0; printf '0.001,%s,0.2,9.8,0.01,0.02,0.03\n' "$2"; row 0.002; } > "$T/$1.csv"
}
imp() { "$J" import "$@" --overwrite -q; }
csv_with big 1e300
expect_exit "cell 1e300" 3 "big.csv:3: column 2 'accel_x_mps2': '1e300' is 1e+300 m/s² as acceleration, outside -2000 .. 2000 m/s²" \
  imp csv "$T/big.csv" -o "$T/big.db"
check "no recording from a refused import" test ! -e "$T/big.db"
csv_with f39 1e39
expect_exit "cell 1e39 (overflows float)" 3 "f39.csv:3: column 2 'accel_x_mps2': '1e39'" imp csv "$T/f39.csv" -o "$T/x.db"
csv_with inf inf
expect_exit "csv inf text" 3 "inf.csv:3: column 2 'accel_x_mps2': expected a finite number (or nan for missing data), found 'inf'" \
  imp csv "$T/inf.csv" -o "$T/x.db"
{ echo "$H"; row 0; printf '0.001,0.1,0.2,9.8,250,0.02,0.03\n'; } > "$T/rate.csv"
expect_exit "rate above 200 rad/s" 3 "rate.csv:3: column 5 'rate_x_radps': '250' is 250 rad/s as angular rate, outside -200 .. 200 rad/s" \
  imp csv "$T/rate.csv" -o "$T/x.db"
{ echo "$H,temperature_c"; printf '0,0.1,0.2,9.8,0.01,0.02,0.03,25\n0.001,0.1,0.2,9.8,0.01,0.02,0.03,300\n'; } > "$T/temp.csv"
expect_exit "temperature above 200 °C" 3 "temp.csv:3: column 8 'temperature_c': '300' is 300 °C" \
  imp csv "$T/temp.csv" -o "$T/x.db"
{ echo "$H"; row 0; row 1e10; } > "$T/t10.csv"
expect_exit "t_s = 1e10" 3 "t10.csv:3: column 1 't_s': time '1e10' s is outside ±4e+09 s" imp csv "$T/t10.csv" -o "$T/x.db"
{ echo "$H"; row -1e300; row 0; } > "$T/tneg.csv"
expect_exit "t_s = -1e300" 3 "tneg.csv:2: column 1 't_s': time '-1e300' s is outside" imp csv "$T/tneg.csv" -o "$T/x.db"
{ echo "time_ns,accel_x_mps2,accel_y_mps2,accel_z_mps2,rate_x_radps,rate_y_radps,rate_z_radps"
  printf '0,0,0,9.8,0,0,0\n9000000000000000000,0,0,9.8,0,0,0\n'; } > "$T/tns.csv"
expect_exit "time_ns beyond the bound" 3 "tns.csv:3: column 1 'time_ns': time 9000000000000000000 ns is outside" \
  imp csv "$T/tns.csv" -o "$T/x.db"
{ echo "$H"; row 0; row 0.001; } > "$T/good.csv"
expect_exit "--accel-scale 1e300" 2 "--accel-scale 1e+300: expects a factor in 1e-06 .. 1e+06" \
  imp csv "$T/good.csv" -o "$T/x.db" --accel-scale 1e300
expect_exit "--rate-scale 1e-9" 2 "--rate-scale 1e-09: expects a factor" imp csv "$T/good.csv" -o "$T/x.db" --rate-scale 1e-9
expect_exit "scale that overflows a cell" 3 "as acceleration, outside" \
  imp csv "$T/good.csv" -o "$T/x.db" --accel-scale 1e6

# every importer: the same checks through the shared helpers
{ echo "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),Accelerometer Y (g),Accelerometer Z (g)"
  printf '0,0.1,0.2,0.3,0.0,0.0,1.0\n0.01,0.1,0.2,0.3,0.0,1e39,1.0\n'; } > "$T/xio.csv"
expect_exit "xio 1e39" 3 "xio.csv:3: column 6 'Accelerometer Y (g)': '1e39'" imp xio "$T/xio.csv" -o "$T/x.db"
P=t_s,acc_x_mps2,acc_y_mps2,acc_z_mps2,gyro_x_radps,gyro_y_radps,gyro_z_radps,vicon_x_m,vicon_y_m,vicon_z_m,zv_shoe_opt,zv_ared_opt,zv_amvd_opt,zv_mbgtd_opt,zv_vicon_opt
{ echo "$P"; printf '0.005,0,0,-9.8,0,0,0,0,0,0,1,1,1,1,1\n1e10,0,0,-9.8,0,0,0,0,0,0,1,1,1,1,1\n'; } > "$T/pyshoe.csv"
expect_exit "pyshoe t_s 1e10" 3 "pyshoe.csv:3: column 1 't_s': time '1e10' s is outside" imp pyshoe "$T/pyshoe.csv" -o "$T/x.db"
B=t_s,gyr_x_radps,gyr_y_radps,gyr_z_radps,acc_x_mps2,acc_y_mps2,acc_z_mps2,movement,opt_qw,opt_qx,opt_qy,opt_qz,opt_px_m,opt_py_m,opt_pz_m
{ echo "$B"; printf '0,0,0,0,0,0,9.8,0,nan,nan,nan,nan,0,0,0\n0.0035,0,-inf,0,0,0,9.8,0,nan,nan,nan,nan,0,0,0\n'; } > "$T/broad.csv"
expect_exit "broad -inf" 3 "broad.csv:3: column 3 'gyr_y_radps': expected a finite number" imp broad "$T/broad.csv" -o "$T/x.db"
{ echo "t_s,acc_x_counts,acc_y_counts,acc_z_counts,gyro_x_counts,gyro_y_counts,gyro_z_counts"
  printf '0.02,33108,33329,36429,32786,32429,32499\n0.03,33108,33329,36429,99999999999,32429,32499\n'; } > "$T/imutk.csv"
expect_exit "imutk counts far beyond the bound" 3 "imutk.csv:3: column 5 'gyro_x_counts': '99999999999' is" \
  imp imutk "$T/imutk.csv" -o "$T/x.db"

# bounded memory for any line length: a 10 MB header of commas, a 10 MB line of digits
{ head -c 10000000 /dev/zero | tr '\0' ,; echo; row 0; } > "$T/commas.csv"
expect_exit "10 MB header of commas" 3 "commas.csv:1: more than 256 comma-separated fields" \
  limited "$J" import csv "$T/commas.csv" -o "$T/x.db" -q
{ echo "$H"; row 0; head -c 10000000 /dev/zero | tr '\0' 7; echo; } > "$T/longline.csv"
expect_exit "10 MB data line" 3 "longline.csv:3: line longer than 65536 bytes" \
  limited "$J" import csv "$T/longline.csv" -o "$T/x.db" -q
rm -f "$T/commas.csv" "$T/longline.csv"
peak=$( { /usr/bin/time -f '%M' "$J" import csv "$T/good.csv" -o "$T/x.db" --overwrite -q; } 2>&1 | tail -1)
check "a small import stays small (peak ${peak} kB < 100000 kB)" test "${peak:-999999}" -lt 100000

# line endings: LF, CRLF and CR-only give the same samples
{ echo "$H"; row 0; row 0.001; row 0.002; } > "$T/lf.csv"
sed 's/$/\r/' "$T/lf.csv" > "$T/crlf.csv"
tr '\n' '\r' < "$T/lf.csv" > "$T/cr.csv"
for e in lf crlf cr; do
  check "$e line endings import" imp csv "$T/$e.csv" -o "$T/$e.db"
done
dump() { sqlite3 "$1" 'select time_ns, accel_x_mps2, rate_z_radps from imu order by time_ns'; }
check "CRLF: same samples as LF" test "$(dump "$T/crlf.db")" = "$(dump "$T/lf.db")"
check "CR-only: same samples as LF" test "$(dump "$T/cr.db")" = "$(dump "$T/lf.db")"
check "CR-only: 3 samples" test "$(sqlite3 "$T/cr.db" 'select count(*) from imu')" = 3
printf '%s\r%s\r' "$H" "$(row 0 | tr -d '\n')" > "$T/cr_bad.csv"
printf '0.001,x,0.2,9.8,0.01,0.02,0.03\r' >> "$T/cr_bad.csv"
expect_exit "CR-only: errors name the right line" 3 "cr_bad.csv:3: column 2 'accel_x_mps2': expected a number, found 'x'" \
  imp csv "$T/cr_bad.csv" -o "$T/x.db"

finish limits_test
