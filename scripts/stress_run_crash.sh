#!/usr/bin/env bash
# The SIGKILL test of `jumptrack run` (tests/cli/run_crash_test.sh) RUNS times on a loaded machine:
# two busy loops and a writer that fsyncs 256 MB over and over keep the CPU and the disk busy, as
# a parallel ctest of a Release build does (issue 14: the test once failed there).
#   scripts/stress_run_crash.sh [RUNS=200] [BUILD=build/release]
set -euo pipefail
cd "$(dirname "$0")/.."
RUNS=${1:-200}
BUILD=${2:-build/release}
J=$BUILD/firmware/jumptrack
[[ -x $J ]] || { echo "stress_run_crash.sh: $J not built (cmake --build $BUILD)" >&2; exit 2; }
scratch=$(mktemp -d)
load_pids=()
stop_load() { kill "${load_pids[@]}" 2> /dev/null || true; rm -rf "$scratch"; }
trap stop_load EXIT
for _ in 1 2; do (while :; do :; done) & load_pids+=($!); done
(while :; do dd if=/dev/zero of="$scratch/load" bs=1M count=256 conv=fsync status=none; done) & load_pids+=($!)
echo "load: 2 busy loops + an fsync writer; $(nproc) cores; load average $(cut -d' ' -f1-3 /proc/loadavg)"
start=$(date +%s)
rc=0
tests/cli/run_crash_test.sh "$J" "$RUNS" "${SEED:-14}" | tee "$scratch/log" | grep -v '^run .*integrity ok$' || rc=$?
echo "load average at the end $(cut -d' ' -f1-3 /proc/loadavg); $(( $(date +%s) - start )) s"
exit "$rc"
