// The ICM-42688-P driver against the host_sim register-level emulator: probe, reset,
// configure (register values), FIFO parse and scale factors against docs/hal.md#register-facts
// (2048 LSB/g at +-16 g, 16.384 LSB/dps at +-2000 dps, doubling per range step), temperature,
// back-dated timestamps, overflow / bad header / invalid-sample detection, injected faults.
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <string>

#include "fake_os.hpp"
#include "hal_test_util.hpp"
#include "jumptrack/hal/icm42688.hpp"
#include "jumptrack/hal/spidev_bus.hpp"
#include "jumptrack/host_sim/icm42688_emulator.hpp"
#include "jumptrack/core/constants.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::hal;
using namespace jt::hal::test;
using jt::sim::Icm42688Emulator;

namespace {
void push(Icm42688Emulator& emu, double ax, double ay, double az, double gx, double gy, double gz,
          double temp_c = 25.0) {
  const double a[3] = {ax, ay, az};
  const double g[3] = {gx, gy, gz};
  emu.push_sample(a, g, temp_c);
}

// Raw big-endian accel/gyro words of the next FIFO packet, read straight from the emulator.
void next_packet_raw(Icm42688Emulator& emu, std::int16_t raw[6], std::uint8_t& header) {
  std::uint8_t p[16];
  CHECK_TRUE(emu.read(0x30, p, 16).ok());
  header = p[0];
  for (int i = 0; i < 6; ++i) {
    raw[i] =
        static_cast<std::int16_t>(static_cast<std::uint16_t>((p[1 + 2 * i] << 8) | p[2 + 2 * i]));
  }
}
}  // namespace

TEST_GROUP(HalIcm42688Probe){};

TEST(HalIcm42688Probe, AcceptsWhoAmI0x47) {
  Icm42688Emulator emu("/dev/spidev0.0");
  FakeDelay d;
  Icm42688 chip(emu, d);
  CHECK_TRUE(chip.probe().ok());
}

TEST(HalIcm42688Probe, OverSpidevReadsRegister0x75WithTheReadBit) {
  test::FakeOs os;
  os.rx_bytes = {0x47};
  SpidevBus bus(os, SpiConfig{});
  CHECK_TRUE(bus.open().ok());
  FakeDelay d;
  Icm42688 chip(bus, d);
  CHECK_TRUE(chip.probe().ok());
  LONGS_EQUAL(1, os.spi.size());
  LONGS_EQUAL(0xF5, os.spi[0].tx[0][0]);  // 0x75 | 0x80
  LONGS_EQUAL(1, os.spi[0].xfers[1].len);
}

TEST(HalIcm42688Probe, WrongWhoAmIGivesTheOneLineMessage) {
  Icm42688Emulator emu("/dev/spidev0.0");
  emu.set_who_am_i(0x12);
  FakeDelay d;
  Icm42688 chip(emu, d);
  const Status s = chip.probe();
  CHECK_TRUE(s.code == ErrorCode::kWrongId);
  LONGS_EQUAL(0x12, s.actual);
  LONGS_EQUAL(0x47, s.expected);
  LONGS_EQUAL(0x75, s.reg);
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/spidev0.0 reads 0x12, expected 0x47 (ICM-42688-P): check wiring, chip "
      "select and the 'chip' setting; 0x12 is the WHO_AM_I of the ICM-20602",
      message(s).c_str());
}

TEST(HalIcm42688Probe, AllFFIsDisconnected) {
  Icm42688Emulator emu("/dev/spidev0.0");
  emu.set_disconnected(true);
  FakeDelay d;
  Icm42688 chip(emu, d);
  const Status s = chip.probe();
  CHECK_TRUE(s.code == ErrorCode::kDisconnected);
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/spidev0.0 reads 0xFF, expected 0x47 (ICM-42688-P): no chip answers (bus "
      "line floating high): check power, wiring and the device path",
      message(s).c_str());
}

TEST(HalIcm42688Probe, EioKeepsErrnoRegisterDeviceAndChip) {
  Icm42688Emulator emu("/dev/spidev0.0");
  emu.fail_transfer(0, EIO);
  FakeDelay d;
  Icm42688 chip(emu, d);
  const Status s = chip.probe();
  CHECK_TRUE(s.code == ErrorCode::kOs);
  LONGS_EQUAL(EIO, s.err);
  LONGS_EQUAL(0x75, s.reg);
  STRCMP_EQUAL("ICM-42688-P", s.chip);
  STRCMP_EQUAL("read of register 0x75 on /dev/spidev0.0 failed: Input/output error (errno 5)",
               message(s).c_str());
}

TEST_GROUP(HalIcm42688Config){};

TEST(HalIcm42688Config, ResetWaitsAndClearsAsyncReset) {
  Icm42688Emulator emu;
  FakeDelay d;
  Icm42688 chip(emu, d);
  const int before = emu.resets();
  CHECK_TRUE(chip.reset().ok());
  LONGS_EQUAL(before + 1, emu.resets());
  CHECK_TRUE(d.total_us >= 1000);           // docs/hal.md#register-facts: wait 1 ms
  LONGS_EQUAL(0x00, emu.reg(0x64) & 0x10);  // INT_CONFIG1 ASYNC_RESET cleared
}

TEST(HalIcm42688Config, DefaultConfigRegisters) {
  Icm42688Emulator emu;
  FakeDelay d;
  Icm42688 chip(emu, d);
  CHECK_TRUE(chip.reset().ok());
  CHECK_TRUE(chip.configure(Icm42688Config{}).ok());
  LONGS_EQUAL(0x06, emu.reg(0x4F));  // +-2000 dps (0 << 5) | 1 kHz (6)
  LONGS_EQUAL(0x06, emu.reg(0x50));  // +-16 g | 1 kHz
  LONGS_EQUAL(0x40, emu.reg(0x16));  // stream mode
  LONGS_EQUAL(0x07, emu.reg(0x5F));  // accel, gyro, temperature into the FIFO
  LONGS_EQUAL(64, emu.reg(0x60));    // watermark 4 packets = 64 bytes, little-endian
  LONGS_EQUAL(0, emu.reg(0x61));
  LONGS_EQUAL(0x0F, emu.reg(0x4E));  // gyro and accel low-noise
  DOUBLES_EQUAL(2048.0, chip.accel_lsb_per_g(), 0.0);
  DOUBLES_EQUAL(16.384, chip.gyro_lsb_per_dps(), 1e-6);
  LONGS_EQUAL(1000000, chip.period_ns());
}

TEST(HalIcm42688Config, SmallRangesAndLargeWatermark) {
  Icm42688Emulator emu;
  FakeDelay d;
  Icm42688 chip(emu, d);
  CHECK_TRUE(chip.reset().ok());
  Icm42688Config c;
  c.accel_range = Icm42688AccelRange::k2g;
  c.gyro_range = Icm42688GyroRange::k250dps;
  c.odr = Icm42688Odr::k200Hz;
  c.watermark_packets = 20;  // 320 bytes = 0x140
  CHECK_TRUE(chip.configure(c).ok());
  LONGS_EQUAL(0x67, emu.reg(0x4F));  // (3 << 5) | 7
  LONGS_EQUAL(0x67, emu.reg(0x50));
  LONGS_EQUAL(0x40, emu.reg(0x60));
  LONGS_EQUAL(0x01, emu.reg(0x61));
  DOUBLES_EQUAL(16384.0, chip.accel_lsb_per_g(), 0.0);
  DOUBLES_EQUAL(131.072, chip.gyro_lsb_per_dps(), 1e-4);
  LONGS_EQUAL(5000000, chip.period_ns());
}

TEST(HalIcm42688Config, RejectsBadWatermark) {
  Icm42688Emulator emu;
  FakeDelay d;
  Icm42688 chip(emu, d);
  Icm42688Config c;
  c.watermark_packets = 129;
  const Status s = chip.configure(c);
  CHECK_TRUE(s.code == ErrorCode::kInvalidArgument);
}

TEST(HalIcm42688Config, EioDuringConfigureNamesTheRegister) {
  Icm42688Emulator emu("/dev/spidev0.0");
  FakeDelay d;
  Icm42688 chip(emu, d);
  emu.fail_transfer(2, EIO);  // write 0x4F, read back 0x4F, write 0x50 <- fails
  const Status s = chip.configure(Icm42688Config{});
  LONGS_EQUAL(EIO, s.err);
  LONGS_EQUAL(0x50, s.reg);
  CHECK_TRUE(s.op == BusOp::kWrite);
}

TEST(HalIcm42688Config, DisconnectedChipFailsReset) {
  Icm42688Emulator emu("/dev/spidev0.0");
  emu.set_disconnected(true);
  FakeDelay d;
  Icm42688 chip(emu, d);
  // 0xFF has RESET_DONE set, so the stuck-high bus is caught by the read-back of INT_CONFIG1
  const Status s = chip.reset();
  CHECK_FALSE(s.ok());
  CHECK_TRUE(s.code == ErrorCode::kConfigMismatch);
  LONGS_EQUAL(0x64, s.reg);
  LONGS_EQUAL(0xFF, s.actual);
}

TEST_GROUP(HalIcm42688Fifo) {
  Icm42688Emulator* emu = nullptr;
  FakeDelay* delay = nullptr;
  Icm42688* chip = nullptr;
  void setup() override {
    emu = new Icm42688Emulator("/dev/spidev0.0");
    delay = new FakeDelay;
    chip = new Icm42688(*emu, *delay);
  }
  void teardown() override {
    delete chip;
    delete delay;
    delete emu;
  }
  void start(const Icm42688Config& c = Icm42688Config{}) {
    CHECK_TRUE(chip->probe().ok());
    CHECK_TRUE(chip->reset().ok());
    CHECK_TRUE(chip->configure(c).ok());
  }
};

TEST(HalIcm42688Fifo, PacketFormatAndScaleAtLargestRanges) {
  start();
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 100.0 * jt::kPi / 180.0, 0.0,
       -2000.0 * jt::kPi / 180.0);
  std::int16_t raw[6];
  std::uint8_t h = 0;
  next_packet_raw(*emu, raw, h);
  LONGS_EQUAL(0x68, h);
  LONGS_EQUAL(0, raw[0]);
  LONGS_EQUAL(2048, raw[2]);    // 1 g at +-16 g
  LONGS_EQUAL(1638, raw[3]);    // 100 dps * 16.384 = 1638.4
  LONGS_EQUAL(-32767, raw[5]);  // -2000 dps clamps: -32768 is the invalid marker
}

TEST(HalIcm42688Fifo, ConvertsToSiWithUpReadingPlusG) {
  start();
  push(*emu, 0.5 * jt::kStandardGravity_mps2, -0.25 * jt::kStandardGravity_mps2,
       jt::kStandardGravity_mps2, 100.0 * jt::kPi / 180.0, -10.0 * jt::kPi / 180.0, 0.0, 35.0);
  ImuSample out[4];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(5000000, out, 4, st).ok());
  LONGS_EQUAL(1, st.samples);
  LONGS_EQUAL(16, st.fifo_bytes);
  CHECK_FALSE(st.overflow);
  const double lsb_mps2 = jt::kStandardGravity_mps2 / 2048.0;
  DOUBLES_EQUAL(0.5 * jt::kStandardGravity_mps2, out[0].accel_sensor_mps2[0], lsb_mps2);
  DOUBLES_EQUAL(-0.25 * jt::kStandardGravity_mps2, out[0].accel_sensor_mps2[1], lsb_mps2);
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, out[0].accel_sensor_mps2[2],
                1e-5);  // 2048 counts exactly
  const double lsb_radps = jt::kPi / 180.0 / 16.384;
  DOUBLES_EQUAL(100.0 * jt::kPi / 180.0, out[0].rate_sensor_radps[0], lsb_radps);
  DOUBLES_EQUAL(1638.0 * lsb_radps, out[0].rate_sensor_radps[0], 1e-6);
  DOUBLES_EQUAL(-10.0 * jt::kPi / 180.0, out[0].rate_sensor_radps[1], lsb_radps);
  CHECK_TRUE(out[0].has_temperature);
  DOUBLES_EQUAL(25.0 + 21.0 / 2.07, out[0].temperature_c, 1e-4);  // round(10 * 2.07) = 21
  LONGS_EQUAL(5000000, out[0].time_ns);
  LONGS_EQUAL(kFlagNone, out[0].flags);
}

TEST(HalIcm42688Fifo, SmallestRangesScale) {
  Icm42688Config c;
  c.accel_range = Icm42688AccelRange::k2g;
  c.gyro_range = Icm42688GyroRange::k250dps;
  start(c);
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 10.0 * jt::kPi / 180.0);
  std::int16_t raw[6];
  std::uint8_t h = 0;
  next_packet_raw(*emu, raw, h);
  LONGS_EQUAL(16384, raw[2]);  // 1 g at +-2 g
  LONGS_EQUAL(1311, raw[5]);   // 10 dps * 131.072 = 1310.72
  push(*emu, 0.0, 0.0, -jt::kStandardGravity_mps2, 0.0, 0.0, 10.0 * jt::kPi / 180.0);
  ImuSample out[1];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(0, out, 1, st).ok());
  DOUBLES_EQUAL(-jt::kStandardGravity_mps2, out[0].accel_sensor_mps2[2], 1e-5);
  DOUBLES_EQUAL(10.0 * jt::kPi / 180.0, out[0].rate_sensor_radps[2], jt::kPi / 180.0 / 131.072);
}

TEST(HalIcm42688Fifo, BatchIsBackDatedByThePeriod) {
  start();
  for (int i = 0; i < 5; ++i) push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2 * i, 0.0, 0.0, 0.0);
  ImuSample out[8];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(100000000, out, 8, st).ok());
  LONGS_EQUAL(5, st.samples);
  for (int i = 0; i < 5; ++i) {
    LONGS_EQUAL(100000000 - (4 - i) * 1000000, out[i].time_ns);
    DOUBLES_EQUAL(jt::kStandardGravity_mps2 * i, out[i].accel_sensor_mps2[2], 1e-4);
  }
  LONGS_EQUAL(0, emu->fifo_bytes());
}

TEST(HalIcm42688Fifo, SmallOutputArrayLeavesTheRestInTheFifo) {
  start();
  for (int i = 0; i < 5; ++i) push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2 * i, 0.0, 0.0, 0.0);
  ImuSample out[2];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(100000000, out, 2, st).ok());
  LONGS_EQUAL(2, st.samples);
  CHECK_TRUE(st.more_pending);
  LONGS_EQUAL(100000000 - 4 * 1000000, out[0].time_ns);  // oldest of the five
  LONGS_EQUAL(3 * 16, emu->fifo_bytes());
}

TEST(HalIcm42688Fifo, SaturationFlags) {
  start();
  push(*emu, 20.0 * jt::kStandardGravity_mps2, 0.0, -20.0 * jt::kStandardGravity_mps2, 0.0,
       3000.0 * jt::kPi / 180.0, 0.0);
  ImuSample out[1];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(0, out, 1, st).ok());
  LONGS_EQUAL(kFlagSaturatedAccelX | kFlagSaturatedAccelZ | kFlagSaturatedRateY, out[0].flags);
}

TEST(HalIcm42688Fifo, OverflowIsReportedAndTheNextSampleFlagged) {
  start();
  for (int i = 0; i < 130; ++i) push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  LONGS_EQUAL(2, emu->lost_packets());  // 2048 bytes hold 128 packets
  ImuSample out[128];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(0, out, 128, st).ok());
  CHECK_TRUE(st.overflow);
  LONGS_EQUAL(2048, st.fifo_bytes);
  LONGS_EQUAL(128, st.samples);
  LONGS_EQUAL(0, out[0].flags & kFlagGapBefore);
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  CHECK_TRUE(chip->read_fifo(0, out, 128, st).ok());
  CHECK_FALSE(st.overflow);
  LONGS_EQUAL(2, st.samples);
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
  LONGS_EQUAL(0, out[1].flags & kFlagGapBefore);
}

TEST(HalIcm42688Fifo, BadHeaderDropsTheBatchFlushesAndFlagsTheGap) {
  start();
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  std::uint8_t junk[16] = {0x10};  // 20-bit packet header, not what was configured
  emu->push_raw_fifo(junk, 16);
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  ImuSample out[8];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(0, out, 8, st).ok());
  LONGS_EQUAL(1, st.bad_headers);
  LONGS_EQUAL(1, st.samples);
  LONGS_EQUAL(0, emu->fifo_bytes());  // flushed to resynchronise
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  CHECK_TRUE(chip->read_fifo(0, out, 8, st).ok());
  LONGS_EQUAL(1, st.samples);
  LONGS_EQUAL(kFlagGapBefore, out[0].flags & kFlagGapBefore);
}

TEST(HalIcm42688Fifo, InvalidSamplesAreDroppedAndCounted) {
  start();
  emu->push_invalid_sample();  // start-up: not a gap
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  emu->push_invalid_sample();  // mid-run: a gap
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  ImuSample out[8];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(0, out, 8, st).ok());
  LONGS_EQUAL(2, st.invalid_samples);
  LONGS_EQUAL(2, st.samples);
  LONGS_EQUAL(0, out[0].flags & kFlagGapBefore);
  LONGS_EQUAL(kFlagGapBefore, out[1].flags & kFlagGapBefore);
}

TEST(HalIcm42688Fifo, EioOnFifoDataRead) {
  start();
  push(*emu, 0.0, 0.0, jt::kStandardGravity_mps2, 0.0, 0.0, 0.0);
  emu->fail_transfer(1, EIO);  // status/count burst succeeds, FIFO_DATA read fails
  ImuSample out[8];
  FifoReadStatus st;
  const Status s = chip->read_fifo(0, out, 8, st);
  LONGS_EQUAL(EIO, s.err);
  LONGS_EQUAL(0x30, s.reg);
  STRCMP_EQUAL("read of register 0x30 on /dev/spidev0.0 failed: Input/output error (errno 5)",
               message(s).c_str());
}

TEST(HalIcm42688Fifo, EmptyFifoGivesNoSamples) {
  start();
  ImuSample out[8];
  FifoReadStatus st;
  CHECK_TRUE(chip->read_fifo(0, out, 8, st).ok());
  LONGS_EQUAL(0, st.samples);
  LONGS_EQUAL(0, st.fifo_bytes);
}
