#!/usr/bin/env bash
# Runs every libFuzzer target of fuzz/ for SECONDS each (docs/fuzzing.md).
#
#   scripts/fuzz.sh [SECONDS]        default 60 s per target; `scripts/fuzz.sh 600` is the long run
#
# Configures and builds build/fuzz (clang++-14, -DJT_BUILD_FUZZ=ON: the fuzz targets and the
# libraries they test, nothing else), copies each target's seed corpus (fuzz/corpus/<name>/ and
# fuzz/regressions/<name>/) into build/fuzz/fuzz-run/<name>/corpus (the repository's corpus is
# never written), runs the target with -max_total_time=SECONDS -rss_limit_mb=2048 -timeout=10,
# its dictionary, and prints per target the executions (libFuzzer's final
# stat::number_of_executed_units) and exec/s. Exits 1 when any target found a crash, a leak, a
# timeout or an out-of-memory, after printing the input that reproduces it.
#
# Environment:
#   JT_FUZZ_TARGETS="config reader"  run only these (names as in fuzz/corpus/)
#   JT_FUZZ_KEEP=1                   keep the working corpora of a previous run (they grow)
#   JT_FUZZ_CXX=clang++-14           the compiler (clang)
#   JT_JOBS=N                        build parallelism and targets run at once (default 2)
#   JT_CCACHE=0                      do not use ccache even when it is installed
#   JT_FRESH=1                       delete build/fuzz before configuring
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"
SECONDS_EACH=${1:-60}
[[ $SECONDS_EACH =~ ^[0-9]+$ && $SECONDS_EACH -gt 0 ]] ||
  { echo "fuzz.sh: SECONDS must be a positive integer, got '$SECONDS_EACH' (e.g. scripts/fuzz.sh 600)" >&2; exit 2; }
JOBS=${JT_JOBS:-2}
CXX_FUZZ=${JT_FUZZ_CXX:-clang++-14}
BUILD=build/fuzz
RUN_DIR=$BUILD/fuzz-run
ALL_TARGETS=(import_csv import_pyshoe import_xio import_broad import_imutk config set calibration reader)
read -r -a TARGETS <<< "${JT_FUZZ_TARGETS:-${ALL_TARGETS[*]}}"

command -v "$CXX_FUZZ" >/dev/null ||
  { echo "fuzz.sh: $CXX_FUZZ not found: install clang-14 and libfuzzer-14-dev (scripts/install-deps.sh --host)" >&2; exit 1; }

# The dictionary and the longest input of each target.
dict_of() {
  case $1 in import_*) echo fuzz/dict/csv.dict ;; config) echo fuzz/dict/config.dict ;;
    set) echo fuzz/dict/set.dict ;; calibration) echo fuzz/dict/calibration.dict ;; *) echo "" ;; esac
}
max_len_of() { case $1 in reader) echo 65536 ;; *) echo 8192 ;; esac; }

launcher=()
if [[ ${JT_CCACHE:-1} != 0 ]] && command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$(dirname "$ROOT")}
fi
[[ ${JT_FRESH:-0} != 1 ]] || rm -rf "$BUILD"
echo "[fuzz.sh] build: $BUILD ($CXX_FUZZ, -fsanitize=fuzzer,address,undefined)"
# -g1: line tables for the crash reports, without the variables' debug info (faster to compile)
cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER="$CXX_FUZZ" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g1 -DNDEBUG" \
  "${launcher[@]}" -DJT_BUILD_FUZZ=ON -DJT_BUILD_TESTS=OFF -DJT_BUILD_BENCH=OFF > "$BUILD.configure.log" 2>&1 ||
  { cat "$BUILD.configure.log" >&2; echo "fuzz.sh: cmake configure of $BUILD failed" >&2; exit 1; }
build_targets=()
for t in "${TARGETS[@]}"; do
  [[ -d fuzz/corpus/$t ]] || { echo "fuzz.sh: unknown target '$t' (known: ${ALL_TARGETS[*]})" >&2; exit 2; }
  build_targets+=("fuzz_$t")
done
cmake --build "$BUILD" -j "$JOBS" --target "${build_targets[@]}"

export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
mkdir -p "$RUN_DIR"
# run_target T: one target's run in $RUN_DIR/T; its table row goes to row.txt, and the file
# failed exists when it found something. The targets run JOBS at a time (each is one process).
run_target() {
  local t=$1 work=$RUN_DIR/$1 rc=0 d execs rate n_corpus status=ok
  [[ ${JT_FUZZ_KEEP:-0} == 1 ]] || rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  rm -f "$work/row.txt" "$work/failed"
  cp -n fuzz/corpus/"$t"/* "$work/corpus/"
  if [[ -d fuzz/regressions/$t ]]; then
    find "fuzz/regressions/$t" -type f ! -name README.md -exec cp -n {} "$work/corpus/" \;
  fi
  local args=(-max_total_time="$SECONDS_EACH" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1
        -max_len="$(max_len_of "$t")" -artifact_prefix="$work/artifacts/")
  d=$(dict_of "$t")
  [[ -z $d ]] || args+=(-dict="$d")
  echo "[fuzz.sh] $t: $BUILD/fuzz/fuzz_$t ${args[*]} $work/corpus  (log: $work/fuzz.log)"
  "$BUILD/fuzz/fuzz_$t" "${args[@]}" "$work/corpus" > "$work/fuzz.log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/fuzz.log" | tail -n 1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/fuzz.log" | tail -n 1)
  n_corpus=$(find "$work/corpus" -type f | wc -l)
  if ((rc != 0)); then
    status="FAILED (exit $rc)"
    touch "$work/failed"
    {
      echo "[fuzz.sh] $t FAILED (exit $rc); the end of $work/fuzz.log:"
      grep -E 'ERROR: (libFuzzer|AddressSanitizer|LeakSanitizer|UndefinedBehaviorSanitizer)|runtime error|invariant violated|SUMMARY|Test unit written|deadly signal|timeout|out-of-memory' \
        "$work/fuzz.log" | head -n 20 || true
      for a in "$work"/artifacts/*; do
        [[ -f $a ]] || continue
        echo "[fuzz.sh] $t: reproducing input: $a"
        echo "[fuzz.sh]   rerun: $BUILD/fuzz/fuzz_$t $a   (then save it in fuzz/regressions/$t/)"
      done
    } >&2
  fi
  printf '%-14s %6s s %14s %10s %8s  %s\n' "$t" "$SECONDS_EACH" "${execs:-?}" "${rate:-?}" "$n_corpus" "$status" > "$work/row.txt"
}

running=0
for t in "${TARGETS[@]}"; do
  if ((running >= JOBS)); then wait -n || true; running=$((running - 1)); fi
  run_target "$t" &
  running=$((running + 1))
done
wait
failed=() rows=()
for t in "${TARGETS[@]}"; do
  rows+=("$(cat "$RUN_DIR/$t/row.txt" 2>/dev/null || printf '%-14s  no result (the run did not finish)' "$t")")
  [[ -f $RUN_DIR/$t/row.txt && ! -f $RUN_DIR/$t/failed ]] || failed+=("$t")
done

echo
echo "==================== scripts/fuzz.sh $SECONDS_EACH ===================="
printf '%-14s %8s %14s %10s %8s  %s\n' target time executions exec/s corpus result
for r in "${rows[@]}"; do echo "$r"; done
echo "======================================================================"
if ((${#failed[@]})); then
  echo "fuzz.sh: FAILED: ${failed[*]} (the reproducing inputs are listed above)" >&2
  exit 1
fi
echo "fuzz.sh: ${#TARGETS[@]} targets, no crash, leak, timeout or out-of-memory"
