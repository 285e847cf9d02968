#!/usr/bin/env bash
# tools/plot_jumps.py, tools/animate_run.py and scripts/demo.sh (issue 15; docs/plots.md) on
# simulated recordings. Until a jump detector writes the `jump` table, its rows (and truth_jump's)
# come from the simulator's truth (tests/cli/jump_rows_from_truth.py), the detected heights with a
# known +1 cm offset, so the plots' comparison against the truth must print exactly that.
#   plots_test.sh JUMPTRACK_BINARY REPO_DIR
set -uo pipefail
J=$1
R=$2
source "$(dirname "$0")/lib.sh"
PY=/usr/bin/python3
plot="$R/tools/plot_jumps.py"
anim="$R/tools/animate_run.py"
rows="$R/tests/cli/jump_rows_from_truth.py"

"$J" sim jump --seed 5 --jumps 2 -o "$T/j.db" > /dev/null
"$J" filter "$T/j.db" -o "$T/f.db" -q --config "$R/configs/body-worn.toml" 2> /dev/null

# ---- plot_jumps.py
offset_rows=0
if [[ $(sqlite3 "$T/f.db" "select count(*) from jump") == 0 ]]; then
  offset_rows=1
  expect_exit "plot_jumps: no jump rows" 1 "run \`jumptrack filter" "$plot" "$T/f.db" -o "$T/p0"
  "$PY" "$rows" "$T/f.db" --height-offset-m 0.01 > "$T/rows.txt"
else  # the filter found the jumps itself: only the truth rows are added (when missing)
  [[ $(sqlite3 "$T/f.db" "select count(*) from truth_jump") != 0 ]] || "$PY" "$rows" "$T/f.db" > "$T/rows.txt"
fi
n_jumps=$(sqlite3 "$T/f.db" "select count(*) from jump")
check "the recording has 2 jump rows" test "$n_jumps" = 2
"$plot" "$T/f.db" -o "$T/p" > "$T/plot.txt" 2>&1
check "plot_jumps: exit 0" test $? = 0
check "plot_jumps: one PNG per jump and a summary, each a real image" "$PY" - "$T/p" <<'PY'
import os, sys
from PIL import Image
d = sys.argv[1]
names = sorted(os.listdir(d))
assert names == ["jump_0.png", "jump_1.png", "jumps_summary.png"], names
for n in names:
    im = Image.open(os.path.join(d, n))
    assert im.format == "PNG" and im.size[0] >= 600 and im.size[1] >= 600, (n, im.format, im.size)
    assert len(set(im.convert("L").getdata())) > 50, n  # not blank
PY
# The truth curve's apex above standing (the plot's own reference level) against the simulator's
# apex height (meta true_jump_height_*_m): the plotted window and standing level are right.
check "plot_jumps: the truth curve's apex is the simulator's jump height (1 mm)" "$PY" - "$T/plot.txt" "$T/j.db" <<'PY'
import re, sqlite3, sys
txt = open(sys.argv[1]).read()
got = [float(v) for v in re.findall(r"truth curve apex ([0-9.]+) m", txt)]
meta = dict(sqlite3.connect(sys.argv[2]).execute("select key, value from meta"))
want = [float(meta[f"true_jump_height_{i}_m"]) for i in range(2)]
assert len(got) == 2 and all(abs(g - w) < 1e-3 for g, w in zip(got, want)), (got, want)
PY
if [[ $offset_rows == 1 ]]; then
  check "plot_jumps: each jump matched to its truth_jump row, errors +1 cm (the offset given)" \
    test "$(grep -c 'against truth_jump [12]: flight +1.00 cm, velocity +1.00 cm, apex +1.00 cm' "$T/plot.txt")" = 2
fi
"$plot" "$T/f.db" -o "$T/p2" --jump 1 > /dev/null
check "plot_jumps --jump 1: only jump_1.png" test "$(ls "$T/p2")" = jump_1.png
expect_exit "plot_jumps: an unknown --jump" 2 "its jump_id values are 0, 1" "$plot" "$T/f.db" -o "$T/e" --jump 9
expect_exit "plot_jumps: a missing file" 2 "no such file" "$plot" "$T/none.db" -o "$T/e"
expect_exit "plot_jumps: an unknown option" 2 "unrecognized arguments" "$plot" "$T/f.db" -o "$T/e" --bogus
expect_exit "plot_jumps: no -o" 2 "required: -o" "$plot" "$T/f.db"
echo "not sqlite" > "$T/text.db"
expect_exit "plot_jumps: not a recording" 1 "not a jumptrack recording" "$plot" "$T/text.db" -o "$T/e"
cp "$T/f.db" "$T/nt.db" && sqlite3 "$T/nt.db" "delete from truth_jump; delete from truth"
"$plot" "$T/nt.db" -o "$T/p3" > "$T/plot3.txt" 2>&1
check "plot_jumps without truth: exit 0, no comparison printed" \
  bash -c "[[ -f '$T/p3/jumps_summary.png' ]] && ! grep -q 'truth' '$T/plot3.txt'"
# Rows that do not all apply: a fall (no take-off velocity, no heights from it), a jump without a
# countermovement (lowest = start) and a saturated landing, ids not 1..n, a jump without truth.
cp "$T/f.db" "$T/odd.db"
sqlite3 "$T/odd.db" "update jump set kind = 'fall', height_flight_m = NULL, height_velocity_m = NULL,
  takeoff_velocity_mps = NULL, sigma_height_velocity_m = NULL where jump_id = 0;
  update jump set lowest_ns = start_ns, countermovement_depth_m = NULL, landing_saturated = 1,
  jump_id = 7 where jump_id = 1; delete from truth_jump where jump_id = 1"
"$plot" "$T/odd.db" -o "$T/p4" > "$T/plot4.txt" 2>&1
check "plot_jumps: a fall, no countermovement, id 7, a jump without truth: all plotted" \
  bash -c "[[ \$(ls '$T/p4' | tr '\n' ' ') == 'jump_0.png jump_7.png jumps_summary.png ' ]] &&
           grep -q 'jump 0 (fall): .*flight n/a, velocity n/a' '$T/plot4.txt' &&
           grep -q 'jump 7 .*no truth_jump row matches' '$T/plot4.txt'"

# ---- animate_run.py
check "animate_run: R(q) rotates as q ⊗ v ⊗ q* (Hamilton, sensor -> global); the box has 12 edges" \
  "$PY" - "$R/tools" <<'PY'
import sys
import numpy as np
sys.dont_write_bytecode = True  # no __pycache__ in the source tree
sys.path.insert(0, sys.argv[1])
import animate_run as ar

def qmul(a, b):  # Hamilton product, scalar first, written out independently of the tool
    w1, x1, y1, z1 = a
    w2, x2, y2, z2 = b
    return np.array([w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2, w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
                     w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2, w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2])

c = np.sqrt(0.5)
assert np.allclose(ar.rotation_matrix([c, 0, 0, c]) @ [1, 0, 0], [0, 1, 0])  # 90 deg about z: x -> y
rng = np.random.default_rng(1)
for _ in range(20):
    q = rng.normal(size=4); q /= np.linalg.norm(q)
    v = rng.normal(size=3)
    want = qmul(qmul(q, [0, *v]), q * [1, -1, -1, -1])[1:]
    assert np.allclose(ar.rotation_matrix(q) @ v, want), (q, v)
edges, axes = ar.box_segments([1, 0, 0, 0], np.array([1.0, 2.0, 3.0]), 0.1)
lengths = sorted(np.round(np.linalg.norm(edges[:, 1] - edges[:, 0], axis=1), 9))
assert len(edges) == 12 and lengths == [0.06] * 4 + [0.12] * 4 + [0.2] * 4, lengths
assert np.allclose(axes[2, 1] - axes[2, 0], [0, 0, 0.16])  # the z axis, at the position
PY
frames() { /usr/bin/python3 -c "from PIL import Image; import sys; print(Image.open(sys.argv[1]).n_frames)" "$1"; }
"$anim" "$T/f.db" -o "$T/a.gif" --start-s 2 --end-s 4 --fps 10 --dpi 40 > "$T/anim.txt"
check "animate_run: 2 s at 10 fps is 21 frames, read back by Pillow" test "$(frames "$T/a.gif")" = 21
check "animate_run: says what it drew (estimate and truth)" grep -q "21 frames at 10 fps.*truth beside it" "$T/anim.txt"
"$anim" "$T/f.db" -o "$T/b.gif" --end-s 6 --fps 2 --speed 2 --dpi 40 > /dev/null
check "animate_run --speed 2: 6 s at 2 fps is 7 frames" test "$(frames "$T/b.gif")" = 7
"$anim" "$T/f.db" -o "$T/c.gif" --end-s 1 --fps 100 --max-frames 20 --dpi 40 > "$T/cap.txt"
check "animate_run --max-frames 20: 20 frames" test "$(frames "$T/c.gif")" = 20
check "animate_run --max-frames 20: says it lowered the frame rate (20 frames / 1.01 s)" \
  grep -q "rendering at 19.80 fps" "$T/cap.txt"
"$anim" "$T/nt.db" -o "$T/d.gif" --end-s 1 --fps 5 --dpi 40 > "$T/nt.txt"
check "animate_run without truth: the estimate alone" grep -q "6 frames at 5 fps.*truth none" "$T/nt.txt"
expect_exit "animate_run: no estimate rows" 1 "no estimate rows" "$anim" "$T/j.db" -o "$T/e.gif"
expect_exit "animate_run: a missing file" 2 "no such file" "$anim" "$T/none.db" -o "$T/e.gif"
expect_exit "animate_run: not a recording" 1 "not a jumptrack recording" "$anim" "$T/text.db" -o "$T/e.gif"
expect_exit "animate_run: a bad output name" 2 "must end in .gif or .mp4" "$anim" "$T/f.db" -o "$T/e.avi"
expect_exit "animate_run: an output directory that does not exist" 2 "does not exist" "$anim" "$T/f.db" -o "$T/no/e.gif"
expect_exit "animate_run: --end-s before --start-s" 2 "must be after --start-s" "$anim" "$T/f.db" -o "$T/e.gif" --start-s 3 --end-s 1
if command -v ffmpeg > /dev/null; then
  "$anim" "$T/f.db" -o "$T/a.mp4" --end-s 1 --fps 10 --dpi 40 > /dev/null
  check "animate_run: an mp4 with ffmpeg" test -s "$T/a.mp4"
else
  expect_exit "animate_run: mp4 without ffmpeg" 1 "apt-get install ffmpeg" "$anim" "$T/f.db" -o "$T/e.mp4"
fi

# ---- scripts/demo.sh (without the install and build steps)
JT_SKIP_DEPS=1 JT_SKIP_BUILD=1 JT_JUMPTRACK="$J" JT_DEMO_OUT="$T/out" "$R/scripts/demo.sh" > "$T/demo.txt" 2>&1
demo_rc=$?
check "demo: the calibration file is written and names the 7 poses" grep -q "^poses = 7" "$T/out/demo_calibration.toml"
check "demo: calibration and jumps with the same sensor (15 identical true_* errors)" \
  grep -q "same sensor: the 15 true sensor errors in the meta of both recordings are identical" "$T/demo.txt"
check "demo: no --calibration-from-truth" bash -c "! grep -q -- '--calibration-from-truth' '$R/scripts/demo.sh'"
check "demo: the jumps were filtered with the calibration" \
  test "$(sqlite3 "$T/out/demo_jumps_filtered.db" "select value from meta where key = 'filter_calibration'")" = "$T/out/demo_calibration.toml"
commands=$("$J" --help | awk '/^Subcommands:/ { on = 1; next } on { print $1 }')
if grep -qx jumps <<< "$commands"; then
  check "demo: exit 0 with jumptrack jumps" test $demo_rc = 0
  check "demo: ends with the list of what it wrote" grep -q "demo_replay.gif" "$T/demo.txt"
  check "demo: the plots and the replay exist" test -s "$T/out/demo_replay.gif" -a -s "$T/out/demo_jump_plots/jumps_summary.png"
else  # until `jumptrack jumps` exists: the demo must stop there, loudly
  check "demo: stops loudly at the missing jumps command" \
    bash -c "[[ $demo_rc == 1 ]] && grep -q \"FAILED: this jumptrack .* has no 'jumps' command\" '$T/demo.txt'"
  # The rest of the demo through a stand-in jumptrack: the real one, plus jump rows from the truth
  # after `filter` and a `jumps` that counts them (until the real command exists).
  cat > "$T/jumptrack" <<STANDIN
#!/usr/bin/env bash
if [[ \${1:-} == --help ]]; then "$J" --help; echo "  jumps   (the test's stand-in)"; exit 0; fi
if [[ \${1:-} == jumps ]]; then sqlite3 "\$2" "select 'stand-in jumps table', count(*) from jump"; exit 0; fi
"$J" "\$@" || exit \$?
if [[ \$1 == filter ]]; then "$PY" "$rows" "\$4" > /dev/null; fi
STANDIN
  chmod +x "$T/jumptrack"
  JT_SKIP_DEPS=1 JT_SKIP_BUILD=1 JT_JUMPTRACK="$T/jumptrack" JT_DEMO_OUT="$T/out2" "$R/scripts/demo.sh" > "$T/demo2.txt" 2>&1
  demo2_rc=$?
  check "demo with a jumps command: exit 0, the table printed, ends with the list of what it wrote" \
    bash -c "[[ $demo2_rc == 0 ]] && grep -q 'stand-in jumps table|4' '$T/demo2.txt' && tail -12 '$T/demo2.txt' | grep -q 'demo_replay.gif'"
  check "demo with a jumps command: 4 jump plots and the summary, every truth curve apex 0.300 m" \
    bash -c "[[ \$(ls '$T/out2/demo_jump_plots' | wc -l) == 5 && \$(grep -c 'truth curve apex 0.300 m' '$T/demo2.txt') == 4 ]]"
  check "demo with a jumps command: the replay, 359 frames (23.9 s at 15 fps)" \
    test "$(frames "$T/out2/demo_replay.gif")" = 359
fi
[[ $failures -eq 0 ]] || { echo "--- demo output:"; tail -20 "$T/demo.txt"; }

echo "$pass passed, $failures failed"
[[ $failures -eq 0 ]]
