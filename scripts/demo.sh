#!/usr/bin/env bash
# Builds the host Release build (build/release) and runs the jumptrack demo.
#   JT_SKIP_DEPS=1  do not call scripts/install-deps.sh --host
#   JT_JOBS=N       build parallelism (default 2)
# Demo outputs go to out/ (ignored by git).
set -euo pipefail

ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cd "$ROOT"

if [[ ${JT_SKIP_DEPS:-0} != 1 ]]; then
  scripts/install-deps.sh --host          # host packages only, no cross toolchains
fi

if [[ -f build/release/CMakeCache.txt ]] && ! grep -q '^CMAKE_GENERATOR:INTERNAL=Ninja$' build/release/CMakeCache.txt; then
  echo "[demo.sh] build/release was not configured with Ninja: deleting it"
  rm -rf build/release
fi
cmake -S . -B build/release -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build/release -j "${JT_JOBS:-2}"

mkdir -p out
B=build/release
echo "[demo.sh] running the demo"
J=$B/firmware/jumptrack
# The simulated cube movement (every face down once), filtered twice: as the seed set it up
# (sensor errors unknown, x0/P0 of the seed) and with the simulator's true sensor errors as
# calibration (until `jumptrack calibrate` exists). Then the error against truth, and plots.
"$J" sim cube --seed 1 -o out/demo_cube.db --overwrite
"$J" filter out/demo_cube.db -o out/demo_cube_seed_setup.db --overwrite
"$J" filter out/demo_cube.db -o out/demo_cube_filtered.db --calibration-from-truth --overwrite
echo
echo "== seed setup (no calibration): expected to fail, as the seed reports =="
"$J" eval out/demo_cube_seed_setup.db > out/demo_seed_setup_eval.txt && head -6 out/demo_seed_setup_eval.txt
echo
echo "== with the true sensor errors as calibration =="
"$J" eval out/demo_cube_filtered.db
echo
/usr/bin/python3 tools/plot_run.py out/demo_cube_filtered.db -o out/demo_plots
echo "[demo.sh] plots in out/demo_plots/"
