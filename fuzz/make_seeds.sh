#!/usr/bin/env bash
# Recreates the seed corpora of fuzz/corpus/ (docs/fuzzing.md#corpora): short excerpts of the
# shared datasets (the first lines only), the example configurations, calibration files and
# small recordings written by jumptrack. Run from anywhere; the seeds are committed, so this is
# needed only when a format changes.
#   fuzz/make_seeds.sh JUMPTRACK [SHARED_DATA]     (default SHARED_DATA: ../shared/data)
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
J=$(realpath "${1:?usage: fuzz/make_seeds.sh JUMPTRACK [SHARED_DATA]}")
DATA=$(realpath "${2:-$ROOT/../shared/data}")
C=$ROOT/fuzz/corpus
T=$(mktemp -d)
trap 'rm -rf "$T"' EXIT
rows=6  # header + 5 data rows: every column, a few time steps

excerpt() { mkdir -p "$C/$1"; head -n "$rows" "$DATA/$2" > "$C/$1/$3"; }
excerpt import_pyshoe pyshoe_vicon_foot/2017-11-22-11-27-30.csv vicon_2017-11-22.csv
excerpt import_pyshoe pyshoe_vicon_foot/2018-02-09-11-18-04.csv vicon_2018-02-09.csv
excerpt import_xio xio_gait_tracking_ngimu/short_walk.csv short_walk.csv
excerpt import_broad broad_omc/30_disturbed_stationary_magnet_C/30_disturbed_stationary_magnet_C_part1of4.csv \
  magnet_C_part1.csv
b1=$(ls "$DATA"/broad_omc/*/*_part1of*.csv | sort | head -n 1)
{ head -n 1 "$b1"; grep -m 4 ',nan,' "$b1" || true; } > "$C/import_broad/nan_optical.csv"
excerpt import_imutk imu_tk_xsens_multiposition/xsens_mti_multiposition_raw_counts.csv xsens_counts.csv
excerpt import_csv jump_belt_imu_mcginnis/example_cmj.csv jump_belt_cmj.csv
excerpt import_csv ncsu_airbrakes_six_face/yplus.csv ncsu_yplus.csv

# Recordings: small simulations (and one filtered, for estimates, smoothed rows and a segment),
# cut to a few rows per table, 512-byte pages, rollback journal: a few KB each.
mkdir -p "$C/reader" "$C/calibration"
"$J" sim static -o "$T/static.db" --duration-s 1 --rate-hz 20 > /dev/null
"$J" sim jump -o "$T/jump.db" --jumps 1 --rate-hz 100 > /dev/null
"$J" filter "$T/jump.db" -o "$T/jumpf.db" > /dev/null
head -n 12 "$C/import_csv/jump_belt_cmj.csv" > "$T/x.csv"
"$J" import csv "$T/x.csv" -o "$T/imported.db" > /dev/null
small() {  # small IN OUT [EXTRA_SQL]
  cp "$1" "$T/s.db"
  sqlite3 "$T/s.db" "
    UPDATE meta SET value = substr(value, 1, 120) WHERE key LIKE '%config_toml';
    DELETE FROM imu WHERE rowid NOT IN (SELECT rowid FROM imu ORDER BY time_ns LIMIT 6);
    DELETE FROM truth WHERE rowid NOT IN (SELECT rowid FROM truth ORDER BY time_ns LIMIT 4);
    DELETE FROM estimate WHERE rowid NOT IN (SELECT rowid FROM estimate ORDER BY time_ns LIMIT 3);
    DELETE FROM smoothed WHERE rowid NOT IN (SELECT rowid FROM smoothed ORDER BY time_ns LIMIT 3);
    DELETE FROM estimate_packed WHERE rowid NOT IN (SELECT rowid FROM estimate_packed ORDER BY time_ns LIMIT 1);
    DELETE FROM smoothed_packed WHERE rowid NOT IN (SELECT rowid FROM smoothed_packed ORDER BY time_ns LIMIT 1);
    ${3:-}
    PRAGMA journal_mode = DELETE; PRAGMA page_size = 512; VACUUM;" > /dev/null
  cp "$T/s.db" "$C/reader/$2"
}
small "$T/static.db" sim_static.db
small "$T/jumpf.db" jump_filtered.db \
  "INSERT INTO event VALUES (5, 'gap', '3 samples lost'), (9, 'note', 'text, \"quoted\"');"
small "$T/imported.db" import_csv.db
small "$T/static.db" format_v1.db \
  "DROP TABLE segment; UPDATE meta SET value = '1' WHERE key = 'format_version';"

# Calibration files as `jumptrack calibrate` writes them (a simulated six-face cube).
"$J" sim cube -o "$T/cube.db" > /dev/null
"$J" calibrate "$T/cube.db" -o "$C/calibration/cube.toml" > /dev/null
"$J" sim cube -o "$T/cube2.db" --seed 2 --sensor icm42688 > /dev/null
"$J" calibrate "$T/cube2.db" -o "$C/calibration/cube_icm42688.toml" --gravity-mps2 9.81 > /dev/null
sed -i "s|$T/||" "$C"/calibration/*.toml  # source = "cube.db", not the temporary folder

# Configurations: the example files; --set: one override per line (what the tests and docs use).
mkdir -p "$C/config" "$C/set"
cp "$ROOT"/configs/*.toml "$C/config/"
printf '%s\n' 'filter.gravity_mps2=9.81' 'rest_detector.threshold=1e7' 'smoother.enabled=false' \
  > "$C/set/filter_rest_smoother.txt"
printf '%s\n' 'sim.motion="jump"' 'sim.jumps=2' 'sim.seed=7' 'sim.rate_hz=500.0' > "$C/set/sim.txt"
printf '%s\n' 'log.synchronous="full"' 'log.commit_interval_s=0.5' 'run.realtime=false' \
  'mounting.roll_deg=90' > "$C/set/log_run.txt"
printf '%s\n' 'smoother.capacity_samples=1000' 'init.duration_s=1.0' \
  'init.align_from_rest=true' > "$C/set/init.txt"
du -sh "$C"; find "$C" -type f | wc -l

# Dictionaries: every configuration key (the full configuration a recording stores), the
# calibration keys and the CSV columns of the seeds just written.
sqlite3 "$T/jumpf.db" "SELECT value FROM meta WHERE key = 'config_toml'" > "$T/config.toml"
python3 "$ROOT/fuzz/make_dicts.py" "$T/config.toml"
