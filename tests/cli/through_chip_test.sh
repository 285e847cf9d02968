#!/usr/bin/env bash
# `jumptrack sim cube --through-chip icm42688|mpu6050` (docs/simulator.md "Through an emulated
# chip"): every simulated sample arrives through the emulated chip and the real driver, at the
# simulation's times, within quantisation of the direct simulation (0.5 chip LSB + 0.5
# simulator LSB: accel 1/2048 g at +-16 g for both; gyro 1/16.384 dps (ICM-42688-P) or
# 1/16.4 dps (MPU-6050), simulator 1/16.384 dps), and bad values are refused.
#   through_chip_test.sh JUMPTRACK_BINARY
set -uo pipefail
J=$1
source "$(dirname "$0")/lib.sh"
q() { sqlite3 "$1" "$2"; }

for chip in icm42688 mpu6050; do
  case $chip in
    icm42688) gyro_bound=$(python3 -c "import math; print(0.5*math.radians(1/16.384)+0.5*math.radians(1/16.384)+1e-5)") ;;
    mpu6050) gyro_bound=$(python3 -c "import math; print(0.5*math.radians(1/16.4)+0.5*math.radians(1/16.384)+1e-5)") ;;
  esac
  accel_bound=$(python3 -c "print(9.80665/2048+1e-5)")
  out=$("$J" sim cube --seed 5 --through-chip $chip -o "$T/$chip.db")
  echo "$out"
  check "$chip: nothing lost" grep -q ", 0 lost," <<< "$out"
  "$J" sim cube --seed 5 --sensor $chip -o "$T/$chip-direct.db" > /dev/null
  check "$chip: meta source" test "$(q "$T/$chip.db" "select value from meta where key='source'")" = sim-through-chip
  check "$chip: meta chip names the driver" grep -q "on emulated" <<< "$(q "$T/$chip.db" "select value from meta where key='chip'")"
  n_chip=$(q "$T/$chip.db" "select count(*) from imu")
  n_direct=$(q "$T/$chip-direct.db" "select count(*) from imu")
  n_truth=$(q "$T/$chip.db" "select count(*) from truth")
  check "$chip: all $n_direct samples" test "$n_chip" = "$n_direct"
  check "$chip: as many truth rows" test "$n_truth" = "$n_direct"
  worst=$(q "$T/$chip.db" "attach '$T/$chip-direct.db' as d;
    select max(abs(a.time_ns - b.time_ns)),
      max(max(abs(a.accel_x_mps2-b.accel_x_mps2), abs(a.accel_y_mps2-b.accel_y_mps2), abs(a.accel_z_mps2-b.accel_z_mps2))),
      max(max(abs(a.rate_x_radps-b.rate_x_radps), abs(a.rate_y_radps-b.rate_y_radps), abs(a.rate_z_radps-b.rate_z_radps)))
    from imu a join d.imu b on a.rowid = b.rowid")
  IFS='|' read -r dt da dw <<< "$worst"
  echo "$chip vs direct: max |dt| $dt ns, max |d accel| $da m/s^2 (bound $accel_bound), max |d rate| $dw rad/s (bound $gyro_bound)"
  check "$chip: same times" test "$dt" = 0
  check "$chip: accel within quantisation" python3 -c "import sys; sys.exit(0 if $da <= $accel_bound else 1)"
  check "$chip: rate within quantisation" python3 -c "import sys; sys.exit(0 if $dw <= $gyro_bound else 1)"
  check "$chip: end_of_data event" test "$(q "$T/$chip.db" "select count(*) from event where kind='end_of_data'")" = 1
done

expect_error "unknown chip refused" "through-chip" "$J" sim cube --through-chip mpu9250 -o "$T/x.db"
expect_error "rate the chip does not have" "odr_hz must be" "$J" sim cube --through-chip icm42688 --rate-hz 300 -o "$T/y.db"

echo "through_chip_test: $pass passed, $failures failed"
[[ $failures == 0 ]]
