// The MPU-6050 family over the real buses through the fake OS seam: one WHO_AM_I table
// (docs/hal.md#register-facts: MPU6050 0x68, MPU6500 0x70, MPU9250 0x71, ICM-20602 0x12), the exact
// spi_ioc_transfer contents (read bit 0x80) for the SPI members and i2c_msg contents for the
// MPU-6050's FIFO read, temperature formulas, and make_chip_source (bus / chip combinations,
// open errors, data-ready selection).
#include <cerrno>
#include <cstdint>
#include <string>
#include <vector>

#include "chip_rig.hpp"
#include "fake_os.hpp"
#include "jumptrack/hal/chip_source.hpp"
#include "jumptrack/hal/i2c_bus.hpp"
#include "jumptrack/hal/icm42688.hpp"
#include "jumptrack/hal/mpu6050.hpp"
#include "jumptrack/hal/spidev_bus.hpp"
#include "jumptrack/core/constants.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::hal;
using jt::hal::test::FakeDelay;
using jt::hal::test::FakeOs;
using jt::hal::test::message;

namespace {
SpiConfig spi_1mhz() {
  SpiConfig c;
  c.device = "/dev/spidev0.0";
  c.mode = 3;
  c.speed_hz = 1000000;
  return c;
}

// Checks one register read message: [reg | 0x80] then `len` bytes, cs held, at 1 MHz.
void check_spi_read(const test::SpiMessage& m, std::uint8_t reg, std::uint32_t len) {
  LONGS_EQUAL(2, m.xfers.size());
  LONGS_EQUAL(1, m.xfers[0].len);
  LONGS_EQUAL(reg | 0x80, m.tx[0][0]);
  LONGS_EQUAL(0, m.xfers[0].cs_change);
  LONGS_EQUAL(0, m.xfers[0].rx_buf);
  LONGS_EQUAL(len, m.xfers[1].len);
  LONGS_EQUAL(0, m.xfers[1].tx_buf);
  LONGS_EQUAL(1000000, m.xfers[1].speed_hz);
  LONGS_EQUAL(8, m.xfers[1].bits_per_word);
}
}  // namespace

TEST_GROUP(HalMpuFamily){};

TEST(HalMpuFamily, WhoAmITable) {
  LONGS_EQUAL(0x68, mpu_variant(ChipKind::kMpu6050)->who_am_i);
  LONGS_EQUAL(0x70, mpu_variant(ChipKind::kMpu6500)->who_am_i);
  LONGS_EQUAL(0x71, mpu_variant(ChipKind::kMpu9250)->who_am_i);
  LONGS_EQUAL(0x12, mpu_variant(ChipKind::kIcm20602)->who_am_i);
  CHECK_TRUE(mpu_variant(ChipKind::kIcm42688) == nullptr);
  CHECK_FALSE(mpu_variant(ChipKind::kMpu6050)->spi);
  CHECK_TRUE(mpu_variant(ChipKind::kMpu9250)->spi);
}

TEST(HalMpuFamily, ProbeOverSpidevForEachSpiMember) {
  const ChipKind chips[] = {ChipKind::kMpu6500, ChipKind::kMpu9250, ChipKind::kIcm20602};
  const std::uint8_t ids[] = {0x70, 0x71, 0x12};
  for (int i = 0; i < 3; ++i) {
    FakeOs os;
    os.rx_bytes = {ids[i]};
    SpidevBus bus(os, spi_1mhz());
    CHECK_TRUE(bus.open().ok());
    FakeDelay d;
    Mpu6050 chip(bus, d, chips[i]);
    CHECK_TRUE(chip.probe().ok());
    LONGS_EQUAL(1, os.spi.size());
    check_spi_read(os.spi[0], 0x75, 1);  // 0xF5 on the wire
  }
}

TEST(HalMpuFamily, WrongIdSaysWhichChipItLooksLike) {
  FakeOs os;
  os.rx_bytes = {0x71};
  SpidevBus bus(os, spi_1mhz());
  CHECK_TRUE(bus.open().ok());
  FakeDelay d;
  Mpu6050 chip(bus, d, ChipKind::kMpu6500);
  const Status s = chip.probe();
  CHECK_TRUE(s.code == ErrorCode::kWrongId);
  STRCMP_EQUAL(
      "WHO_AM_I of /dev/spidev0.0 reads 0x71, expected 0x70 (MPU-6500): check wiring, chip "
      "select and the 'chip' setting; 0x71 is the WHO_AM_I of the MPU-9250",
      message(s).c_str());
}

TEST(HalMpuFamily, Mpu6500FifoReadOverSpiExactTransfers) {
  FakeOs os;
  SpidevBus bus(os, spi_1mhz());
  CHECK_TRUE(bus.open().ok());
  FakeDelay d;
  Mpu6050 chip(bus, d, ChipKind::kMpu6500);
  // INT_STATUS 0, FIFO_COUNT 24 (two packets), 24 FIFO bytes, TEMP_OUT 0.
  os.rx_bytes = {0x00, 0x00, 0x18};
  const std::uint8_t packet[12] = {0x00, 0x00, 0x00, 0x00, 0x08, 0x00,   // accel z 2048
                                   0x00, 0x00, 0x00, 0x00, 0x00, 0x83};  // gyro z 131
  for (int k = 0; k < 2; ++k) os.rx_bytes.insert(os.rx_bytes.end(), packet, packet + 12);
  os.rx_bytes.push_back(0x00);
  os.rx_bytes.push_back(0x00);
  ImuSample out[4];
  Mpu6050FifoStatus st;
  CHECK_TRUE(chip.read_fifo(10000000, out, 4, st).ok());
  LONGS_EQUAL(4, os.spi.size());
  check_spi_read(os.spi[0], 0x3A, 1);   // INT_STATUS
  check_spi_read(os.spi[1], 0x72, 2);   // FIFO_COUNT_H/L
  check_spi_read(os.spi[2], 0x74, 24);  // FIFO_R_W, two 12-byte packets
  check_spi_read(os.spi[3], 0x41, 2);   // TEMP_OUT
  LONGS_EQUAL(2, st.samples);
  // Default configuration: +-16 g = 2048 LSB/g, +-2000 dps = 16.4 LSB/dps
  // (docs/hal.md#register-facts)
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, out[0].accel_sensor_mps2[2], 1e-4);
  DOUBLES_EQUAL(131.0 / 16.4 * jt::kPi / 180.0, out[1].rate_sensor_radps[2], 1e-6);
  DOUBLES_EQUAL(21.0, out[0].temperature_c, 1e-5);  // raw 0: raw / 333.87 + 21 (MPU-6500)
  LONGS_EQUAL(5000000, out[0].time_ns);             // back-dated 5 ms (200 Hz default)
}

TEST(HalMpuFamily, Icm20602HasFourteenBytePacketsWithTemperature) {
  FakeOs os;
  SpidevBus bus(os, spi_1mhz());
  CHECK_TRUE(bus.open().ok());
  FakeDelay d;
  Mpu6050 chip(bus, d, ChipKind::kIcm20602);
  os.rx_bytes = {0x00, 0x00, 0x1C};  // 28 bytes = two 14-byte packets
  const std::uint8_t packet[14] = {0x00, 0x00, 0x00, 0x00, 0x08, 0x00,  // accel z 2048
                                   0x01, 0x47,                          // temperature 327
                                   0x00, 0x00, 0x00, 0x00, 0x00, 0x83};
  for (int k = 0; k < 2; ++k) os.rx_bytes.insert(os.rx_bytes.end(), packet, packet + 14);
  ImuSample out[4];
  Mpu6050FifoStatus st;
  CHECK_TRUE(chip.read_fifo(0, out, 4, st).ok());
  LONGS_EQUAL(3, os.spi.size());  // no TEMP_OUT read: it is in the FIFO
  check_spi_read(os.spi[2], 0x74, 28);
  LONGS_EQUAL(2, st.samples);
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, out[1].accel_sensor_mps2[2], 1e-4);
  DOUBLES_EQUAL(131.0 / 16.4 * jt::kPi / 180.0, out[1].rate_sensor_radps[2], 1e-6);
  DOUBLES_EQUAL(25.0 + 327.0 / 326.8, out[1].temperature_c, 1e-4);
}

TEST(HalMpuFamily, Mpu6050FifoReadOverI2cExactMessages) {
  FakeOs os;
  I2cDevBus bus(os, I2cConfig{"/dev/i2c-1", 0x69});
  CHECK_TRUE(bus.open().ok());
  FakeDelay d;
  Mpu6050 chip(bus, d, ChipKind::kMpu6050);
  os.rx_bytes = {0x00, 0x00, 0x0C};
  for (int k = 0; k < 12; ++k) os.rx_bytes.push_back(k == 4 ? 0x08 : 0x00);
  os.rx_bytes.push_back(0xF1);  // TEMP_OUT -3840: -3840 / 340 + 36.53
  os.rx_bytes.push_back(0x00);
  ImuSample out[2];
  Mpu6050FifoStatus st;
  CHECK_TRUE(chip.read_fifo(0, out, 2, st).ok());
  LONGS_EQUAL(4, os.i2c.size());
  const test::I2cCall& fifo = os.i2c[2];
  LONGS_EQUAL(2, fifo.msgs.size());
  LONGS_EQUAL(0x69, fifo.msgs[0].addr);
  LONGS_EQUAL(0, fifo.msgs[0].flags);
  LONGS_EQUAL(1, fifo.msgs[0].len);
  LONGS_EQUAL(0x74, fifo.written[0][0]);
  LONGS_EQUAL(0x69, fifo.msgs[1].addr);
  LONGS_EQUAL(I2C_M_RD, fifo.msgs[1].flags);
  LONGS_EQUAL(12, fifo.msgs[1].len);
  LONGS_EQUAL(0x41, os.i2c[3].written[0][0]);
  LONGS_EQUAL(2, os.i2c[3].msgs[1].len);
  DOUBLES_EQUAL(-3840.0 / 340.0 + 36.53, out[0].temperature_c, 1e-4);
}

TEST(HalMpuFamily, SpiMembersDisableI2cAndRouteDataReady) {
  jt::sim::Mpu6050Emulator emu("/dev/spidev0.0", jt::sim::MpuModel::kMpu9250);
  FakeDelay d;
  Mpu6050 chip(emu, d, ChipKind::kMpu9250);
  CHECK_TRUE(chip.probe().ok());
  CHECK_TRUE(chip.reset().ok());
  CHECK_TRUE(chip.configure(Mpu6050Config{}, EdgeKind::kFalling).ok());
  LONGS_EQUAL(0x50, emu.reg(0x6A));  // FIFO_EN | I2C_IF_DIS
  LONGS_EQUAL(0x80, emu.reg(0x37));  // INT_PIN_CFG active low for a falling edge
  LONGS_EQUAL(0x01, emu.reg(0x38));
  CHECK_TRUE(chip.verify_configuration().ok());
  emu.power_on_reset();
  const Status s = chip.verify_configuration();
  CHECK_TRUE(s.code == ErrorCode::kChipReset);
  STRCMP_EQUAL("MPU-9250", s.chip);
}

TEST_GROUP(HalChipFactory){};

namespace {
// make_chip_source through the fake OS seam.
struct Factory {
  FakeOs os;
  ChipSourceSeams seams;
  ChipSourceStorage storage;
  Status error;
  Factory() { seams.os = &os; }
  ImuSource* make(const DeviceConfig& c) { return make_chip_source(c, storage, error, seams); }
};

template <std::size_t N>
void set_text(char (&dst)[N], const char* text) {
  std::size_t i = 0;
  for (; i + 1 < N && text[i] != '\0'; ++i) dst[i] = text[i];
  dst[i] = '\0';
}
}  // namespace

TEST(HalChipFactory, UnsupportedCombinationsAreOneClearLine) {
  Factory f;
  DeviceConfig c;
  c.chip = ChipKind::kMpu6050;
  c.bus = BusKind::kSpi;
  CHECK_TRUE(f.make(c) == nullptr);
  STRCMP_EQUAL(
      "MPU-6050 on /dev/spidev0.0 is not supported: the MPU-6050 has no SPI interface: set bus = "
      "\"i2c\" and a /dev/i2c-N path",
      message(f.error).c_str());
  c.chip = ChipKind::kMpu6500;
  c.bus = BusKind::kI2c;
  CHECK_TRUE(f.make(c) == nullptr);
  CHECK_TRUE(f.error.code == ErrorCode::kUnsupported);
  c.chip = ChipKind::kIcm42688;
  c.bus = BusKind::kSpi;
  c.odr_hz = 300;
  CHECK_TRUE(f.make(c) == nullptr);
  STRCMP_EQUAL(
      "ICM-42688-P on /dev/spidev0.0 is not supported: odr_hz must be 100, 200, 500, 1000 or 2000",
      message(f.error).c_str());
  LONGS_EQUAL(0, f.os.ioctl_calls);  // rejected before opening anything
  CHECK_TRUE(f.os.opened_path.empty());
}

TEST(HalChipFactory, OpenErrorOfTheBus) {
  Factory f;
  f.os.open_errno = ENOENT;
  CHECK_TRUE(f.make(DeviceConfig{}) == nullptr);  // ICM-42688-P on /dev/spidev0.0
  STRCMP_EQUAL("open of /dev/spidev0.0 failed: No such file or directory (errno 2)",
               message(f.error).c_str());
}

TEST(HalChipFactory, SpidevAndTimerWhenNoGpioChip) {
  Factory f;
  DeviceConfig c;
  c.spi_mode = 3;
  c.spi_speed_hz = 24000000;
  c.watermark_samples = 10;
  ImuSource* src = f.make(c);
  CHECK_TRUE(src != nullptr);
  STRCMP_EQUAL("/dev/spidev0.0", f.os.opened_path.c_str());
  LONGS_EQUAL(3, f.os.setup[0].value);         // SPI_IOC_WR_MODE
  LONGS_EQUAL(24000000, f.os.setup[2].value);  // SPI_IOC_WR_MAX_SPEED_HZ
  CHECK_TRUE(f.storage.timer.has_value());
  CHECK_FALSE(f.storage.gpiod.has_value());
  LONGS_EQUAL(10000000, f.storage.timer->period_ns());  // watermark 10 at 1 kHz
  STRCMP_EQUAL("ICM-42688-P on /dev/spidev0.0", src->name());
}

TEST(HalChipFactory, I2cMpu6050AndAGpioChipThatDoesNotOpen) {
  Factory f;
  DeviceConfig c;
  c.chip = ChipKind::kMpu6050;
  c.bus = BusKind::kI2c;
  set_text(c.path, "/dev/i2c-1");
  set_text(c.data_ready.gpio_chip, "/dev/nonexistent-gpiochip");
  // The real libgpiod (or its ENOSYS stub): the chip cannot open on a build machine.
  CHECK_TRUE(f.make(c) == nullptr);
  CHECK_TRUE(f.error.op == BusOp::kGpioOpen);
  const std::string m = message(f.error);
  CHECK_TRUE(m.rfind("cannot open /dev/nonexistent-gpiochip: ", 0) == 0);
  CHECK_TRUE(m.find("; check [device.data_ready] gpio_chip") != std::string::npos);
  STRCMP_EQUAL("/dev/i2c-1", f.os.opened_path.c_str());
}

TEST(HalChipFactory, Icm42688OnI2cProbesThroughI2cRdwr) {
  Factory f;
  DeviceConfig c;
  c.bus = BusKind::kI2c;
  c.i2c_address = 0x69;  // AD0 high (docs/hal.md#register-facts)
  set_text(c.path, "/dev/i2c-1");
  ImuSource* src = f.make(c);
  CHECK_TRUE(src != nullptr);
  CHECK_TRUE(f.storage.i2c.has_value());
  STRCMP_EQUAL("ICM-42688-P on /dev/i2c-1", src->name());
  // The same driver over i2c-dev: WHO_AM_I is one combined write-then-read to 0x69.
  f.os.rx_bytes = {0x47};
  FakeDelay d;
  Icm42688 chip(*f.storage.i2c, d);
  CHECK_TRUE(chip.probe().ok());
  LONGS_EQUAL(1, f.os.i2c.size());
  LONGS_EQUAL(0x69, f.os.i2c[0].msgs[0].addr);
  LONGS_EQUAL(0x75, f.os.i2c[0].written[0][0]);  // no read bit on I2C
  LONGS_EQUAL(0x69, f.os.i2c[0].msgs[1].addr);
  LONGS_EQUAL(I2C_M_RD, f.os.i2c[0].msgs[1].flags);
  LONGS_EQUAL(1, f.os.i2c[0].msgs[1].len);
}
