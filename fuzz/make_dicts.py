#!/usr/bin/env python3
"""Writes the libFuzzer dictionaries of fuzz/dict/ (docs/fuzzing.md#dictionaries).

  fuzz/make_dicts.py FULL_CONFIG_TOML

FULL_CONFIG_TOML: the complete configuration as a recording stores it (meta.config_toml, e.g.
`sqlite3 REC.db "select value from meta where key='config_toml'"`); the [device] keys come from
configs/device-*.toml. The CSV columns are the importers' header names (fuzz/corpus/import_*).
"""
import glob
import os
import re
import sys

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
d = os.path.join(root, "fuzz", "dict")


def toml_keys(paths):
    keys, sections = [], []
    for p in paths:
        section = ""
        for line in open(p, encoding="utf-8"):
            line = line.split("#", 1)[0].strip()
            m = re.match(r"^\[+([^\]]+)\]+$", line)
            if m:
                section = m.group(1).strip()
                sections.append(section)
                continue
            m = re.match(r"^([A-Za-z0-9_.\"]+)\s*=", line)
            if m:
                keys.append((section, m.group(1)))
    return keys, sections


def write(name, entries, comment):
    seen, out = set(), [f"# {comment} (fuzz/make_dicts.py)"]
    for e in entries:
        if e in seen:
            continue
        seen.add(e)
        esc = ""
        for b in e.encode("utf-8"):  # libFuzzer's escapes: \\, \", \xNN
            c = chr(b)
            esc += ("\\" + c) if c in '\\"' else c if 32 <= b < 127 else "\\x%02X" % b
        out.append('"' + esc + '"')
    with open(os.path.join(d, name), "w", encoding="utf-8") as f:
        f.write("\n".join(out) + "\n")


syntax = ["[", "]", "[[", "]]", "=", " = ", "\n", "\"", "'", "'''", '"""', ",", ".", "{", "}",
          "#", "true", "false", "nan", "inf", "-inf", "+inf", "0x", "0o", "0b", "1e308", "1e-320",
          "-1", "0", "4294967306", "9223372036854775807", "1979-05-27T07:32:00Z", "\0"]
keys, sections = toml_keys([sys.argv[1]] + sorted(glob.glob(os.path.join(root, "configs", "device-*.toml"))))
write("config.dict",
      [k for _, k in keys] + ["[" + s + "]" for s in sections] + syntax,
      "TOML keys and section headers of the configuration, TOML syntax")
write("set.dict",
      [(s + "." if s else "") + k + "=" for s, k in keys] + syntax,
      "--set KEY= prefixes of every configuration key, TOML values")
cal_keys, cal_sections = toml_keys(sorted(glob.glob(os.path.join(root, "fuzz", "corpus", "calibration", "*.toml"))))
names = ["scale_rate_x", "scale_rate_y", "scale_rate_z", "misalignment_accel_yz_rad",
         "misalignment_accel_zx_rad", "misalignment_accel_xy_rad", "bias_accel_x_mps2"]
write("calibration.dict",
      [k for _, k in cal_keys] + ["[" + s + "]" for s in cal_sections] + names + syntax,
      "calibration.toml keys, sections and parameter names, TOML syntax")
cols = []
for p in sorted(glob.glob(os.path.join(root, "fuzz", "corpus", "import_*", "*.csv"))):
    with open(p, encoding="utf-8-sig") as f:
        cols += f.readline().strip().split(",")
cols += ["time_ns", "timestamp_ns", "t_s", "temperature_c", "flags", "accel_x_mps2", "accel_y_g",
         "rate_z_dps", "gyr_x_radps", "dvel_", "dtheta_", "mag_", "zv_vicon_opt", "Time (s)",
         "Gyroscope X (deg/s)", "Accelerometer Z (g)", "acc_x_counts", "gyro_z_counts"]
write("csv.dict", cols + [",", "\n", "\r\n", "\r", "nan", "inf", "-inf", "1e39", "1e300", "-0",
                          "0.0035", "1e10", "-1e300", "\ufeff", " "],
      "CSV column names of every importer, separators, special numbers")
