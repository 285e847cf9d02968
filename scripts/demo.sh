#!/usr/bin/env bash
# The user's flow on a fresh machine (issue 15; docs/plots.md#the-demo): installs what it needs,
# builds, then
#   1. simulates the six-face calibration movement of a sensor (`sim cube`),
#   2. calibrates it (`jumptrack calibrate` -> out/demo_calibration.toml),
#   3. simulates a series of jumps with the same sensor (same --seed and --sensor: the sensor's
#      errors are drawn from the seed; checked on the meta true_* keys of both recordings),
#   4. filters the jumps with that calibration and configs/body-worn.toml (`filter --calibration`),
#   5. prints the `jumptrack jumps` table (with the simulator's truth beside it),
#   6. writes the jump plots (tools/plot_jumps.py) and the 3D replay (tools/animate_run.py),
# and lists what it wrote. Every step stops the demo with a message when it fails.
#   JT_SKIP_DEPS=1  do not call scripts/install-deps.sh --host
#   JT_JOBS=N       build parallelism (default 2)
#   JT_SKIP_BUILD=1 do not configure and build; use JT_JUMPTRACK (default build/release/firmware/jumptrack)
#   JT_DEMO_OUT=DIR where the outputs go (default out/, ignored by git)
#   JT_DEMO_SEED=N  the sensor (its errors) and the motions' randomness (default 3)
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"

if [[ ${JT_SKIP_DEPS:-0} != 1 ]]; then
  scripts/install-deps.sh --host          # host packages only, no cross toolchains
fi

if [[ ${JT_SKIP_BUILD:-0} != 1 ]]; then
  if [[ -f build/release/CMakeCache.txt ]] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' build/release/CMakeCache.txt; then
    echo "[demo.sh] build/release was not configured with Ninja: deleting it"
    rm -rf build/release
  fi
  cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release
  cmake --build build/release -j "${JT_JOBS:-2}"
fi

J=${JT_JUMPTRACK:-build/release/firmware/jumptrack}
OUT=${JT_DEMO_OUT:-out}
SEED=${JT_DEMO_SEED:-3}
SENSOR=mpu6050
PY=/usr/bin/python3
STEPS=6

die() { echo "[demo.sh] FAILED: $*" >&2; exit 1; }
step() { echo; echo "== [$1/$STEPS] $2 =="; }
# need_command NAME: stop with a message when this jumptrack has no NAME subcommand (the list
# under "Subcommands:" of `jumptrack --help`; `jumptrack NAME --help` would print the main help)
need_command() {
  local commands
  commands=$("$J" --help 2> /dev/null | awk '/^Subcommands:/ { on = 1; next } on { print $1 }') || true
  grep -qx -- "$1" <<< "$commands" ||
    die "this jumptrack ($J) has no '$1' command (issue 15: \`jumptrack $1 REC.db\`); build a version that has it"
}
# run DESCRIPTION COMMAND...: runs it; on failure names the step and the command
run() {
  local what=$1; shift
  "$@" || die "$what: \`$*\` exited with status $?"
}

[[ -x $J ]] || die "no jumptrack binary at $J (build it: cmake --build build/release)"
[[ -x $PY ]] || die "$PY is missing (scripts/install-deps.sh --host installs Debian's python3 packages)"
mkdir -p "$OUT"
rm -rf "$OUT/demo_jump_plots"
echo "[demo.sh] running the demo into $OUT/ (sensor $SENSOR, seed $SEED)"

step 1 "the six-face calibration movement (simulated: the sensor in its cube holder, every face down once)"
run "simulate the calibration" "$J" sim cube --seed "$SEED" --sensor "$SENSOR" -o "$OUT/demo_calibration_movement.db" --overwrite

step 2 "calibrate the sensor from its six faces"
run "calibrate" "$J" calibrate "$OUT/demo_calibration_movement.db" -o "$OUT/demo_calibration.toml" --overwrite

step 3 "a series of jumps with the same sensor"
need_command sim
# A series at the sacrum: a countermovement jump, a squat jump, three hops, a drop jump off a
# 0.3 m box, with postural sway while standing, walking between, strap wobble after each landing
# (docs/simulator.md).
run "simulate the jumps" "$J" sim jump --seed "$SEED" --sensor "$SENSOR" --jump-type series --jumps 4 -o "$OUT/demo_jumps.db" --overwrite
# The sensor's errors (bias, sensitivity, misalignment) are drawn from the seed: both recordings
# must carry the same ones, else the calibration would be of another sensor.
sensor_errors() {
  sqlite3 -readonly "$1" "SELECT key || ' = ' || value FROM meta WHERE key LIKE 'true\_%' ESCAPE '\\'
                          AND key NOT LIKE 'true\_jump%' ESCAPE '\\' ORDER BY key"
}
sensor_errors "$OUT/demo_calibration_movement.db" > "$OUT/demo_sensor_errors_calibration.txt"
sensor_errors "$OUT/demo_jumps.db" > "$OUT/demo_sensor_errors_jumps.txt"
n_errors=$(wc -l < "$OUT/demo_sensor_errors_jumps.txt")
[[ $n_errors -gt 0 ]] || die "$OUT/demo_jumps.db has no true_* sensor errors in its meta table"
cmp -s "$OUT/demo_sensor_errors_calibration.txt" "$OUT/demo_sensor_errors_jumps.txt" ||
  die "the two recordings have different sensor errors (diff $OUT/demo_sensor_errors_{calibration,jumps}.txt)"
echo "same sensor: the $n_errors true sensor errors in the meta of both recordings are identical, e.g."
grep -E 'true_bias_accel_x|true_scale_accel_x|true_bias_rate_x' "$OUT/demo_sensor_errors_jumps.txt" | sed 's/^/  /'

step 4 "filter the jumps with the calibration and the body-worn configuration (standing is rest)"
run "filter" "$J" filter "$OUT/demo_jumps.db" -o "$OUT/demo_jumps_filtered.db" --config configs/body-worn.toml --calibration "$OUT/demo_calibration.toml" --overwrite

step 5 "the jumps (and the simulator's truth)"
need_command jumps
run "jumps" "$J" jumps "$OUT/demo_jumps_filtered.db"

step 6 "the plots and the 3D replay"
run "plot the jumps" "$PY" tools/plot_jumps.py "$OUT/demo_jumps_filtered.db" -o "$OUT/demo_jump_plots"
run "the 3D replay" "$PY" tools/animate_run.py "$OUT/demo_jumps_filtered.db" -o "$OUT/demo_replay.gif"

echo
echo "[demo.sh] done; it wrote:"
for f in "$OUT"/demo_calibration_movement.db "$OUT"/demo_calibration.toml "$OUT"/demo_jumps.db \
         "$OUT"/demo_jumps_filtered.db "$OUT"/demo_jump_plots/*.png "$OUT"/demo_replay.gif; do
  printf '  %-48s %8s bytes\n' "$f" "$(stat -c %s "$f")"
done
echo "Read them: docs/plots.md (the plots and the replay), docs/calibration.md (the calibration file)."
