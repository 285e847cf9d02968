// The MPU-6050 driver against the host_sim emulator: probe (WHO_AM_I 0x68), reset, configure
// registers, FIFO parse and scale factors against docs/hal.md#register-facts (16384 LSB/g at +-2 g
// down to 2048 at +-16 g; 131 LSB/dps at +-250 dps down to 16.4 at +-2000 dps), overflow, faults;
// and the probe over the real i2c-dev bus through the fake OS seam.
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <string>

#include "fake_os.hpp"
#include "hal_test_util.hpp"
#include "jumptrack/hal/i2c_bus.hpp"
#include "jumptrack/hal/mpu6050.hpp"
#include "jumptrack/host_sim/mpu6050_emulator.hpp"
#include "jumptrack/core/constants.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::hal;
using namespace jt::hal::test;
using jt::sim::Mpu6050Emulator;

namespace {
void push(Mpu6050Emulator& emu, double az, double gz) {
  const double a[3] = {0.0, 0.0, az};
  const double g[3] = {0.0, 0.0, gz};
  emu.push_sample(a, g);
}
}  // namespace

TEST_GROUP(HalMpu6050){};

TEST(HalMpu6050, ProbeOverI2cDevReadsWhoAmIAt0x68) {
  test::FakeOs os;
  os.rx_bytes = {0x68};
  I2cDevBus bus(os, I2cConfig{"/dev/i2c-1", 0x68});
  CHECK_TRUE(bus.open().ok());
  FakeDelay d;
  Mpu6050 chip(bus, d);
  CHECK_TRUE(chip.probe().ok());
  LONGS_EQUAL(1, os.i2c.size());
  LONGS_EQUAL(0x68, os.i2c[0].msgs[0].addr);
  LONGS_EQUAL(0x75, os.i2c[0].written[0][0]);
  LONGS_EQUAL(I2C_M_RD, os.i2c[0].msgs[1].flags);
}

TEST(HalMpu6050, WrongIdAndDisconnected) {
  Mpu6050Emulator emu("/dev/i2c-1");
  FakeDelay d;
  Mpu6050 chip(emu, d);
  emu.set_who_am_i(0x70);  // an MPU-6500 where an MPU-6050 was configured
  Status s = chip.probe();
  CHECK_TRUE(s.code == ErrorCode::kWrongId);
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/i2c-1 reads 0x70, expected 0x68 (MPU-6050): check wiring, chip select "
      "and the 'chip' setting; 0x70 is the WHO_AM_I of the MPU-6500",
      message(s).c_str());
  emu.set_disconnected(true);
  s = chip.probe();
  CHECK_TRUE(s.code == ErrorCode::kDisconnected);
}

TEST(HalMpu6050, ResetWaits100msAndWakesWithPllClock) {
  Mpu6050Emulator emu;
  FakeDelay d;
  Mpu6050 chip(emu, d);
  CHECK_TRUE(chip.reset().ok());
  LONGS_EQUAL(1, emu.resets());
  CHECK_TRUE(d.total_us >= 100000);
  LONGS_EQUAL(0x01, emu.reg(0x6B));
}

TEST(HalMpu6050, ConfigureRegisters) {
  Mpu6050Emulator emu;
  FakeDelay d;
  Mpu6050 chip(emu, d);
  CHECK_TRUE(chip.reset().ok());
  CHECK_TRUE(chip.configure(Mpu6050Config{}).ok());
  LONGS_EQUAL(4, emu.reg(0x19));     // 1 kHz / 5 = 200 Hz
  LONGS_EQUAL(2, emu.reg(0x1A));     // filter about 100 Hz
  LONGS_EQUAL(0x18, emu.reg(0x1B));  // +-2000 dps
  LONGS_EQUAL(0x18, emu.reg(0x1C));  // +-16 g
  LONGS_EQUAL(0x78, emu.reg(0x23));  // accel 0x08 + gyro 0x70
  LONGS_EQUAL(0x40, emu.reg(0x6A));  // FIFO on (reset bit self-clears)
  DOUBLES_EQUAL(2048.0, chip.accel_lsb_per_g(), 0.0);
  DOUBLES_EQUAL(16.4, chip.gyro_lsb_per_dps(), 1e-6);
  LONGS_EQUAL(5000000, chip.period_ns());
}

TEST(HalMpu6050, FifoParseAndScaleAtSmallestRanges) {
  Mpu6050Emulator emu;
  FakeDelay d;
  Mpu6050 chip(emu, d);
  CHECK_TRUE(chip.reset().ok());
  Mpu6050Config c;
  c.accel_range = Mpu6050AccelRange::k2g;
  c.gyro_range = Mpu6050GyroRange::k250dps;
  CHECK_TRUE(chip.configure(c).ok());
  push(emu, jt::kStandardGravity_mps2, 10.0 * jt::kPi / 180.0);
  LONGS_EQUAL(12, emu.fifo_bytes());
  std::uint8_t p[12];
  CHECK_TRUE(emu.read(0x74, p, 12).ok());
  LONGS_EQUAL(16384, (p[4] << 8) | p[5]);   // 1 g at +-2 g, big-endian
  LONGS_EQUAL(1310, (p[10] << 8) | p[11]);  // 10 dps * 131
  push(emu, -jt::kStandardGravity_mps2, 10.0 * jt::kPi / 180.0);
  push(emu, jt::kStandardGravity_mps2, 0.0);
  ImuSample out[4];
  Mpu6050FifoStatus st;
  CHECK_TRUE(chip.read_fifo(50000000, out, 4, st).ok());
  LONGS_EQUAL(2, st.samples);
  DOUBLES_EQUAL(-jt::kStandardGravity_mps2, out[0].accel_sensor_mps2[2], 1e-5);
  DOUBLES_EQUAL(10.0 * jt::kPi / 180.0, out[0].rate_sensor_radps[2], jt::kPi / 180.0 / 131.0);
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, out[1].accel_sensor_mps2[2], 1e-5);
  LONGS_EQUAL(45000000, out[0].time_ns);
  LONGS_EQUAL(50000000, out[1].time_ns);
  // TEMP_OUT once per batch: raw / 340 + 36.53 (docs/hal.md#register-facts), 25 degC pushed
  CHECK_TRUE(out[0].has_temperature);
  DOUBLES_EQUAL(25.0, out[0].temperature_c, 0.5 / 340.0 + 1e-5);
}

TEST(HalMpu6050, OverflowDropsTheBatchResetsTheFifoAndFlagsTheGap) {
  Mpu6050Emulator emu;
  FakeDelay d;
  Mpu6050 chip(emu, d);
  CHECK_TRUE(chip.reset().ok());
  CHECK_TRUE(chip.configure(Mpu6050Config{}).ok());
  for (int i = 0; i < 86; ++i) push(emu, jt::kStandardGravity_mps2, 0.0);  // 1032 bytes into 1024
  ImuSample out[90];
  Mpu6050FifoStatus st;
  CHECK_TRUE(chip.read_fifo(0, out, 90, st).ok());
  CHECK_TRUE(st.overflow);
  LONGS_EQUAL(0, st.samples);
  LONGS_EQUAL(0, emu.fifo_bytes());
  push(emu, jt::kStandardGravity_mps2, 0.0);
  CHECK_TRUE(chip.read_fifo(0, out, 90, st).ok());
  LONGS_EQUAL(1, st.samples);
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, out[0].accel_sensor_mps2[2], 1e-5);  // aligned again
}

TEST(HalMpu6050, EioOnCountRead) {
  Mpu6050Emulator emu("/dev/i2c-1");
  FakeDelay d;
  Mpu6050 chip(emu, d);
  CHECK_TRUE(chip.reset().ok());
  CHECK_TRUE(chip.configure(Mpu6050Config{}).ok());
  emu.fail_transfer(1, EIO);
  ImuSample out[4];
  Mpu6050FifoStatus st;
  const Status s = chip.read_fifo(0, out, 4, st);
  LONGS_EQUAL(EIO, s.err);
  LONGS_EQUAL(0x72, s.reg);
  STRCMP_EQUAL("MPU-6050", s.chip);
}
