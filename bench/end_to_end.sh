#!/usr/bin/env bash
# End-to-end throughput on the host (issue 8, docs/performance.md): `jumptrack filter` (with the
# smoother, SQLite included) on a 1-hour 1 kHz recording, and `jumptrack run --source sim:cube
# --as-fast-as-possible` over the same hour through the emulated chip, with the real-time
# thread's per-sample time (median, 99.9th percentile) from its summary line.
#
#   bench/end_to_end.sh [BUILD_DIR] [DURATION_S]     (default build/release, 3600)
#
# Prints one markdown table. Timings on a loaded machine are noisy: compare within one run.
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-$repo/build/release}"
duration="${2:-3600}"
jt="$build/firmware/jumptrack"
[[ -x "$jt" ]] || { echo "end_to_end.sh: $jt not found: build it first (cmake --build $build -j2 --target jumptrack)" >&2; exit 1; }
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT

# seconds of wall time of a command (its output to $out/last.txt)
timed() {
  local t0 t1
  t0=$(date +%s.%N)
  "$@" > "$out/last.txt" 2>&1 || { cat "$out/last.txt" >&2; exit 1; }
  t1=$(date +%s.%N)
  echo "$t1 - $t0" | bc -l
}

cfg="$repo/configs/sim.toml"
t_sim=$(timed "$jt" sim cube --config "$cfg" --duration-s "$duration" -o "$out/hour.db")
t_filter=$(timed "$jt" filter "$out/hour.db" --config "$cfg" --calibration-from-truth -o "$out/hour.f.db" -q)
t_run=$(timed "$jt" run --source sim:cube --config "$cfg" --duration-s "$duration" --as-fast-as-possible -o "$out/hour.r.db")
latency=$(grep -o 'per-sample time median [0-9.]* us, 99.9 % [0-9.]* us, max [0-9.]* us' "$out/last.txt" || echo "n/a")
samples=$(sqlite3 "$out/hour.db" 'select count(*) from imu')
# what filter wrote (log.estimate_detail default), without the truth it copied, against its imu
mb() { sqlite3 "$1" "select round(sum(pgsize) / 1e6, 1) from dbstat where $2"; }
size_out=$(mb "$out/hour.f.db" "name not like 'truth%'")
size_imu=$(mb "$out/hour.f.db" "name = 'imu'")
# Paced like the board (the chip's data-ready in real time), 60 s: the per-sample time there.
"$jt" run --source sim:cube --config "$cfg" --duration-s 60 -o "$out/paced.db" > "$out/paced.txt" 2>&1
paced=$(grep -o 'per-sample time median [0-9.]* us, 99.9 % [0-9.]* us, max [0-9.]* us' "$out/paced.txt" || echo "n/a")

ratio() { echo "scale=1; $duration / $1" | bc -l; }
echo "| step | samples | wall time (s) | × real time |"
echo "|---|---|---|---|"
printf '| `sim cube --duration-s %s` | %s | %.1f | %s |\n' "$duration" "$samples" "$t_sim" "$(ratio "$t_sim")"
printf '| `filter` (smoother on, SQLite in and out) | %s | %.1f | %s |\n' "$samples" "$t_filter" "$(ratio "$t_filter")"
printf '| `run --source sim:cube --as-fast-as-possible` (emulated chip, 3 threads, SQLite) | %s | %.1f | %s |\n' \
  "$samples" "$t_run" "$(ratio "$t_run")"
echo
echo "filter output without truth: $size_out MB, table imu: $size_imu MB ($(echo "scale=2; $size_out / $size_imu" | bc -l)x)"
echo "run as fast as possible, real-time thread: $latency"
echo "run paced in real time (60 s), real-time thread: $paced"
