# Shared by the CLI test scripts (source it after setting J): a scratch directory $T removed on
# exit, pass / failure counters, and the two checks every script uses.
#   check NAME CONDITION-COMMAND...                passes when the command succeeds
#   expect_error NAME EXPECTED-SUBSTRING COMMAND... passes on a non-zero exit whose output has it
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
