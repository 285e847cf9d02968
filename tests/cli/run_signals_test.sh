#!/usr/bin/env bash
# `jumptrack run` against the signals and the full disk of issue 14 (docs/reliability.md):
#   - SIGHUP (an SSH session dropping) stops cleanly like SIGINT: exit 0, final meta, truth;
#   - `run --stream | head -n 3`: the closed stream stops the stream, not the recording;
#   - not enough memory (ulimit -v) for the configured buffers: exit 2 naming the keys;
#   - a real full file system (an 8 MB tmpfs, when this user may mount one) as fast as possible
#     keeps as many samples as a paced run on the same disk, exit 5, a valid file; else the same
#     with a file-size limit (`ulimit -f`), which needs no privilege.
#   run_signals_test.sh JUMPTRACK_BINARY SOURCE_DIR
set -uo pipefail
J=$1
S=$2
source "$(dirname "$0")/lib.sh"
q() { sqlite3 "$1" "$2" 2>&1; }
meta() { q "$1" "select value from meta where key = '$2'"; }
consecutive() {  # every sample once, 1 ms apart, from 0
  test "$(q "$1" 'select count(*) = count(distinct time_ns) and min(time_ns) = 0 and (max(time_ns) - min(time_ns)) / 1000000 + 1 = count(*) from imu')" = 1
}

# --- SIGHUP: like SIGINT ------------------------------------------------------------------
"$J" run --source sim:cube -o "$T/hup.db" -q & pid=$!
for ((w = 0; w < 3000; ++w)); do [[ -f $T/hup.db ]] && break; sleep 0.01; done
sleep 1.5; kill -HUP $pid; wait $pid; rc=$?
check "SIGHUP: exit 0 (was 129)" test $rc = 0
check "SIGHUP: integrity ok" test "$(q "$T/hup.db" 'pragma integrity_check')" = ok
check "SIGHUP: every sample, consecutive" consecutive "$T/hup.db"
check "SIGHUP: one estimate per sample" test "$(qe "$T/hup.db" 'select (select count(*) from estimate) = (select count(*) from imu)')" = 1
check "SIGHUP: final meta written" test -n "$(meta "$T/hup.db" run_latency_median_us)"
check "SIGHUP: truth appended (sim)" test "$(q "$T/hup.db" 'select (select count(*) from truth) = (select count(*) from imu)')" = 1

# --- --stream | head -n 3: the stream stops, the recording goes on -----------------------------
"$J" run --source sim:cube -o "$T/pipe.db" --duration-s 3 --stream --stream-rate-hz 100 2> "$T/pipe.err" | head -n 3 > "$T/pipe.head"
rc=${PIPESTATUS[0]}
check "stream | head: run exits 0 (was 141, SIGPIPE)" test "$rc" = 0
check "stream | head: head got 3 JSON lines" test "$(grep -c '^{"index":' "$T/pipe.head")" = 3
check "stream | head: all 3 s recorded" test "$(q "$T/pipe.db" 'select count(*) from imu')" = 3000
check "stream | head: one estimate per sample" test "$(qe "$T/pipe.db" 'select count(*) from estimate')" = 3000
check "stream | head: final meta" test -n "$(meta "$T/pipe.db" run_latency_median_us)"
check "stream | head: event stream_closed" test "$(q "$T/pipe.db" "select count(*) from event where kind = 'stream_closed'")" = 1
check "stream | head: said so on stderr" grep -q "streaming stopped, recording goes on" "$T/pipe.err"
check "stream | head: streamed estimates are in the file" \
  test "$(qe "$T/pipe.db" "select count(*) from estimate where time_ns = $(tail -n 1 "$T/pipe.head" | sed -n 's/.*"time_ns":\([0-9]*\),.*/\1/p')")" = 1

# --- full disk: as fast as possible keeps what a paced run keeps --------------------------------
full_disk_run() {  # DIR NAME ARGS...: run into DIR/NAME.db until the disk is full
  local dir=$1 name=$2; shift 2
  "$J" run --source sim:cube -o "$dir/$name.db" -q --duration-s 120 --set log.min_free_mb=0 "$@" > "$T/$name.out" 2>&1
  echo $? > "$T/$name.rc"
}
check_full() {  # DIR NAME: exit 5, a valid file, the disk-full message
  local db=$1/$2.db
  check "$2: exit 5 (write failed)" test "$(cat "$T/$2.rc")" = 5
  check "$2: says the disk is full" grep -q "disk is full\|file size limit\|too large" "$T/$2.out"
  check "$2: integrity ok" test "$(q "$db" 'pragma integrity_check')" = ok
  check "$2: samples consecutive from 0" consecutive "$db"
}
mounted=0
if mkdir -p "$T/small" && mount -t tmpfs -o size=8m tmpfs "$T/small" 2> /dev/null; then
  mounted=1
  trap 'umount "$T/small" 2> /dev/null; rm -rf "$T"' EXIT
  full_disk_run "$T/small" paced
  paced=$(q "$T/small/paced.db" 'select count(*) from imu')
  check_full "$T/small" paced
  rm -f "$T/small"/paced.db*
  full_disk_run "$T/small" fast --as-fast-as-possible
  fast=$(q "$T/small/fast.db" 'select count(*) from imu')
  check_full "$T/small" fast
  echo "8 MB tmpfs: paced kept $paced samples, as fast as possible $fast (was 0 before issue 14)"
  check "full tmpfs: fast keeps at least the paced run's samples less one commit (256)" test $((fast + 256)) -ge "$paced"
  check "full tmpfs: something was kept" test "$fast" -gt 1000
else
  echo "NOTE: cannot mount a tmpfs here (not root / no CAP_SYS_ADMIN): the full disk is a file-size limit"
fi
# A file-size limit (RLIMIT_FSIZE, SIGXFSZ ignored by run): writes past it fail like a full disk.
(ulimit -f 4096; full_disk_run "$T" limited --as-fast-as-possible)
limited=$(q "$T/limited.db" 'select count(*) from imu')
check "ulimit -f 4096 (4 MB): exit 5" test "$(cat "$T/limited.rc")" = 5
check "ulimit -f: integrity ok" test "$(q "$T/limited.db" 'pragma integrity_check')" = ok
check "ulimit -f: samples consecutive from 0" consecutive "$T/limited.db"
check "ulimit -f: kept more than 2000 samples" test "$limited" -gt 2000
echo "ulimit -f 4096: as fast as possible kept $limited samples; $(tail -n 1 "$T/limited.out")"

# --- not enough memory for the configured buffers: a message naming the keys, exit 2, no file ---
out=$( (ulimit -v 150000; "$J" run --source sim:static -o "$T/mem.db" --duration-s 1 --as-fast-as-possible \
  --set smoother.capacity_samples=120000 -q) 2>&1); rc=$?
check "out of memory: exit 2 (was std::bad_alloc, exit 134)" test $rc = 2
check "out of memory: names smoother.capacity_samples" grep -q "lower smoother.capacity_samples (120000)" <<< "$out"
check "out of memory: no recording created" test ! -e "$T/mem.db"

finish run_signals_test
