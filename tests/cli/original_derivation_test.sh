#!/usr/bin/env bash
# `jumptrack filter --original-derivation` (docs/seed-vs-calibrated.md): recorded in meta, its
# sensor errors end far from the simulator's truth while --calibrate meets issue 5's targets, and
# the calibration options are refused with it.
#   original_derivation_test.sh JUMPTRACK_BINARY
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"
worst() {  # worst EVAL_JSON PREFIX: largest |error| of the sensor errors starting with PREFIX
  /usr/bin/python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(max(abs(v['error']) for k,v in d['sensor_errors'].items() if k.startswith(sys.argv[2])))" "$1" "$2"
}

"$J" sim cube --seed 1 -o "$T/cube.db" > /dev/null
"$J" filter "$T/cube.db" -o "$T/seed.db" --original-derivation -q 2> /dev/null
check "meta filter_model = original_derivation" \
  test "$(sqlite3 "$T/seed.db" "select value from meta where key='filter_model'")" = original_derivation
check "meta filter_calibration = none" \
  test "$(sqlite3 "$T/seed.db" "select value from meta where key='filter_calibration'")" = none
"$J" filter "$T/cube.db" -o "$T/self.db" --calibrate -q
check "meta filter_model = corrected without the option" \
  test "$(sqlite3 "$T/self.db" "select value from meta where key='filter_model'")" = corrected
"$J" eval "$T/seed.db" --json > "$T/seed.json"
"$J" eval "$T/self.db" --json > "$T/self.json"
s_seed=$(worst "$T/seed.json" scale_accel); b_seed=$(worst "$T/seed.json" bias_accel)
s_self=$(worst "$T/self.json" scale_accel); b_self=$(worst "$T/self.json" bias_accel)
echo "worst scale / accel bias error: original derivation $s_seed / $b_seed, calibrated $s_self / $b_self"
check "original derivation ends with wrong sensitivities or biases" \
  /usr/bin/python3 -c "import sys; sys.exit(0 if $s_seed > 0.02 or $b_seed > 0.1 else 1)"
check "calibrated run within the targets" \
  /usr/bin/python3 -c "import sys; sys.exit(0 if $s_self <= 0.002 and $b_self <= 0.01 else 1)"

for opt in "--calibrate" "--calibration-from-truth" "--calibration $T/none.toml"; do
  # shellcheck disable=SC2086
  expect_error "--original-derivation with $opt" "cannot be combined with" \
    "$J" filter "$T/cube.db" -o "$T/x.db" --original-derivation $opt
done
check "no output written when refused" test ! -e "$T/x.db"

echo "original_derivation_test: $pass passed, $failures failed"
exit $((failures > 0))
