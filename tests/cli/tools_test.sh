#!/usr/bin/env bash
# The analysis tools of docs/accuracy.md on a simulated recording (its truth.at_rest plays the
# labels): tools/splice_rest.py, whose output replayed with `filter --rest-from-truth` must give
# exactly the estimates of the detector's own run where it takes our decisions everywhere, and
# the labels' run where it takes the labels everywhere; and its errors.
#   tools_test.sh JUMPTRACK_BINARY REPO_DIR
set -uo pipefail
J=$1
R=$2
source "$(dirname "$0")/lib.sh"
splice="$R/tools/splice_rest.py"
PY=/usr/bin/python3
# est DB > FILE: the estimates that must match, one line per sample
est() { qe "$1" "select time_ns, pos_x_m, pos_y_m, pos_z_m, q_w, zero_velocity from estimate order by time_ns"; }
same() { [[ -s "$1" ]] && cmp -s "$1" "$2"; }  # identical and not empty

"$J" sim jump -o "$T/j.db" > /dev/null
"$J" filter "$T/j.db" -o "$T/ours.db" -q --no-smoother
"$J" filter "$T/j.db" -o "$T/labels.db" -q --no-smoother --rest-from-truth
est "$T/ours.db" > "$T/ours.txt"
est "$T/labels.db" > "$T/labels.txt"
check "the detector and the truth differ somewhere (else the test cannot tell them apart)" \
  bash -c "[[ -s '$T/ours.txt' ]] && ! cmp -s '$T/ours.txt' '$T/labels.txt'"

"$splice" "$T/j.db" "$T/ours.db" --from 0 --to 1e9 --keep-ours-inside -o "$T/mix_ours.db" > "$T/msg.txt"
check "splice names the window and counts the changed samples" grep -q "ours inside \[0, 1e+09) s, labels outside; [1-9][0-9]* of" "$T/msg.txt"
"$J" filter "$T/mix_ours.db" -o "$T/mix_ours.f.db" -q --no-smoother --rest-from-truth
est "$T/mix_ours.f.db" > "$T/mix_ours.txt"
check "our decisions replayed through --rest-from-truth give the detector's run exactly" same "$T/ours.txt" "$T/mix_ours.txt"

"$splice" "$T/j.db" "$T/ours.db" --from 0 --to 1e9 -o "$T/mix_labels.db" > /dev/null
"$J" filter "$T/mix_labels.db" -o "$T/mix_labels.f.db" -q --no-smoother --rest-from-truth
est "$T/mix_labels.f.db" > "$T/mix_labels.txt"
check "the labels everywhere give the labels' run exactly" same "$T/labels.txt" "$T/mix_labels.txt"

"$splice" "$T/j.db" "$T/ours.db" --from 3 --to 6 --keep-ours-inside -o "$T/mix_win.db" > /dev/null
check "a window takes ours inside and the truth outside" env R="$R" /usr/bin/python3 - "$T/mix_win.db" "$T/ours.db" "$T/j.db" <<'PY'
import os, sqlite3, sys
sys.path.insert(0, os.path.join(os.environ["R"], "tools"))
from jt_recording import open_decoded
mix = sqlite3.connect(sys.argv[1]).execute("select time_ns, at_rest from truth order by time_ns").fetchall()
ours = open_decoded(sys.argv[2]).execute("select zero_velocity from estimate order by time_ns").fetchall()
lab = sqlite3.connect(sys.argv[3]).execute("select at_rest from truth order by time_ns").fetchall()
t0 = mix[0][0]
for (t, m), (o,), (l,) in zip(mix, ours, lab):
    inside = 3.0 <= (t - t0) * 1e-9 < 6.0
    assert m == (o if inside else l), (t, m, o, l)
PY

expect_error "splice: --to before --from" "must be after --from" "$splice" "$T/j.db" "$T/ours.db" --from 5 --to 1 -o "$T/e.db"
expect_error "splice: an output of another recording" "its own filter output" \
  bash -c "'$J' sim cube -o '$T/c.db' > /dev/null && '$splice' '$T/c.db' '$T/ours.db' --from 0 --to 1 -o '$T/e.db'"
expect_error "splice: a recording without estimates" "no estimates" "$splice" "$T/j.db" "$T/j.db" --from 0 --to 1 -o "$T/e.db"

# tools/jump_errors_around_takeoff.py: the smoothed estimate against the truth around each
# take-off; small errors on a calibrated sacrum CMJ at 1 kHz (independent: the simulator's truth)
jerr="$R/tools/jump_errors_around_takeoff.py"
"$J" filter "$T/j.db" -o "$T/full.db" -q --calibration-from-truth --config "$R/configs/body-worn.toml" \
  --set 'log.estimate_detail="full"'
"$jerr" "$T/full.db" > "$T/jerr.txt"
check "jump errors: one block per true jump" test "$(grep -c '^true jump' "$T/jerr.txt")" = \
  "$(qe "$T/j.db" 'select count(*) from truth_jump')"
check "jump errors: the first row is the tables' own difference; errors plausible" "$PY" -c "
import sqlite3, sys
rows = [l.split() for l in open(sys.argv[1]) if l.startswith('  ')]
assert len(rows) > 20, len(rows)
db = sqlite3.connect(sys.argv[2])
to = db.execute('select time_ns from truth_jump order by time_ns').fetchone()[0]
dv = db.execute('select s.vel_z_mps - t.vel_z_mps from truth t join smoothed s using (time_ns) '
                'where t.time_ns >= ? order by t.time_ns limit 1', (to - 400000000,)).fetchone()[0]
assert abs(float(rows[0][2]) - dv) < 1e-4, (rows[0], dv)
assert all(float(a) < 5.0 and abs(float(v)) < 0.05 for _, a, v in rows), max(rows, key=lambda r: abs(float(r[2])))
" "$T/jerr.txt" "$T/full.db"
expect_error "jump errors: packed estimates are named" "estimate_detail" "$jerr" "$T/ours.db"

echo "$pass passed, $failures failed"
[[ $failures -eq 0 ]]
