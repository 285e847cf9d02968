#!/usr/bin/env bash
# `jumptrack sim jump` with issue 15's realism (docs/simulator.md "jump"): the truth_jump rows of
# each jump type, the 128 Hz example series, clipping at a low accelerometer range with its flags,
# the same sensor errors for a seed whatever the motion, same seed same bytes, bad values refused.
#   sim_jump_test.sh JUMPTRACK_BINARY SOURCE_DIR
set -uo pipefail
J=$1
S=$2
source "$(dirname "$0")/lib.sh"
q() { sqlite3 "$1" "$2"; }

"$J" sim jump --jump-type drop --rate-hz 200 -o "$T/d.db" > /dev/null
check "drop: fall and drop_jump rows in turn" \
  test "$(q "$T/d.db" "select group_concat(kind) from (select kind from truth_jump order by jump_id)")" = "fall,drop_jump,fall,drop_jump,fall,drop_jump"
check "drop: contact 0.25 s and rsi = height_flight / contact for every rebound, none for a fall" \
  test "$(q "$T/d.db" "select count(*) = 3 and sum(abs(contact_time_s - 0.25) < 1e-12 and abs(rsi - height_flight_m / contact_time_s) < 1e-12) = 3 from truth_jump where kind = 'drop_jump'")" = 1
check "drop: falls have no contact time" \
  test "$(q "$T/d.db" "select count(*) from truth_jump where kind = 'fall' and contact_time_s is null and rsi is null")" = 3
check "truth sigmas are NULL and smoothed = 0" \
  test "$(q "$T/d.db" "select count(*) from truth_jump where sigma_flight_time_s is null and sigma_height_flight_m is null and sigma_apex_rise_m is null and smoothed = 0")" = 6
check "rebound take-off = previous fall's end, landing after take-off" \
  test "$(q "$T/d.db" "select count(*) from truth_jump a join truth_jump b on b.jump_id = a.jump_id + 1 where a.kind = 'fall' and b.time_ns = a.end_ns and b.landing_ns > b.time_ns")" = 3

"$J" sim jump --config "$S/configs/sim-jumps.toml" -o "$T/s.db" > /dev/null
check "series at 128 Hz: the samples 7.8125 ms apart" \
  test "$(q "$T/s.db" "select group_concat(time_ns) from (select time_ns from imu order by time_ns limit 3)")" = "0,7812500,15625000"
check "series: 14 truth rows, all five kinds" \
  test "$(q "$T/s.db" "select count(*) || ' ' || count(distinct kind) from truth_jump")" = "14 5"
check "series: standing at rest sways (a few mm/s), still only where a fade ends at a jump" \
  test "$(q "$T/s.db" "select max(sqrt(vel_x_mps*vel_x_mps+vel_y_mps*vel_y_mps+vel_z_mps*vel_z_mps)) between 0.002 and 0.02 and sum(abs(vel_x_mps)+abs(vel_y_mps) < 1e-6) < 20 and count(*) > 5000 from truth where at_rest")" = 1

"$J" sim jump --jumps 1 --jump-height-m 0.6 -o "$T/p16.db" > /dev/null
"$J" sim jump --jumps 1 --jump-height-m 0.6 --set sim.accel_range_g=8 -o "$T/p8.db" > /dev/null
check "16 g: an 11.5 g landing is not clipped" \
  test "$(q "$T/p16.db" "select landing_saturated = 0 and peak_landing_accel_mps2 > 11 * 9.80665 and (select count(*) from imu where flags & 7) = 0 from truth_jump")" = 1
check "8 g: the landing clips, flagged in the samples and the truth" \
  test "$(q "$T/p8.db" "select landing_saturated = 1 and (select count(*) from imu where flags & 7 and time_ns between landing_ns and end_ns) > 0 from truth_jump")" = 1

"$J" sim cube --seed 9 -o "$T/c9.db" > /dev/null
"$J" sim jump --seed 9 --mount phone --jump-type hops -o "$T/j9.db" > /dev/null
errs() { q "$1" "select group_concat(value) from (select value from meta where key like 'true_%' and key not like 'true_jump%' order by key)"; }
check "the same seed simulates the same sensor in cube and jump" test "$(errs "$T/c9.db")" = "$(errs "$T/j9.db")"
"$J" sim jump --seed 9 --mount phone --jump-type hops -o "$T/j9b.db" > /dev/null
check "same seed, same samples" \
  test "$(q "$T/j9.db" "select * from imu" | md5sum)" = "$(q "$T/j9b.db" "select * from imu" | md5sum)"

expect_exit "unknown --jump-type" 2 "--jump-type" "$J" sim jump --jump-type skip -o "$T/x.db"
expect_exit "unknown sim.jump.type in a config" 2 "jump.type" "$J" sim jump --set 'sim.jump.type="skip"' -o "$T/x.db"
expect_exit "sim.jump.wobble_hz out of range" 2 "key 'sim.jump.wobble_hz' = 100 is out of range" \
  "$J" sim jump --set sim.jump.wobble_hz=100 -o "$T/x.db"

finish sim_jump_test
