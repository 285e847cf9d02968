# Shared by the CLI test scripts (source it after setting J): a scratch directory $T removed on
# exit, pass / failure counters, and the two checks every script uses.
#   check NAME CONDITION-COMMAND...                passes when the command succeeds
#   expect_error NAME EXPECTED-SUBSTRING COMMAND... passes on a non-zero exit whose output has it
#   expect_exit NAME CODE EXPECTED-SUBSTRING COMMAND... passes on exit CODE (README.md#exit-codes)
#                                                  whose output has the substring
# and, for the tests of the shared recordings (docs/building.md#tests-that-need-the-shared-data):
#   shared_data_dir DEFAULT    $JT_SHARED_DATA_DIR when set, else DEFAULT (the path CMake passes)
#   need_shared_data PATH      true when PATH exists; else counts a skip (finish then exits 77:
#                              ctest "Skipped"), or with JT_REQUIRE_SHARED_DATA=1 exits 1
#   finish NAME                the closing line; exit 1 on a failure, 77 when a part was skipped
# qe DB SQL: sqlite3-like query with estimate / smoothed decoded from whichever store holds them
# (log.estimate_detail: the packed default or the full REAL columns; tools/jt_recording.py)
qe() { /usr/bin/python3 "$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)/tools/jt_recording.py" "$@"; }
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
failures=0
pass=0
check() {
  local name=$1; shift
  if "$@"; then pass=$((pass + 1)); else echo "FAIL: $name"; failures=$((failures + 1)); fi
}
expect_error() {
  local name=$1 want=$2; shift 2
  local out
  out=$("$@" 2>&1); local rc=$?
  if [[ $rc -ne 0 && $out == *"$want"* ]]; then pass=$((pass + 1)); else
    echo "FAIL: $name: exit $rc, output: $out (wanted non-zero and '$want')"; failures=$((failures + 1)); fi
}
expect_exit() {
  local name=$1 code=$2 want=$3; shift 3
  local out
  out=$("$@" 2>&1); local rc=$?
  if [[ $rc -eq $code && $out == *"$want"* ]]; then pass=$((pass + 1)); else
    echo "FAIL: $name: exit $rc, output: $out (wanted exit $code and '$want')"; failures=$((failures + 1)); fi
}
skipped=0
shared_data_dir() { echo "${JT_SHARED_DATA_DIR:-$1}"; }
need_shared_data() {
  [[ -e $1 ]] && return 0
  if [[ ${JT_REQUIRE_SHARED_DATA:-0} == 1 ]]; then
    echo "FAIL: JT_REQUIRE_SHARED_DATA=1 but $1 is absent (the shared data folder)" >&2
    exit 1
  fi
  echo "SKIPPED: $1 is absent (the shared data folder); its checks did not run"
  skipped=$((skipped + 1))
  return 1
}
finish() {
  echo "$1: $pass passed, $failures failed, $skipped skipped for missing shared data"
  [[ $failures -eq 0 ]] || exit 1
  [[ $skipped -eq 0 ]] || exit 77
  exit 0
}
