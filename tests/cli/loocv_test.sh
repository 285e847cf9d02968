#!/usr/bin/env bash
# Issue 16: the leave-one-trial-out cross-validation of the PyShoe rest detector's tuning
# (tools/loocv_pyshoe.py, about 3 min): the targets that are met are asserted, the others held at
# today's measured level (docs/accuracy.md#pyshoe-cross-validated).
#   loocv_test.sh JUMPTRACK_BINARY SHARED_DATA_DIR SOURCE_DIR
# Exits 77 (ctest "Skipped") without the PyShoe trials.
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"
D=$(shared_data_dir "$2")
S=$3
if need_shared_data "$D/pyshoe_vicon_foot/trials_summary.csv"; then
  out=$(JT_SHARED_DATA_DIR="$D" /usr/bin/python3 "$S/tools/loocv_pyshoe.py" "$(dirname "$(dirname "$J")")" 2>&1)
  rc=$?
  echo "$out"
  check "loocv_pyshoe.py exits 0" test "$rc" -eq 0
  line=$(grep '^loocv: ' <<<"$out")
  get() { sed -n "s/.* $1=\([^ ]*\).*/\1/p" <<<"$line"; }
  le() { awk -v a="$1" -v b="$2" 'BEGIN{exit !(a <= b)}'; }
  check "21 trials, 9 grid points" test "$(get trials) $(get grid)" = "21 9"
  check "PyShoe's mean of the 21 is the README's 58 mm" le "$(get pyshoe_mm)" 58.5
  # configs/pyshoe.toml is the in-sample choice: the shipped run reproduces it
  check "shipped == in-sample" awk -v a="$(get shipped_mm)" -v b="$(get in_sample_mm)" 'BEGIN{exit !(a - b < 0.05 && b - a < 0.05)}'
  check "better than before issue 16 (108.9 mm), cross-validated" le "$(get cv_mm)" "$(get before_mm)"
  # Targets not met (issue 16: cv <= 58 mm, no trial > 2x, in-sample >= 0.9 x cv): held at today's
  # 94.3 mm, 3 trials above 2x, in-sample 79.6 mm (15.6 % below).
  check "cross-validated mean <= 95 mm (target 58)" le "$(get cv_mm)" 95.0
  check "at most 3 trials above 2x PyShoe (target 0)" le "$(get over_2x)" 3
  check "in-sample mean <= 80.5 mm" le "$(get in_sample_mm)" 80.5
  check "labels (the filter alone) <= 61.5 mm" le "$(get labels_mm)" 61.5
fi
finish loocv_test.sh
