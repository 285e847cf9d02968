#!/usr/bin/env bash
# The user's path on real recordings (issue 5, "Real data"):
#  - imu_tk Xsens MTi multi-position (raw counts): jumptrack import imutk -> jumptrack calibrate
#    --misalignment. The corrected static means (recomputed here from the recording, the poses
#    and calibration.toml) have magnitude g = 9.81744 within 0.01 m/s^2 RMS, and the fitted scale
#    in counts per m/s^2 (the importer's nominal scale from the meta x the fitted sensitivity)
#    agrees with the factory 415 / 413 / 415 (README) within 1 %.
#  - NCSU six faces: jumptrack import csv of each face file; the face named up reads +g.
#   imutk_test.sh JUMPTRACK_BINARY SHARED_DATA_DIR
# Exits 77 (ctest "Skipped") when the data are absent, 1 then with JT_REQUIRE_SHARED_DATA=1.
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"
D=$(shared_data_dir "$2")
for dataset in imu_tk_xsens_multiposition ncsu_airbrakes_six_face; do
  need_shared_data "$D/$dataset" || finish imutk_test
done

"$J" import imutk "$D/imu_tk_xsens_multiposition/xsens_mti_multiposition_raw_counts.csv" -o "$T/x.db" -q
"$J" calibrate "$T/x.db" --gravity-mps2 9.81744 --misalignment -o "$T/cal.toml" > "$T/cal.txt"
"$J" calibrate "$T/x.db" --gravity-mps2 9.81744 --misalignment -o "$T/cal2.toml" --json > "$T/cal.json"
tail -6 "$T/cal.txt"
check "imu_tk: calibrate wrote calibration.toml" test -s "$T/cal.toml"
check "imu_tk: corrected static means have magnitude g within 0.01 m/s^2 RMS; scale within 1 % of the factory" \
  /usr/bin/python3 - "$T/x.db" "$T/cal.toml" "$T/cal.json" <<'PY'
import json, sqlite3, sys
import numpy as np
import tomllib
db, cal_path, js = sys.argv[1:4]
con = sqlite3.connect(db)
meta = dict(con.execute("select key, value from meta"))
nominal = np.array([float(v) for v in meta["nominal_accel_scale_counts_per_mps2"].split()])
cal = tomllib.loads(open(cal_path).read())
b = np.array(cal["accel"]["bias_mps2"]); s = np.array(cal["accel"]["scale"]); m = np.array(cal["accel"]["misalignment_rad"])
M = np.eye(3)
M[1, 2] = M[2, 1] = m[0] / 2; M[2, 0] = M[0, 2] = m[1] / 2; M[0, 1] = M[1, 0] = m[2] / 2
poses = json.load(open(js))["pose_list"]
t = con.execute("select time_ns, accel_x_mps2, accel_y_mps2, accel_z_mps2 from imu order by time_ns").fetchall()
t = np.array(t, dtype=float)
res = []
for p in poses:
    sel = (t[:, 0] * 1e-9 >= p["begin_s"]) & (t[:, 0] * 1e-9 <= p["end_s"])
    a = t[sel, 1:4].mean(axis=0)
    f = np.linalg.solve(M, (a - b) / s)
    res.append(np.linalg.norm(f) - 9.81744)
rms = float(np.sqrt(np.mean(np.square(res))))
counts = nominal * s
factory = np.array([415.0, 413.0, 415.0])
dev = counts / factory - 1
print("imu_tk: %d poses, corrected |mean| - g RMS %.5f m/s^2 (target 0.01); scale %s counts per m/s^2, factory 415 / 413 / 415: %s %%"
      % (len(poses), rms, " / ".join("%.2f" % c for c in counts), " / ".join("%+.2f" % (100 * d) for d in dev)))
sys.exit(0 if len(poses) >= 30 and rms <= 0.01 and np.all(np.abs(dev) <= 0.01) else 1)
PY

faces_ok=1
for face in xplus xminus yplus yminus zplus zminus; do
  "$J" import csv "$D/ncsu_airbrakes_six_face/$face.csv" -o "$T/$face.db" -q \
    --meta dataset=ncsu_airbrakes_six_face --meta "sensor_model=MicroStrain 3DM-CX5-15" || faces_ok=0
  # The first 10 samples (10 ms) are at rest in every clip (yplus rests only 0.01 s).
  /usr/bin/python3 - "$T/$face.db" "$face" <<'PY' || faces_ok=0
import sqlite3, sys
db, face = sys.argv[1:3]
rows = sqlite3.connect(db).execute(
    "select accel_x_mps2, accel_y_mps2, accel_z_mps2 from imu order by time_ns limit 10").fetchall()
mean = [sum(r[i] for r in rows) / len(rows) for i in range(3)]
axis = "xyz".index(face[0]); sign = 1 if face.endswith("plus") else -1
up = sign * mean[axis]
others = max(abs(mean[i]) for i in range(3) if i != axis)
ok = 0.95 * 9.80665 <= up <= 1.03 * 9.80665 and others < 0.3 * up
print("ncsu %-6s: mean acc (%+.3f, %+.3f, %+.3f) m/s^2: the %s%s face up reads %+.3f m/s^2 (%s)"
      % (face, *mean, "+" if sign > 0 else "-", face[0], up, "ok" if ok else "WRONG"))
sys.exit(0 if ok else 1)
PY
done
check "ncsu: the face named up reads +g in each of the six imported clips" test "$faces_ok" = 1

finish imutk_test
