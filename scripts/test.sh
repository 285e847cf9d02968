#!/usr/bin/env bash
# The full jumptrack check, as CI runs it (.ci/run). See docs/building.md.
#
#   1. host     Release build in build/release, every test       (ctest)
#      lint     scripts/lint.sh build/release: clang-format --dry-run -Werror, clang-tidy
#   2. asan     ASan+UBSan Debug(-O1) build in build/asan         (ctest -LE long; the test
#               programs' own files ASan only: docs/building.md#sanitizer-build)
#   3. aarch64  cross build in build/aarch64, tests under qemu    (ctest -LE 'long|not_emulated')
#   4. armhf    cross build in build/armhf: library and program, no tests (not run)
#   (3 and 4 end with the board package: scripts/build-board.sh + tests/install/deb_check.sh)
#   5. fuzz     scripts/fuzz.sh: build/fuzz (clang, libFuzzer), every fuzz target for
#               JT_FUZZ_SECONDS (default 6) s each, JT_JOBS at a time (docs/fuzzing.md)
#
# Environment flags (all default to running everything):
#   JT_SKIP_DEPS=1     do not call scripts/install-deps.sh
#   JT_SKIP_HOST=1     skip pass 1        JT_SKIP_ASAN=1     skip pass 2
#   JT_SKIP_AARCH64=1  skip pass 3        JT_SKIP_ARMHF=1    skip pass 4
#   JT_SKIP_CROSS=1    skip passes 3 and 4 (and the cross packages)
#   JT_SKIP_LINT=1     skip the lint pass (clang-format and clang-tidy; docs/building.md#lint)
#   JT_SKIP_FUZZ=1     skip pass 5            JT_FUZZ_SECONDS=S  seconds per fuzz target (default 6)
#   JT_JOBS=N          build/ctest parallelism (default 2; host ctest N + 1)
#   JT_FRESH=1         delete each pass's build directory before configuring
#   JT_CTEST_TIMEOUT=S per-test timeout in seconds for tests without their own (default 900)
#   JT_CMAKE_ARGS="…"  extra arguments for every cmake configure
#   JT_CCACHE=0        do not use ccache even when it is installed
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"

JOBS=${JT_JOBS:-2}
CTEST_TIMEOUT=${JT_CTEST_TIMEOUT:-900}
flag() { [[ ${!1:-0} == 1 ]]; }

SUMMARY=()          # one table line per pass
CTEST_LINES=()      # the ctest closing lines of every pass that ran tests
TOTAL_PASSED=0 TOTAL_FAILED=0 RAN_CTEST=0
CURRENT_PASS=""
CURRENT_LOG=""
CURRENT_START=0
RUN_START=$SECONDS

fmt_time() { printf '%dm%02ds' $(($1 / 60)) $(($1 % 60)); }

# record_result STATUS [NOTE]: one table line for the current pass, plus its
# ctest closing lines ("N% tests passed, F tests failed out of T", "Total Test time").
record_result() {
  local status=$1 note=${2:-} closing="" n_failed n_total
  if [[ -n $CURRENT_LOG && -f $CURRENT_LOG ]]; then
    closing=$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$CURRENT_LOG" | tail -n 1 || true)
    if [[ -n $closing ]]; then
      RAN_CTEST=1
      n_failed=$(sed -E 's/.* ([0-9]+) tests? failed out of ([0-9]+).*/\1/' <<< "$closing")
      n_total=$(sed -E 's/.* failed out of ([0-9]+).*/\1/' <<< "$closing")
      TOTAL_FAILED=$((TOTAL_FAILED + n_failed))
      TOTAL_PASSED=$((TOTAL_PASSED + n_total - n_failed))
      note="ctest: $n_total tests, $n_failed failed${note:+; $note}"
      CTEST_LINES+=("---- ctest closing lines of pass '$CURRENT_PASS' ($CURRENT_LOG):")
      CTEST_LINES+=("$closing")
      CTEST_LINES+=("$(grep -E '^Total Test time' "$CURRENT_LOG" | tail -n 1 || true)")
    fi
  fi
  local line
  line=$(printf '%-8s %-7s %8s  %s' "$CURRENT_PASS" "$status" "$(fmt_time $((SECONDS - CURRENT_START)))" "$note")
  SUMMARY+=("$line")
  echo "---------------- pass: $line"
  CURRENT_PASS=""
  CURRENT_LOG=""
}

print_summary() {
  local rc=$?
  trap - EXIT
  local failed_pass=$CURRENT_PASS
  if [[ -n $CURRENT_PASS ]]; then
    record_result FAILED "exit code $rc; see the output above"
  fi
  echo
  echo "==================== jumptrack test summary ===================="
  local line
  for line in "${SUMMARY[@]}"; do echo "$line"; done
  printf '%-8s %-7s %8s\n' total "$( ((rc == 0)) && echo passed || echo FAILED)" "$(fmt_time $((SECONDS - RUN_START)))"
  echo "================================================================"
  for line in "${CTEST_LINES[@]}"; do echo "$line"; done
  if ((RAN_CTEST)); then
    echo "================================================================"
    echo "tests: $TOTAL_PASSED passed, $TOTAL_FAILED failed"
  fi
  if ((rc != 0)); then
    local where=""
    [[ -z $failed_pass ]] || where=" in pass $failed_pass"
    echo "scripts/test.sh FAILED$where (exit code $rc)"
  fi
  exit "$rc"
}
trap print_summary EXIT

begin_pass() {
  CURRENT_PASS=$1
  CURRENT_LOG=""
  CURRENT_START=$SECONDS
  echo
  echo "################ pass: $1 — $2 ################"
}

# end_pass [NOTE]: the current pass succeeded.
end_pass() { record_result passed "${1:-}"; }

skipped() { SUMMARY+=("$(printf '%-8s %-7s %8s  %s' "$1" skipped - "$2")"); }

# configure DIR ARGS...: (re)configure a Ninja build dir (scripts/lib/cross.sh: the same
# function and cross arguments as scripts/build-board.sh, so its package step reuses the tree).
# shellcheck source=lib/cross.sh
source "$ROOT/scripts/lib/cross.sh"
configure() { jt_configure "$@"; }

build() { cmake --build "$1" -j "$JOBS"; }

# run_ctest DIR LOG JOBS [ctest arguments...]: parallel ctest; a build with no tests is an error.
run_ctest() {
  local dir=$1 log=$2 jobs=$3; shift 3
  CURRENT_LOG=$log
  rm -f "$log"
  ctest --test-dir "$dir" --output-on-failure -j "$jobs" --no-tests=error \
    --timeout "$CTEST_TIMEOUT" "$@" 2>&1 | tee "$log"
}

# package_check ARCH DIR: the .deb of the tree just built (scripts/build-board.sh: cpack only,
# the configure is a no-op), then its control fields and contents (tests/install/deb_check.sh).
PACKAGE_NOTE=""
package_check() {
  local arch=$1 dir=$2 deb
  echo "[test.sh] package: scripts/build-board.sh $arch $dir"
  JT_FRESH=0 scripts/build-board.sh "$arch" "$dir"
  deb=$(cat "$dir/package-file.txt")
  tests/install/deb_check.sh "$deb" "$arch"
  PACKAGE_NOTE="deb: $(basename "$deb") checked"
}

# ---------------------------------------------------------------- packages
if ! flag JT_SKIP_DEPS; then
  begin_pass deps "Debian packages (scripts/install-deps.sh)"
  if flag JT_SKIP_CROSS || { flag JT_SKIP_AARCH64 && flag JT_SKIP_ARMHF; }; then
    scripts/install-deps.sh --host
  else
    scripts/install-deps.sh --host --cross
  fi
  end_pass "all packages installed"
fi

for tool in cmake ninja ctest; do
  command -v "$tool" >/dev/null || { echo "[test.sh] $tool not found (run scripts/install-deps.sh)" >&2; exit 1; }
done

# ---------------------------------------------------------------- 1. host
if flag JT_SKIP_HOST; then skipped host JT_SKIP_HOST=1; else
  begin_pass host "Release build in build/release, all tests"
  configure build/release -DCMAKE_BUILD_TYPE=Release
  build build/release
  # One job more than the cores: the paced and signalled `run` tests (run_signals, run_crash,
  # run: 80 s of waiting on real time, 10 s of CPU) then wait beside two that compute.
  run_ctest build/release build/release/ctest.log $((JOBS + 1))
  end_pass
fi

# ---------------------------------------------------------------- lint
# After the host pass: clang-tidy reads build/release/compile_commands.json (configured here
# when the host pass was skipped). Unformatted files or a clang-tidy finding fail the run.
if flag JT_SKIP_LINT; then skipped lint JT_SKIP_LINT=1; else
  begin_pass lint "scripts/lint.sh build/release: clang-format --dry-run -Werror, clang-tidy"
  [[ -f build/release/compile_commands.json ]] || configure build/release -DCMAKE_BUILD_TYPE=Release
  JT_JOBS=$JOBS scripts/lint.sh build/release
  end_pass
fi

# ---------------------------------------------------------------- 2. asan
if flag JT_SKIP_ASAN; then skipped asan JT_SKIP_ASAN=1; else
  begin_pass asan "AddressSanitizer + UndefinedBehaviorSanitizer in build/asan, ctest -LE long"
  # Debug keeps assert() and eigen_assert() on; -O1 keeps Eigen-heavy tests fast; -g1 (line
  # tables: the reports' file:line, no variables) compiles the Eigen-heavy files in 0.62x the
  # time of -g (test_jacobians.cpp 29 s against 47 s; issue 18, CI time).
  configure build/asan -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g1" \
    -DJT_SANITIZE=ON -DJT_BUILD_BENCH=OFF
  build build/asan
  ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1} \
  UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1} \
    run_ctest build/asan build/asan/ctest.log "$JOBS" -LE long
  end_pass
fi

# ---------------------------------------------------------------- 3. aarch64
if flag JT_SKIP_CROSS || flag JT_SKIP_AARCH64; then skipped aarch64 "JT_SKIP_CROSS/JT_SKIP_AARCH64"; else
  begin_pass aarch64 "cross build in build/aarch64, ctest -LE 'long|not_emulated' under qemu-aarch64"
  if ! command -v aarch64-linux-gnu-g++ >/dev/null || ! command -v qemu-aarch64 >/dev/null; then
    echo "[test.sh] aarch64-linux-gnu-g++ or qemu-aarch64 missing (scripts/install-deps.sh --cross)" >&2; exit 1
  fi
  jt_cross_setup aarch64
  configure build/aarch64 "${JT_CROSS_ARGS[@]}"
  build build/aarch64
  # not_emulated: double-precision host code 35-40x slower under qemu, checked by the passes above
  run_ctest build/aarch64 build/aarch64/ctest.log "$JOBS" -LE 'long|not_emulated'
  # The board program itself under qemu (issue 8): its three threads, the emulated chip and
  # the real driver, SQLite; every simulated sample recorded, filtered and the file sound.
  run_db="build/aarch64/run_under_qemu.db"
  rm -f "$run_db" "$run_db-wal" "$run_db-shm"
  qemu-aarch64 -L /usr/aarch64-linux-gnu -E LD_LIBRARY_PATH=/usr/aarch64-linux-gnu/lib \
    build/aarch64/firmware/jumptrack run --source sim:cube --as-fast-as-possible \
    --config configs/sim.toml -o "$run_db" --quiet
  run_check=$(sqlite3 "$run_db" "select (select count(*) from imu) = 34904 and (select count(*) from estimate) + (select coalesce(sum(samples), 0) from estimate_packed) = 34904
    and (select count(*) from truth) = 34904 from meta limit 1; pragma integrity_check;" | tr '\n' ' ')
  if [[ $run_check != "1 ok " ]]; then
    echo "[test.sh] jumptrack run under qemu-aarch64: expected 34904 imu/estimate/truth rows and integrity ok, got '$run_check'" >&2
    exit 1
  fi
  echo "[test.sh] jumptrack run --source sim:cube under qemu-aarch64: 34904 samples, integrity ok"
  package_check aarch64 build/aarch64
  end_pass "$PACKAGE_NOTE"
fi

# ---------------------------------------------------------------- 4. armhf
if flag JT_SKIP_CROSS || flag JT_SKIP_ARMHF; then skipped armhf "JT_SKIP_CROSS/JT_SKIP_ARMHF"; else
  begin_pass armhf "cross build in build/armhf (built, not run)"
  command -v arm-linux-gnueabihf-g++ >/dev/null ||
    { echo "[test.sh] arm-linux-gnueabihf-g++ missing (scripts/install-deps.sh --cross)" >&2; exit 1; }
  jt_cross_setup armhf
  # The library, the program and its package; the test binaries are not built (they would not
  # run here, and compiling them was most of this pass: issue 18, CI time).
  configure build/armhf "${JT_CROSS_ARGS[@]}" -DJT_BUILD_TESTS=OFF
  build build/armhf
  package_check armhf build/armhf
  end_pass "built only (not run, as intended); $PACKAGE_NOTE"
fi

# ---------------------------------------------------------------- 5. fuzz
# Keeps the fuzz targets building and passing: a crash, leak, timeout or OOM fails the run
# and names the reproducing input (docs/fuzzing.md). The long run is `scripts/fuzz.sh 600`.
if flag JT_SKIP_FUZZ; then skipped fuzz JT_SKIP_FUZZ=1; else
  begin_pass fuzz "scripts/fuzz.sh ${JT_FUZZ_SECONDS:-6}: libFuzzer targets in build/fuzz"
  JT_JOBS=$JOBS scripts/fuzz.sh "${JT_FUZZ_SECONDS:-6}"
  end_pass "${JT_FUZZ_SECONDS:-6} s per target"
fi
