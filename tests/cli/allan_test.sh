#!/usr/bin/env bash
# End-to-end checks of `jumptrack allan`: sim static -> allan (table, --json, -o noise.toml) ->
# the noise section accepted by `jumptrack filter --config` and stored in its meta; the white
# noise against the simulator's profile (MPU-6050: 0.045, 0.045, 0.07 m/s^2 and 0.055 deg/s per
# sample, issue 5's 10 %); a moving recording, an irregular one and bad options are refused.
#   allan_test.sh JUMPTRACK_BINARY
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"

"$J" sim static --duration-s 600 --rate-hz 200 --seed 2 -o "$T/static.db" > /dev/null
"$J" allan "$T/static.db" -o "$T/noise.toml" > "$T/table.txt"
cat "$T/table.txt"
check "allan writes noise.toml" test -s "$T/noise.toml"
check "table has the six axes" bash -c "for a in accel_x accel_y accel_z gyro_x gyro_y gyro_z; do grep -q \"^\$a \" '$T/table.txt' || exit 1; done"
check "noise.toml has both sections" bash -c "grep -q '^\[filter.measurement_noise\]' '$T/noise.toml' && grep -q '^\[filter.process_noise\]' '$T/noise.toml'"
check "noise.toml says how it converted" grep -q "sigma = N \* sqrt(rate_hz)" "$T/noise.toml"
expect_error "refuses to overwrite noise.toml" "already exists" "$J" allan "$T/static.db" -o "$T/noise.toml"

"$J" allan "$T/static.db" --json > "$T/allan.json"
check "--json: white noise per sample within 10 % of the MPU-6050 profile; keys with units" \
  /usr/bin/python3 - "$T/allan.json" <<'PY'
import json, math, sys
d = json.load(open(sys.argv[1]))
cfg = {"accel_x": 0.045, "accel_y": 0.045, "accel_z": 0.07,
       "gyro_x": 0.055 * math.pi / 180, "gyro_y": 0.055 * math.pi / 180, "gyro_z": 0.055 * math.pi / 180}
assert abs(d["rate_hz"] - 200) < 1e-6, d["rate_hz"]
assert [a["axis"] for a in d["axes"]] == list(cfg)
bad = []
for a in d["axes"]:
    u = "radps" if a["axis"].startswith("gyro") else "mps2"
    n = a["angle_random_walk_rad_per_rts" if u == "radps" else "velocity_random_walk_mps_per_rts"]
    dens = a["rate_noise_density_radps_per_rthz" if u == "radps" else "accel_noise_density_mps2_per_rthz"]
    sig = a["sigma_per_sample_" + u]
    assert abs(sig - n * math.sqrt(200)) < 1e-4 * sig and abs(dens - n * math.sqrt(2)) < 1e-4 * dens  # 6 digits printed
    assert len(a["tau_s"]) == len(a["adev_" + u]) >= 30 and a["bias_instability_is_upper_bound"]
    err = sig / cfg[a["axis"]] - 1
    print("%s sigma per sample %.5g configured %.5g (%+.1f %%)" % (a["axis"], sig, cfg[a["axis"]], 100 * err))
    if abs(err) > 0.10: bad.append(a["axis"])
sys.exit(1 if bad else 0)
PY

"$J" filter "$T/static.db" -o "$T/f.db" --config "$T/noise.toml" -q
check "filter --config noise.toml runs" test -s "$T/f.db"
check "filter stored the measurement noise of noise.toml" /usr/bin/python3 - "$T/noise.toml" "$T/f.db" <<'PY'
import re, sqlite3, sys
want = dict(re.findall(r"^(\w+) = ([0-9.eE+-]+)", open(sys.argv[1]).read(), re.M))
cfg = sqlite3.connect(sys.argv[2]).execute("select value from meta where key='filter_config_toml'").fetchone()[0]
got = dict(re.findall(r"^(\w+) = ([0-9.eE+-]+)", cfg, re.M))
ok = all(k in got and abs(float(got[k]) - float(v)) <= 1e-5 * abs(float(v)) for k, v in want.items())
print("noise.toml", want, "stored", {k: got.get(k) for k in want})
sys.exit(0 if ok and len(want) == 5 else 1)
PY

"$J" allan "$T/static.db" --axis gyro_z,accel --json > "$T/sel.json"
check "--axis selects axes" /usr/bin/python3 -c "import json; d=json.load(open('$T/sel.json')); assert [a['axis'] for a in d['axes']]==['accel_x','accel_y','accel_z','gyro_z'], d['axes']"
expect_error "unknown axis" "unknown axis 'gyro_w'" "$J" allan "$T/static.db" --axis gyro_w

"$J" sim cube -o "$T/cube.db" --rate-hz 200 > /dev/null
expect_error "a moving recording is refused, naming the axes" "not a static recording: accel_x moves in" "$J" allan "$T/cube.db"
expect_error "the refusal names the fix" "select a still part with --begin-s/--end-s" "$J" allan "$T/cube.db"
expect_error "the cube's 3 s initial rest alone is too short" "too short for an Allan deviation" "$J" allan "$T/cube.db" --end-s 3
# Host timestamps with 2 ms jitter on a 5 ms step.
"$J" sim static --duration-s 60 --rate-hz 200 --jitter-s 0.002 -o "$T/jitter.db" > /dev/null
expect_error "irregular sampling is refused" "too irregular for an Allan deviation" "$J" allan "$T/jitter.db"

echo "allan_test: $pass passed, $failures failed"
[[ $failures -eq 0 ]]
