#!/usr/bin/env bash
# Process-crash reliability of `jumptrack run` (issues 8 and 14): a paced host run (--source
# sim:cube) is killed with SIGKILL at RUNS random moments, 0.05 .. 2.5 s after its recording file
# appeared. Each time the recording must open, pass PRAGMA integrity_check, and hold the samples
# 0..N-1 exactly once each (1 kHz: time stamps consecutive, no gap, no duplicate), and the last
# estimate printed on --stream must be in the file with its sample: the logger streams an
# estimate only after the commit that holds it (docs/run.md#--stream), so what another program
# saw live survives the kill, however loaded the machine (issue 14: the old check "at most 250
# samples behind the stream" was a slack that a loaded machine exceeded: the logger streamed a
# backlog before committing it).
#   run_crash_test.sh JUMPTRACK_BINARY [RUNS] [SEED]
set -uo pipefail
J=$1
RUNS=${2:-20}
RANDOM=${3:-8}  # reproducible kill moments
# qe DB SQL: estimate decoded from whichever store holds it (tools/jt_recording.py)
qe() { /usr/bin/python3 "$(cd "$(dirname "$0")/../.." && pwd)/tools/jt_recording.py" "$@"; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
failures=0
rate_hz=1000
for ((i = 1; i <= RUNS; ++i)); do
  db="$T/crash$i.db"
  kill_ms=$((50 + RANDOM % 2450))  # 0.05 .. 2.5 s after the recording file appeared
  "$J" run --source sim:cube -o "$db" --stream --stream-rate-hz 100 -q > "$T/stream$i.jsonl" 2> "$T/err$i.txt" &
  pid=$!
  # Start-up (simulating the motion) takes a machine-dependent while: time from the file.
  for ((w = 0; w < 6000; ++w)); do [[ -f $db ]] && break; sleep 0.01; done
  sleep "$(printf '%d.%03d' $((kill_ms / 1000)) $((kill_ms % 1000)))"
  kill -KILL "$pid"
  wait "$pid" 2> /dev/null
  if [[ ! -f $db ]]; then echo "FAIL run $i (kill at $kill_ms ms): no recording"; failures=$((failures + 1)); continue; fi
  integrity=$(sqlite3 "$db" 'pragma integrity_check' 2>&1)
  last_streamed=$(tail -n 1 "$T/stream$i.jsonl" | sed -n 's/^{"index":\([0-9]*\),.*/\1/p')
  last_streamed=${last_streamed:--1}
  last_streamed_ns=$(tail -n 1 "$T/stream$i.jsonl" | sed -n 's/^{"index":[0-9]*,"time_ns":\([0-9]*\),.*/\1/p')
  # Killed while the writer was still creating the schema (a loaded machine can take longer than
  # the kill delay to get there): the file holds no table yet. That loses nothing only if no
  # sample had reached the logger, which the stream tells.
  if [[ $(sqlite3 "$db" "select count(*) from sqlite_master where type = 'table' and name = 'imu'" 2>&1) != 1 ]]; then
    if [[ $integrity == ok && $last_streamed == -1 ]]; then
      printf 'run %2d: SIGKILL at %4d ms: before the schema existed, nothing streamed yet, integrity ok\n' "$i" "$kill_ms"
    else
      echo "FAIL run $i (kill at $kill_ms ms): no imu table, integrity '$integrity', last streamed estimate $last_streamed"
      failures=$((failures + 1))
    fi
    rm -f "$db" "$db-wal" "$db-shm"
    continue
  fi
  read -r n distinct tmin tmax < <(sqlite3 -separator ' ' "$db" \
    'select count(*), count(distinct time_ns), coalesce(min(time_ns), 0), coalesce(max(time_ns), -1000000) from imu' 2>&1)
  expected_n=$(( (tmax - tmin) / (1000000000 / rate_hz) + 1 ))
  ok=1
  [[ $integrity == ok ]] || { echo "FAIL run $i: integrity_check: $integrity"; ok=0; }
  [[ $n == "$distinct" ]] || { echo "FAIL run $i: $n imu rows but $distinct distinct time stamps (duplicates)"; ok=0; }
  [[ $tmin == 0 && $n == "$expected_n" ]] || { echo "FAIL run $i: imu rows $n, time stamps $tmin..$tmax ns: a gap"; ok=0; }
  if [[ -n $last_streamed_ns ]]; then
    in_file=$(qe "$db" "select (select count(*) from estimate where time_ns = $last_streamed_ns) + (select count(*) from imu where time_ns = $last_streamed_ns)")
    [[ $in_file == 2 ]] || { echo "FAIL run $i: the last streamed estimate ($last_streamed_ns ns) and its sample are not both in the file ($n samples committed)"; ok=0; }
  fi
  est=$(qe "$db" 'select count(*) = count(distinct time_ns) from estimate')
  [[ $est == 1 ]] || { echo "FAIL run $i: duplicate estimates"; ok=0; }
  printf 'run %2d: SIGKILL at %4d ms: %5d samples committed (last streamed estimate %5d), integrity %s\n' \
    "$i" "$kill_ms" "$n" "$last_streamed" "$integrity"
  (( ok )) || failures=$((failures + 1))
  rm -f "$db" "$db-wal" "$db-shm"
done
echo "$((RUNS - failures)) of $RUNS killed runs passed"
exit $(( failures > 0 ))
