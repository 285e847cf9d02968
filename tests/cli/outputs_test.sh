#!/usr/bin/env bash
# Outputs are atomic and inputs are never overwritten (issue 14, docs/outputs.md): with real files,
# real signals, concurrent writers, `ulimit -f` and (as root or with sudo) a full tmpfs.
#   outputs_test.sh JUMPTRACK
# Every case checks the exit code (4 refused, 5 write failed, 128+signal killed), that the inputs
# and an existing output keep their sha256sum, and that no `.NAME.tmp-*` temporary stays behind.
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"

sum() { sha256sum "$1" | cut -d' ' -f1; }
no_temps() { [[ -z $(find "$1" -name '.*.tmp-*' -print -quit) ]]; }
imu_rows() { sqlite3 "$1" "SELECT count(*) FROM imu"; }
absent() { [[ ! -e $1 && ! -L $1 ]]; }

"$J" sim static --duration-s 12 -o "$T/in.db" >/dev/null || { echo "FAIL: sim"; exit 1; }
"$J" sim cube -o "$T/cube.db" >/dev/null || { echo "FAIL: sim cube"; exit 1; }
in_sum=$(sum "$T/in.db")
in_rows=$(imu_rows "$T/in.db")
check "the input has rows" test "$in_rows" -eq 12000

# ---- an input is never an output, whatever the path (exit 4, before anything is written) ------
mkdir -p "$T/sub"
ln -s in.db "$T/sym.db"
ln "$T/in.db" "$T/hard.db"
for out in "$T/in.db" "$T/sub/../in.db" "$T/./sub/.././in.db" "$T/sym.db" "$T/hard.db"; do
  expect_exit "filter -o $out (the input) --overwrite" 4 "refusing to write over an input" \
    "$J" filter "$T/in.db" -o "$out" --overwrite
done
expect_exit "allan X -o X --overwrite" 4 "is also the input" \
  "$J" allan "$T/in.db" -o "$T/in.db" --overwrite
expect_exit "calibrate X -o X --overwrite" 4 "is also the input" \
  "$J" calibrate "$T/cube.db" -o "$T/cube.db" --overwrite
expect_exit "calibrate X -o symlink-to-X --overwrite" 4 "same file as the input" \
  "$J" calibrate "$T/in.db" -o "$T/sym.db" --overwrite
expect_exit "filter --calibration C -o C --overwrite" 4 "is also the input" \
  "$J" filter "$T/in.db" --calibration "$T/sub/../in.db" -o "$T/in.db" --overwrite
check "the input kept its bytes" test "$(sum "$T/in.db")" = "$in_sum"
check "the input kept its imu rows" test "$(imu_rows "$T/in.db")" -eq "$in_rows"

"$J" export "$T/in.db" --csv "$T/csv" >/dev/null
cp "$T/csv/imu.csv" "$T/same.csv"
csv_sum=$(sum "$T/same.csv")
expect_exit "import csv X -o X --overwrite" 4 "is also the input" \
  "$J" import csv "$T/same.csv" -o "$T/same.csv" --overwrite
check "the imported csv kept its bytes" test "$(sum "$T/same.csv")" = "$csv_sum"
# export into the folder of its input, the input being named like one of the CSV files
mkdir -p "$T/exp"
cp "$T/in.db" "$T/exp/imu.csv"
expect_exit "export into the folder holding its input" 4 "is also the input" \
  "$J" export "$T/exp/imu.csv" --csv "$T/exp" --overwrite
check "export's input kept its bytes" test "$(sum "$T/exp/imu.csv")" = "$in_sum"
check "export wrote no CSV beside its input" test "$(ls -A "$T/exp")" = "imu.csv"
printf '[sim]\nseed = 3\n' >"$T/sim.toml"
toml_sum=$(sum "$T/sim.toml")
expect_exit "sim --config C -o C --overwrite" 4 "is also the input" \
  "$J" sim static --duration-s 1 --config "$T/sim.toml" -o "$T/sim.toml" --overwrite
check "sim's configuration kept its bytes" test "$(sum "$T/sim.toml")" = "$toml_sum"

# ---- "already exists" says what to type (exit 4) --------------------------------------------
"$J" filter "$T/in.db" -o "$T/f.db" >/dev/null 2>&1
f_sum=$(sum "$T/f.db")
want="already exists: refusing to overwrite it (pass --overwrite to replace it"
expect_exit "filter: existing output" 4 "$want" "$J" filter "$T/in.db" -o "$T/f.db"
expect_exit "sim: existing output" 4 "$want" "$J" sim static --duration-s 1 -o "$T/f.db"
expect_exit "import: existing output" 4 "$want" "$J" import csv "$T/csv/imu.csv" -o "$T/f.db"
expect_exit "allan: existing output" 4 "$want" "$J" allan "$T/in.db" -o "$T/f.db"
expect_exit "calibrate: existing output" 4 "$want" "$J" calibrate "$T/cube.db" -o "$T/f.db"
expect_exit "export: existing CSV" 4 "$want" "$J" export "$T/in.db" --csv "$T/csv"
check "the refused output kept its bytes" test "$(sum "$T/f.db")" = "$f_sum"
out=$("$J" filter "$T/in.db" -o "$T/f.db" 2>&1)
check "no library names in the message" test "${out/OpenMode/}" = "$out"
check "no temporaries after the refusals" no_temps "$T"

# ---- a signal mid-write: no partial file, an existing output untouched, no temporary -----------
"$J" sim cube --duration-s 300 -o "$T/long.db" >/dev/null
# Waits (up to 60 s) until the command writes its temporary, then KILL_DELAY_S (default 0.5 s)
# more, and sends the signal.
kill_mid_write() {  # SIGNAL TEMP-GLOB COMMAND...
  local sig=$1 glob=$2; shift 2
  env --default-signal="$sig" "$@" >/dev/null 2>&1 &
  local pid=$! i
  for ((i = 0; i < 600; i++)); do
    compgen -G "$glob" >/dev/null && break
    sleep 0.1
  done
  sleep "${KILL_DELAY_S:-0.5}"
  kill -"$sig" "$pid"
  wait "$pid"
}
kill_mid_write TERM "$T/.lf.db.tmp-*" "$J" filter "$T/long.db" -o "$T/lf.db"
check "SIGTERM: exit 143 (got $?)" test $? -eq 143
check "SIGTERM: no partial output" absent "$T/lf.db"
check "SIGTERM: no temporary" no_temps "$T"
for sig in TERM INT HUP PIPE; do
  kill_mid_write $sig "$T/.f.db.tmp-*" "$J" filter "$T/long.db" -o "$T/f.db" --overwrite
  rc=$?
  code=$((128 + $(kill -l $sig)))
  check "SIG$sig on filter --overwrite: exit $code (got $rc)" test $rc -eq $code
  check "SIG$sig: the existing output kept its bytes" test "$(sum "$T/f.db")" = "$f_sum"
  check "SIG$sig: no temporary" no_temps "$T"
done
kill_mid_write TERM "$T/.s.db.tmp-*" "$J" sim cube --duration-s 600 -o "$T/s.db"
check "SIGTERM on sim: exit 143" test $? -eq 143
check "SIGTERM on sim: no partial output" absent "$T/s.db"
# export creates its 7 temporaries first, then writes them (about 3 s for this file)
KILL_DELAY_S=0.2 kill_mid_write TERM "$T/ecsv/.*.tmp-*" "$J" export "$T/long.db" --csv "$T/ecsv"
check "SIGTERM on export: exit 143" test $? -eq 143
check "SIGTERM on export: no CSV file" test -z "$(ls -A "$T/ecsv")"
check "no temporaries after the signals" no_temps "$T"
# std::bad_alloc (uncaught: terminate -> SIGABRT), or a refusal of the value: never a partial file
"$J" filter "$T/in.db" -o "$T/ba.db" --set smoother.capacity_samples=100000000000 >/dev/null 2>&1
check "bad_alloc: no partial output" absent "$T/ba.db"
check "bad_alloc: no temporary" no_temps "$T"

# ---- two concurrent writers of one output: both succeed, the file is always complete ----------
bad=0
for round in 1 2 3 4 5 6 7 8 9 10; do
  "$J" filter "$T/in.db" -o "$T/conc.db" --overwrite >/dev/null 2>&1 &
  a=$!
  "$J" filter "$T/in.db" -o "$T/conc.db" --overwrite >/dev/null 2>&1 &
  b=$!
  wait $a || { echo "round $round: writer 1 failed"; bad=$((bad + 1)); }
  wait $b || { echo "round $round: writer 2 failed"; bad=$((bad + 1)); }
  "$J" eval "$T/conc.db" >/dev/null 2>&1 || { echo "round $round: eval failed"; bad=$((bad + 1)); }
  [[ $(qe "$T/conc.db" "SELECT count(*) FROM estimate") -eq 12000 ]] ||
    { echo "round $round: estimates incomplete"; bad=$((bad + 1)); }
done
check "10 rounds of two concurrent writers: all succeed, conc.db complete" test $bad -eq 0
check "no temporaries after the concurrent writers" no_temps "$T"

# ---- the file size limit (ulimit -f; SIGXFSZ ignored by jumptrack itself): exit 5 -------------
"$J" allan "$T/in.db" -o "$T/noise.toml" >/dev/null 2>&1
noise_sum=$(sum "$T/noise.toml")
limited() { (ulimit -f 64 && "$@"); }  # 64 blocks of 512 bytes: 32 KiB
want="file size limit"
expect_exit "ulimit -f: filter" 5 "$want" limited "$J" filter "$T/in.db" -o "$T/u.db"
expect_exit "ulimit -f: filter --overwrite" 5 "$want" \
  limited "$J" filter "$T/in.db" -o "$T/f.db" --overwrite
expect_exit "ulimit -f: sim" 5 "$want" limited "$J" sim static --duration-s 10 -o "$T/u.db"
expect_exit "ulimit -f: import" 5 "$want" limited "$J" import csv "$T/csv/imu.csv" -o "$T/u.db"
expect_exit "ulimit -f: export" 5 "$want" limited "$J" export "$T/in.db" --csv "$T/ucsv"
(ulimit -f 1 && trap '' XFSZ && exec "$J" allan "$T/in.db" -o "$T/noise.toml" --overwrite \
  >"$T/u.out" 2>&1)
check "ulimit -f: allan --overwrite exits 5 (got $?)" test $? -eq 5
check "ulimit -f: allan says why" grep -q "File too large" "$T/u.out"
check "ulimit -f: the existing noise file kept its bytes" test "$(sum "$T/noise.toml")" = "$noise_sum"
limited1() { (ulimit -f 1 && "$@"); }  # 512 bytes: less than a calibration file
expect_exit "ulimit -f: calibrate" 5 "$want" limited1 "$J" calibrate "$T/cube.db" -o "$T/u.toml"
check "ulimit -f: nothing at u.db" absent "$T/u.db"
check "ulimit -f: nothing at u.toml" absent "$T/u.toml"
check "ulimit -f: no CSV" test -z "$(ls -A "$T/ucsv" 2>/dev/null)"
check "ulimit -f: f.db kept its bytes" test "$(sum "$T/f.db")" = "$f_sum"
check "no temporaries after ulimit -f" no_temps "$T"

# ---- a real full file system: a 1 MiB tmpfs (needs root or sudo; skipped otherwise) ------------
SUDO=""
[[ $(id -u) -eq 0 ]] || SUDO="sudo -n"
full="$T/full"
mkdir -p "$full"
if { [[ -z $SUDO ]] || sudo -n true 2>/dev/null; } &&
  $SUDO mount -t tmpfs -o size=1m,mode=1777 tmpfs "$full" 2>/dev/null; then
  trap '$SUDO umount "$full" 2>/dev/null; rm -rf "$T"' EXIT
  "$J" allan "$T/in.db" -o "$full/noise.toml" >/dev/null 2>&1
  full_sum=$(sum "$full/noise.toml")
  dd if=/dev/zero of="$full/fill" bs=4k 2>/dev/null
  want="the disk is full"
  expect_exit "full disk: allan -o" 5 "$want" "$J" allan "$T/in.db" -o "$full/new.toml"
  expect_exit "full disk: allan --overwrite" 5 "$want" \
    "$J" allan "$T/in.db" -o "$full/noise.toml" --overwrite
  expect_exit "full disk: calibrate -o" 5 "$want" "$J" calibrate "$T/cube.db" -o "$full/cal.toml"
  expect_exit "full disk: filter" 5 "$want" "$J" filter "$T/in.db" -o "$full/f.db"
  expect_exit "full disk: export" 5 "$want" "$J" export "$T/in.db" --csv "$full/csv"
  check "full disk: no 0-byte or partial file" test "$(cd "$full" && ls -A | grep -v '^csv$' |
    tr '\n' ' ')" = "fill noise.toml "
  check "full disk: the existing file kept its bytes" test "$(sum "$full/noise.toml")" = "$full_sum"
  check "full disk: no temporaries" no_temps "$full"
  $SUDO umount "$full"
else
  echo "NOTE: the full-tmpfs checks need root or passwordless sudo (mount -t tmpfs): not run"
fi

finish outputs_test
