#!/usr/bin/env bash
# End-to-end checks of the jumps: `filter` writes table jump, `jumptrack jumps` prints it (table,
# --json, --csv with its refusal), an unfiltered recording is refused, `run --stream` prints one
# {"type":"jump"} line per jump and records the jump rows, and the real sacrum-belt CMJ of the
# shared data is exactly one jump with a flight of 0.25 to 0.6 s (docs/jumps.md).
#   jumps_test.sh JUMPTRACK_BINARY SHARED_DATA_DIR SOURCE_DIR
set -uo pipefail
J=$1
BODY=$3/configs/body-worn.toml  # the configuration for a body-worn sensor (standing is rest)
source "$(dirname "$0")/lib.sh"
D=$(shared_data_dir "$2")
q() { sqlite3 -readonly "$1" "$2"; }
PY=/usr/bin/python3

cat > "$T/sim.toml" <<'TOML'
[sim]
motion = "jump"
rate_hz = 200.0
jumps = 3
jump_height_m = 0.3
TOML

check "sim" bash -c "'$J' sim jump --config '$T/sim.toml' -o '$T/sim.db' > /dev/null"
expect_exit "jumps before filter" 1 "jumptrack filter" "$J" jumps "$T/sim.db"
check "filter" "$J" filter "$T/sim.db" -o "$T/f.db" -q --config "$BODY"
check "3 jump rows" test "$(q "$T/f.db" 'select count(*) from jump')" = 3
check "all smoothed" test "$(q "$T/f.db" 'select count(*) from jump where smoothed = 1')" = 3
check "meta jumps_detected" test "$(q "$T/f.db" "select value from meta where key='jumps_detected'")" = 3
# the simulated jumps fly 0.3 m: g t^2 / 8 within 1 cm, all cmj
check "heights from flight time" test "$(q "$T/f.db" \
  "select count(*) from jump where kind = 'cmj' and abs(height_flight_m - 0.3) < 0.01")" = 3
out=$("$J" jumps "$T/f.db")
check "table: 3 cmj lines" test "$(grep -cE '^[0-9]+ +[0-9.]+ cmj ' <<< "$out")" = 3
check "table: 3 truth lines beside them" test "$(grep -cE '^truth +[0-9.]+ cmj ' <<< "$out")" = 3
check "table: header" grep -q "h_velocity" <<< "$out"
check "json parses" "$PY" -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d['jumps']) == 3, d
for j in d['jumps']:
    assert j['kind'] == 'cmj' and abs(j['flight_time_s'] - 0.4946) < 0.007, j
    assert j['contact_time_s'] is None and j['smoothed'] is True, j
" <("$J" jumps "$T/f.db" --json)
check "csv written" bash -c "'$J' jumps '$T/f.db' --csv '$T/j.csv' > /dev/null"
check "csv: header and 3 lines" test "$(wc -l < "$T/j.csv")" = 4
expect_exit "csv not overwritten" 4 "already exists" "$J" jumps "$T/f.db" --csv "$T/j.csv"
check "csv --overwrite" bash -c "'$J' jumps '$T/f.db' --csv '$T/j.csv' --overwrite > /dev/null"
# smoother.covariance = "filtered": the same heights, sigmas at least the smoothed ones, and a note
check "filter, state-only smoother" "$J" filter "$T/sim.db" -o "$T/sa.db" -q --config "$BODY" \
  --set 'smoother.covariance="filtered"'
check "state-only: the same heights within 1 mm, sigmas not below" test "$(sqlite3 -readonly "$T/f.db" \
  "attach '$T/sa.db' as b; select count(*) from jump a join b.jump c using(jump_id)
   where abs(a.height_velocity_m - c.height_velocity_m) < 1e-3
     and c.sigma_height_velocity_m >= a.sigma_height_velocity_m")" = 3
echo "state-only / covariance pass, sigma of h_velocity per jump: $(sqlite3 -readonly "$T/f.db" \
  "attach '$T/sa.db' as b; select group_concat(printf('%.2f', c.sigma_height_velocity_m / a.sigma_height_velocity_m), ' ')
   from jump a join b.jump c using(jump_id)")"
check "state-only: the table says where the sigmas come from" \
  grep -q 'σ of the smoothed jumps: the filter' <<< "$("$J" jumps "$T/sa.db")"
check "smoothed covariance: no such note" bash -c "! grep -q 'σ of the smoothed jumps' <<< \"\$('$J' jumps '$T/f.db')\""
# --no-smoother: the filtered estimate
check "filter --no-smoother" "$J" filter "$T/sim.db" -o "$T/n.db" -q --no-smoother --config "$BODY"
check "no-smoother: smoothed = 0" test "$(q "$T/n.db" 'select count(*) from jump where smoothed = 0')" = 3
# a format_version 2 recording (no jump tables) is refused with the command to run
cp "$T/f.db" "$T/v2.db"
sqlite3 "$T/v2.db" "DROP TABLE jump; DROP TABLE truth_jump; UPDATE meta SET value = '2' WHERE key = 'format_version';"
expect_exit "jumps of a version 2 file" 1 "jumptrack filter" "$J" jumps "$T/v2.db"
expect_exit "jumps of a missing file" 3 "no such file" "$J" jumps "$T/none.db"

# run: the detector in the real-time path, a jump row per landed jump, a stream line per jump
check "run --stream" bash -c "'$J' run --source sim:jump --config '$T/sim.toml' --as-fast-as-possible \
  --stream -o '$T/live.db' > '$T/stream.txt' 2> '$T/run.err'"
check "run: 3 jump lines" test "$(grep -c '"type":"jump"' "$T/stream.txt")" = 3
check "run: each jump line says its heights agree (simulated: within 1.5 cm)" test "$(grep -c '"heights_agree":true' "$T/stream.txt")" = 3
check "run: estimate lines unchanged" "$PY" -c "
import json, sys
lines = [json.loads(l) for l in open(sys.argv[1])]
est = [l for l in lines if 'type' not in l]
jumps = [l for l in lines if l.get('type') == 'jump']
assert est and all(set(l) == {'index', 'time_ns', 'frame', 'q', 'pos_global_m', 'vel_global_mps', 'at_rest'} for l in est)
for j in jumps:
    assert j['kind'] == 'cmj' and abs(j['flight_time_ms'] - 494.6) < 7 and abs(j['height_flight_m'] - 0.3) < 0.01, j
    # the live take-off velocity: from the flight's filtered estimates (within 0.5 cm here; 2.5 cm
    # off when it was the estimate at the take-off instant)
    assert abs(j['height_velocity_m'] - 0.3) < 0.015, j
# in sample time, each jump line comes before the estimate lines of 0.5 s after its landing
# (the real-time thread hands the jump over before it makes those estimates)
for i, l in enumerate(lines):
    if l.get('type') == 'jump':
        before = [e['time_ns'] for e in lines[:i] if 'type' not in e]
        assert max(before, default=0) <= l['landing_ns'] + 500000000, (max(before, default=0), l)
" "$T/stream.txt"
check "run: 3 jump rows, filtered" test "$(q "$T/live.db" 'select count(*) from jump where smoothed = 0')" = 3
check "run: jumps reads them" bash -c "'$J' jumps '$T/live.db' | grep -cE '^[0-9]+ +[0-9.]+ cmj ' | grep -qx 3"
# live squat jumps (pushed from a held squat) are squat_jump, as the smoothed ones: in the stream and the rows
check "run --stream of squat jumps" bash -c "'$J' run --source sim:jump --config '$BODY' --set 'sim.jump.type=\"squat\"' \
  --as-fast-as-possible --stream -o '$T/live_sq.db' > '$T/stream_sq.txt' 2> '$T/run_sq.err'"
check "run: 3 squat_jump lines" test "$(grep -c '"kind":"squat_jump"' "$T/stream_sq.txt")" = 3
check "run: 3 squat_jump rows" test "$(q "$T/live_sq.db" "select count(*) from jump where kind = 'squat_jump' and smoothed = 0")" = 3

# the real 128 Hz sacrum belt: one CMJ, flight 0.25 to 0.6 s
BELT=$D/jump_belt_imu_mcginnis/example_cmj.csv
if need_shared_data "$BELT"; then
  check "belt: import" "$J" import csv "$BELT" -o "$T/belt.db" -q
  check "belt: filter" "$J" filter "$T/belt.db" -o "$T/beltf.db" -q --config "$BODY"
  check "belt: one jump, flight 0.25-0.6 s" "$PY" -c "
import json, sys
d = json.load(open(sys.argv[1]))
assert len(d['jumps']) == 1, d['jumps']
assert 0.25 < d['jumps'][0]['flight_time_s'] < 0.6, d['jumps'][0]
assert 82.2 < d['jumps'][0]['takeoff_s'] < 82.4, d['jumps'][0]
" <("$J" jumps "$T/beltf.db" --json)
  # the flag follows its rule (within 3 cm or 3 combined sigma), and the table says why
  check "belt: heights_agree follows the 3 cm / 3 sigma rule" "$PY" -c "
import json, math, sys
j = json.load(open(sys.argv[1]))['jumps'][0]
diff = abs(j['height_flight_m'] - j['height_velocity_m'])
sigma = math.hypot(j['sigma_height_flight_m'], j['sigma_height_velocity_m'])
assert j['heights_agree'] == (diff <= max(0.03, 3 * sigma)), (j['heights_agree'], diff, sigma)
" <("$J" jumps "$T/beltf.db" --json)
  if [[ "$("$J" jumps "$T/beltf.db" --json)" == *'"heights_agree": false'* ]]; then
    check "belt: the table names the disagreement" bash -c "'$J' jumps '$T/beltf.db' | grep -q 'jump 0: h_flight and h_velocity disagree by'"
  fi
fi
# no false jump in walking and running (foot-mounted sensors of the shared data)
RUNF=$D/pyshoe_vicon_foot/2017-11-27-11-13-41.csv
if need_shared_data "$RUNF"; then
  check "running: import" "$J" import pyshoe "$RUNF" -o "$T/run.db" -q
  check "running: filter" bash -c "'$J' filter '$T/run.db' -o '$T/runf.db' -q 2> /dev/null"
  check "running: no jump" test "$(q "$T/runf.db" 'select count(*) from jump')" = 0
fi
WALK=$D/xio_gait_tracking_ngimu/short_walk.csv
if need_shared_data "$WALK"; then
  check "walking: import" "$J" import xio "$WALK" -o "$T/walk.db" -q
  check "walking: filter" bash -c "'$J' filter '$T/walk.db' -o '$T/walkf.db' -q 2> /dev/null"
  check "walking: no jump" test "$(q "$T/walkf.db" 'select count(*) from jump')" = 0
  check "walking: jumps says none" bash -c "'$J' jumps '$T/walkf.db' | grep -q 'no jumps detected'"
fi
finish jumps_test
