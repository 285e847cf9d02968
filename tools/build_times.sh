#!/usr/bin/env bash
# Compile time per unit and per folder of a Ninja build, from its .ninja_log (the last build of
# each output: run it after a clean build for the whole picture). docs/building.md#build-time.
#
#   tools/build_times.sh [BUILD_DIR] [N]    BUILD_DIR default build/release; N units (default 15)
set -euo pipefail
build=${1:-build/release}
n=${2:-15}
log=$build/.ninja_log
[[ -f $log ]] || { echo "build_times.sh: $log not found: build $build with Ninja first" >&2; exit 1; }
# .ninja_log v5: start_ms end_ms mtime output hash. A rebuilt output appears again: keep the
# last; an output the build no longer has (a renamed or removed unit) is left out.
ninja -C "$build" -t targets all | sed -n 's/: .*//p' >"$build/.build_times.outputs"
awk 'FNR == NR { live[$0] = 1; next }
  FNR > 1 && ($4 in live) && $4 ~ /\.o$/ { t[$4] = ($2 - $1) / 1000 }
  END {
    for (o in t) {
      total += t[o]; n_units++
      split(o, part, "/"); folder = part[1] "/" part[2]; sum[folder] += t[o]; cnt[folder]++
      printf "unit %8.1f s  %s\n", t[o], o
    }
    for (f in sum) printf "folder %6.1f s  %3d units  %s\n", sum[f], cnt[f], f
    printf "total %7.1f s  %3d units\n", total, n_units
  }' "$build/.build_times.outputs" "$log" >"$build/.build_times.tmp"
if ((n > 0)); then
  echo "== the $n longest units (seconds of one core)"
  # sed, not head: head would close the pipe early, which pipefail reports as a failure
  grep '^unit' "$build/.build_times.tmp" | sort -k2 -rn | sed -n "1,${n}s/^unit //p"
fi
echo "== per folder"
grep '^folder' "$build/.build_times.tmp" | sort -k2 -rn | sed 's/^folder //'
grep '^total' "$build/.build_times.tmp"
rm -f "$build/.build_times.tmp" "$build/.build_times.outputs"
