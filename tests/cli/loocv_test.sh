#!/usr/bin/env bash
# Issue 16: the leave-one-trial-out cross-validation of configs/pyshoe.toml's tuning (the rest
# detector and the filter sigmas; tools/loocv_pyshoe.py, about 2-3 min): the targets that are met are asserted, the others held at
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
  check "21 trials, 48 grid points, 12 for the labels" test "$(get trials) $(get grid) $(get labels_grid)" = "21 48 12"
  check "PyShoe's mean of the 21 is the README's 58 mm" le "$(get pyshoe_mm)" 58.5
  # configs/pyshoe.toml is the in-sample choice or within 0.5 mm of it (today it is the in-sample
  # point, 53.8 mm; docs/accuracy.md#pyshoe-cross-validated)
  check "shipped within 0.5 mm of in-sample" awk -v a="$(get shipped_mm)" -v b="$(get in_sample_mm)" 'BEGIN{exit !(a - b <= 0.5 && b - a <= 0.5)}'
  check "cross-validated better than the detector before issue 16" le "$(get cv_mm)" "$(get before_mm)"
  # Met: in-sample at most 10 % below cross-validated (today 53.8 vs 57.4 mm, 6.3 %).
  check "in-sample >= 0.9 x cross-validated" awk -v a="$(get in_sample_mm)" -v b="$(get cv_mm)" 'BEGIN{exit !(a >= 0.9 * b)}'
  # Met (issue 16: cv <= 58 mm): 57.4 mm with the gyroscope's clip (58.6 before it). The clip
  # (9 rad/s) and its sigma (1.4 rad/s) are read from the recordings' rates, not from the truth
  # (tools/pyshoe_range_study.py; docs/accuracy.md#the-gyroscopes-range).
  check "cross-validated mean <= 58 mm" le "$(get cv_mm)" 58.0
  # Not met (issue 16: no trial > 2x): held at 1 (2018-02-09-11-16-53, 2.79x in-sample).
  check "at most 1 trial above 2x PyShoe (target 0)" le "$(get over_2x)" 1
  check "in-sample mean <= 54.5 mm" le "$(get in_sample_mm)" 54.5
  # The filter alone (issue 16: mean <= 55 mm, >= 15 of 21 at or below PyShoe), all met: shipped
  # configuration (in-sample) 52.3 mm and 15/21; cross-validated over the filter keys 51.2 mm and
  # 16/21 (54.3 mm and 14/21 before the clip).
  check "labels (the filter alone) <= 55 mm" le "$(get labels_mm)" 55.0
  check "labels: >= 15 of 21 at or below PyShoe" le 15 "$(get labels_le)"
  check "labels cross-validated <= 55 mm" le "$(get labels_cv_mm)" 55.0
  check "labels cross-validated: >= 15 of 21 at or below PyShoe" le 15 "$(get labels_cv_le)"
fi
finish loocv_test.sh
