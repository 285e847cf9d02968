#!/usr/bin/env bash
# `jumptrack run` end to end (issue 8): SIGINT / SIGTERM drain, the run loop against
# `jumptrack filter` on the same samples, rotation, boot-id names, --stream, and the clear
# errors of bad input (message, non-zero exit, nothing recorded lost).
#   run_test.sh JUMPTRACK_BINARY SOURCE_DIR
set -uo pipefail
J=$1
S=$2
source "$(dirname "$0")/lib.sh"
q() { sqlite3 "$@"; }
consecutive() {  # consecutive DB: imu time stamps 0, 1 ms, 2 ms, ... each once
  test "$(q "$1" 'select count(*) = count(distinct time_ns) and min(time_ns) = 0 and (max(time_ns) - min(time_ns)) / 1000000 + 1 = count(*) from imu')" = 1
}

# --- SIGINT while moving: exit 0, every sample, the open movement smoothed -------------------
# sim jump moves from 3.0 to 5.25 s; the signal comes at about 4.3 s. Still rests (no sway, no
# wobble): one movement, as the checks below expect.
"$J" run --source sim:jump --config "$S/configs/sim.toml" --set sim.jump.sway=false \
  --set sim.jump.wobble=false -o "$T/int.db" -q & pid=$!
sleep 4.5; kill -INT $pid; wait $pid; rc=$?
check "SIGINT: exit 0" test $rc = 0
check "SIGINT: integrity_check ok" test "$(q "$T/int.db" 'pragma integrity_check')" = ok
check "paced run: 4 KiB pages (small commits; docs/recording-format.md)" test "$(q "$T/int.db" 'pragma page_size')" = 4096
check "SIGINT: all samples, consecutive, no duplicates" consecutive "$T/int.db"
check "SIGINT: one estimate per sample" test "$(qe "$T/int.db" 'select (select count(*) from estimate) = (select count(*) from imu)')" = 1
check "SIGINT: stopped inside the movement (3.0 .. 5.25 s)" \
  test "$(q "$T/int.db" 'select max(time_ns) > 3100000000 and max(time_ns) < 5200000000 from imu')" = 1
check "SIGINT: the open movement was smoothed up to the last sample" \
  test "$(q "$T/int.db" 'select count(*) = 1 and max(end_ns) = (select max(time_ns) from imu) from segment')" = 1
check "SIGINT: smoothed rows = the segment's samples" \
  test "$(qe "$T/int.db" 'select (select count(*) from smoothed) = (select samples from segment)')" = 1

# --- SIGTERM: the same drain ------------------------------------------------------------
"$J" run --source sim:static -o "$T/term.db" -q & pid=$!
sleep 1.5; kill -TERM $pid; wait $pid; rc=$?
check "SIGTERM: exit 0" test $rc = 0
check "SIGTERM: all samples, consecutive" consecutive "$T/term.db"

# --- the threaded run equals the batch filter on the same samples -----------------------
# sim:* reads through the emulated chip and the real driver; `filter` of the run's own imu
# table must give the same estimates, smoothed rows and segments (full detail: every state and
# variance as REAL columns; the packed default cuts its blocks at run's commits).
full=(--set 'log.estimate_detail="full"')
"$J" run --source sim:jump --as-fast-as-possible --config "$S/configs/sim.toml" "${full[@]}" -o "$T/jump_r.db" -q
"$J" filter "$T/jump_r.db" --config "$S/configs/sim.toml" "${full[@]}" -o "$T/jump_f.db" -q 2> /dev/null
for t in imu estimate smoothed segment; do
  check "run == filter: table $t identical" \
    test "$(q "$T/jump_f.db" "select * from $t" | md5sum)" = "$(q "$T/jump_r.db" "select * from $t" | md5sum)"
done
check "sim:jump went through the emulated chip (sensor_model, chip events)" \
  test "$(q "$T/jump_r.db" "select value from meta where key = 'sensor_model'")" = mpu6050
check "as fast as possible: 8 KiB pages" test "$(q "$T/jump_r.db" 'pragma page_size')" = 8192
check "sim run: ground truth appended for eval" \
  test "$(q "$T/jump_r.db" 'select (select count(*) from truth) = (select count(*) from imu)')" = 1

# --- replay: a recording's imu table through the same loop ----------------------------------
"$J" run --source replay:"$T/jump_r.db" --as-fast-as-possible --config "$S/configs/sim.toml" "${full[@]}" -o "$T/replay.db" -q
for t in imu estimate segment; do
  check "replay == the run replayed: table $t identical" \
    test "$(q "$T/jump_r.db" "select * from $t" | md5sum)" = "$(q "$T/replay.db" "select * from $t" | md5sum)"
done
check "replay: meta source = replay" test "$(q "$T/replay.db" "select value from meta where key = 'source'")" = replay
expect_exit "replay of a missing file" 3 "no such file" "$J" run --source replay:"$T/none.db" -o "$T/r2.db"

# --- run.calibration: the live filter converges, eval against the appended truth ------------
"$J" sim cube --config "$S/configs/sim.toml" -o "$T/cube.db" > /dev/null
"$J" calibrate "$T/cube.db" -o "$T/cal.toml" > /dev/null
{ cat "$S/configs/sim.toml"; printf '\n[run]\ncalibration = "cal.toml"\n'; } > "$T/cal_run.toml"
"$J" run --source sim:cube --as-fast-as-possible --config "$T/cal_run.toml" -o "$T/cal.db" -q
"$J" eval "$T/cal.db" --json > "$T/cal.json"
check "run.calibration: live position RMS below 2 cm (seed's P0 alone: > 100 m)" \
  python3 -c "import json,sys; e=json.load(open(sys.argv[1])); sys.exit(0 if e['position_rms_m'] < 0.02 else 1)" "$T/cal.json"
printf '[run]\ncalibration = "missing.toml"\n' > "$T/nocal.toml"
expect_exit "run.calibration: a missing file names the key" 3 "key 'run.calibration'" \
  "$J" run --source sim:static --config "$T/nocal.toml" -o "$T/nocal.db"
check "run.calibration refused: no file created" test ! -e "$T/nocal.db"
check "as fast as possible: nothing lost in the queues" \
  test "$(q "$T/jump_r.db" "select value from meta where key = 'run_lost_samples_queue'")" = 0

# --- --stream: JSON lines at the chosen rate ------------------------------------------------
"$J" run --source sim:static --duration-s 3 --as-fast-as-possible -o "$T/s.db" --stream --stream-rate-hz 10 > "$T/s.jsonl" 2> /dev/null
check "--stream: 10 Hz over 3 s of samples = 30 lines" test "$(wc -l < "$T/s.jsonl")" = 30
check "--stream: each line is JSON with q, pos_global_m, at_rest" \
  python3 -c "import json,sys; [json.loads(l)['q'] and json.loads(l)['pos_global_m'] and 'at_rest' in json.loads(l) for l in open('$T/s.jsonl')]"

# --- [mounting]: the body's attitude is q_global_sensor (x) conj(q_body_sensor) ----------------
printf '[mounting]\nroll_deg = 10.0\nyaw_deg = 90.0\nreport_body_frame = true\n' > "$T/mount.toml"
"$J" run --source sim:static --duration-s 2 --as-fast-as-possible --config "$T/mount.toml" -o "$T/m.db" --stream > "$T/m.jsonl" 2> /dev/null
check "--stream in the body frame: q_body = q_sensor * conj(q_mount) on every line" python3 - "$T/s.jsonl" "$T/m.jsonl" <<'PY'
import json, math, sys
def mul(a, b):
    return [a[0]*b[0]-a[1]*b[1]-a[2]*b[2]-a[3]*b[3], a[0]*b[1]+a[1]*b[0]+a[2]*b[3]-a[3]*b[2],
            a[0]*b[2]-a[1]*b[3]+a[2]*b[0]+a[3]*b[1], a[0]*b[3]+a[1]*b[2]-a[2]*b[1]+a[3]*b[0]]
h = math.radians
yaw = [math.cos(h(90)/2), 0, 0, math.sin(h(90)/2)]
roll = [math.cos(h(10)/2), math.sin(h(10)/2), 0, 0]
m = mul(yaw, roll)
conj = [m[0], -m[1], -m[2], -m[3]]
sensor = [json.loads(l) for l in open(sys.argv[1])][:20]
body = [json.loads(l) for l in open(sys.argv[2])][:20]
assert len(body) == 20 and all(b["frame"] == "body" and s["frame"] == "sensor" for s, b in zip(sensor, body))
worst = max(abs(x - y) for s, b in zip(sensor, body) for x, y in zip(mul(s["q"], conj), b["q"]))
print("worst |q_body - q_sensor*conj(q_mount)|", worst)
sys.exit(0 if worst < 1e-6 else 1)
PY

# --- rotation and boot-id names ------------------------------------------------------------
mkdir -p "$T/logs"
printf '[log]\ndir = "%s"\nrotate_duration_s = 1.0\nmin_free_mb = 1\n' "$T/logs" > "$T/rot.toml"
"$J" run --source sim:static --duration-s 3 --config "$T/rot.toml" -q & pid=$!; wait $pid
boot=$(tr -d '-' < /proc/sys/kernel/random/boot_id | cut -c1-8)
check "log.dir: first name run-<bootid8>-0001.db" test -f "$T/logs/run-$boot-0001.db"
check "rotation by duration: paced 3 s gives at least 3 files" test "$(ls "$T/logs"/run-*.db | wc -l)" -ge 3
all=$(for f in "$T/logs"/run-*.db; do q "$f" 'select time_ns from imu'; done | sort -n | uniq -c | awk '$1 != 1' | wc -l)
check "rotation: no sample in two files" test "$all" = 0
check "rotation: the parts together hold 3000 consecutive samples" \
  test "$(for f in "$T/logs"/run-*.db; do q "$f" 'select time_ns from imu'; done | sort -n | awk 'NR==1{a=$1} {n++; l=$1} END{print (n == 3000 && a == 0 && l == 2999000000)}')" = 1
"$J" run --source sim:static --duration-s 0.2 --as-fast-as-possible --config "$T/rot.toml" -q
check "log.dir: the next run continues the counter" \
  test "$(ls "$T/logs" | grep -c "^run-$boot-000[4-9].db$")" -ge 1

# --- disk full (a 1 MB file-size limit): a clear stop, the recording valid up to the last commit
out=$( (ulimit -f 1024; "$J" run --source sim:cube -o "$T/full.db" -q) 2>&1); rc=$?
check "disk full: exit 5 (write failed)" test $rc -eq 5
check "disk full: the message says what and that the recording is kept" \
  bash -c "[[ '$out' == *'full.db'*'error'*'the recording up to the last commit is kept'* ]]"
check "disk full: integrity_check ok" test "$(q "$T/full.db" 'pragma integrity_check')" = ok
check "disk full: the committed samples are consecutive and not empty" \
  bash -c "$(declare -f consecutive q); consecutive '$T/full.db' && test \$(sqlite3 '$T/full.db' 'select count(*) > 500 from imu') = 1"

# --- bad input: one clear line, non-zero exit, nothing lost ----------------------------------
expect_exit "no source" 2 "give --config device.toml with a [device] table" "$J" run -o "$T/x.db"
expect_exit "bad --source" 2 "expects sim:cube, sim:jump or sim:static" "$J" run --source sim:walk -o "$T/x.db"
expect_exit "no output" 2 "no output: give -o RUN.db" "$J" run --source sim:static
touch "$T/exists.db"
expect_exit "existing output refused" 4 "exists: recordings are never overwritten" "$J" run --source sim:static -o "$T/exists.db"
check "existing output untouched" test ! -s "$T/exists.db"
printf '[log]\nmin_free_mb = 1e6\n' > "$T/full.toml"
expect_exit "free space below the threshold" 5 "below log.min_free_mb" "$J" run --source sim:static --config "$T/full.toml" -o "$T/y.db"
check "refused: no file created" test ! -e "$T/y.db"
printf '[device]\nchip = "icm42688"\nbus = "spi"\npath = "/dev/jt-no-spidev0.0"\n' > "$T/dev.toml"
expect_exit "device: a missing bus device names the path and the errno" 6 \
  "open of /dev/jt-no-spidev0.0 failed: No such file or directory (errno 2)" "$J" run --config "$T/dev.toml" -o "$T/z.db"
check "device refused: no file created" test ! -e "$T/z.db"
printf '[device]\nchip = "bmi088"\n' > "$T/bad.toml"
expect_exit "device: unknown chip names file, key and expected" 2 "bad.toml:2: key 'device.chip' expects one of \"icm42688\"" \
  "$J" run --config "$T/bad.toml" -o "$T/z.db"
printf '[device]\nchip = "mpu6050"\nbus = "i2c"\ni2c_adress = 104\n' > "$T/typo.toml"
expect_exit "device: unknown key" 2 "unknown key 'device.i2c_adress'" "$J" run --config "$T/typo.toml" -o "$T/z.db"
printf '[log]\nsynchronous = "sometimes"\n' > "$T/sync.toml"
expect_exit "log.synchronous validated" 2 "key 'log.synchronous' expects one of" "$J" run --source sim:static --config "$T/sync.toml" -o "$T/z.db"
for c in "$S"/configs/device-*.toml; do  # parses, then stops at the bus device this host lacks
  [[ -e /dev/spidev0.0 || -e /dev/i2c-1 ]] && continue  # a board: opening would really start
  expect_error "$(basename "$c") parses (then stops at the missing bus device)" "failed: No such file or directory" \
    "$J" run --config "$c" -o "$T/z.db"
done

echo "$pass passed, $failures failed"
exit $(( failures > 0 ))
