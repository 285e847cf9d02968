// The Linux buses through the fake OS seam: the exact spi_ioc_transfer / i2c_msg contents
// (docs/hal.md#linux-bus-apis), the setup ioctls, and errno / register / device path in failures.
#include <fcntl.h>

#include <cerrno>
#include <cstdint>
#include <string>

#include "fake_os.hpp"
#include "hal_test_util.hpp"
#include "jumptrack/hal/i2c_bus.hpp"
#include "jumptrack/hal/spidev_bus.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::hal;
using jt::hal::test::FakeOs;

namespace {
using jt::hal::test::message;
std::uintptr_t ptr(__u64 p) { return static_cast<std::uintptr_t>(p); }
std::uintptr_t ptr(const void* p) { return reinterpret_cast<std::uintptr_t>(p); }
}  // namespace

TEST_GROUP(HalSpidev){};

TEST(HalSpidev, OpenSetsModeBitsAndSpeed) {
  FakeOs os;
  SpiConfig c;
  c.device = "/dev/spidev0.0";
  c.mode = SPI_MODE_3;
  c.speed_hz = 24000000;
  SpidevBus bus(os, c);
  CHECK_TRUE(bus.open().ok());
  STRCMP_EQUAL("/dev/spidev0.0", os.opened_path.c_str());
  CHECK_EQUAL(O_RDWR, os.opened_flags & O_ACCMODE);
  LONGS_EQUAL(3, os.setup.size());
  CHECK_EQUAL(SPI_IOC_WR_MODE, os.setup[0].request);
  LONGS_EQUAL(3, os.setup[0].value);
  CHECK_EQUAL(SPI_IOC_WR_BITS_PER_WORD, os.setup[1].request);
  LONGS_EQUAL(8, os.setup[1].value);
  CHECK_EQUAL(SPI_IOC_WR_MAX_SPEED_HZ, os.setup[2].request);
  LONGS_EQUAL(24000000, os.setup[2].value);
}

TEST(HalSpidev, ReadIsOneMessageOfWriteThenReadTransfers) {
  FakeOs os;
  os.rx_bytes = {0x01, 0x02, 0x03, 0x04, 0x05, 0x06};
  SpiConfig c;
  c.speed_hz = 10000000;
  SpidevBus bus(os, c);
  CHECK_TRUE(bus.open().ok());
  std::uint8_t data[6] = {};
  CHECK_TRUE(bus.read(0x1F, data, 6).ok());
  LONGS_EQUAL(1, os.spi.size());
  const auto& m = os.spi[0];
  LONGS_EQUAL(2, m.xfers.size());
  // transfer 0: register with the read bit 0x80, no receive buffer
  LONGS_EQUAL(1, m.xfers[0].len);
  LONGS_EQUAL(1, m.tx[0].size());
  LONGS_EQUAL(0x9F, m.tx[0][0]);
  CHECK_EQUAL(0u, m.xfers[0].rx_buf);
  LONGS_EQUAL(10000000, m.xfers[0].speed_hz);
  LONGS_EQUAL(8, m.xfers[0].bits_per_word);
  LONGS_EQUAL(0, m.xfers[0].cs_change);
  // transfer 1: 6 bytes straight into the caller's buffer, nothing sent
  LONGS_EQUAL(6, m.xfers[1].len);
  CHECK_EQUAL(0u, m.xfers[1].tx_buf);
  CHECK_EQUAL(ptr(data), ptr(m.xfers[1].rx_buf));
  LONGS_EQUAL(10000000, m.xfers[1].speed_hz);
  LONGS_EQUAL(8, m.xfers[1].bits_per_word);
  for (int i = 0; i < 6; ++i) LONGS_EQUAL(i + 1, data[i]);
}

TEST(HalSpidev, DummyBytesFollowTheRegisterOnReads) {
  FakeOs os;
  os.rx_bytes = {0xAB};
  SpiConfig c;
  c.dummy_bytes = 1;
  SpidevBus bus(os, c);
  CHECK_TRUE(bus.open().ok());
  std::uint8_t v = 0;
  CHECK_TRUE(bus.read(0x12, &v, 1).ok());
  const auto& m = os.spi[0];
  LONGS_EQUAL(2, m.xfers[0].len);
  LONGS_EQUAL(0x92, m.tx[0][0]);
  LONGS_EQUAL(0x00, m.tx[0][1]);
  LONGS_EQUAL(1, m.xfers[1].len);
  LONGS_EQUAL(0xAB, v);
}

TEST(HalSpidev, WriteIsOneTransferOfRegisterAndValue) {
  FakeOs os;
  SpidevBus bus(os, SpiConfig{});
  CHECK_TRUE(bus.open().ok());
  CHECK_TRUE(bus.write(0x11, 0x01).ok());
  LONGS_EQUAL(1, os.spi.size());
  const auto& m = os.spi[0];
  LONGS_EQUAL(1, m.xfers.size());
  LONGS_EQUAL(2, m.xfers[0].len);
  LONGS_EQUAL(0x11, m.tx[0][0]);  // read bit clear
  LONGS_EQUAL(0x01, m.tx[0][1]);
  CHECK_EQUAL(0u, m.xfers[0].rx_buf);
}

TEST(HalSpidev, RegisterWithTheReadBitIsRejected) {
  FakeOs os;
  SpidevBus bus(os, SpiConfig{});
  CHECK_TRUE(bus.open().ok());
  const Status s = bus.write(0x80, 0);
  CHECK_TRUE(s.code == ErrorCode::kInvalidArgument);
  LONGS_EQUAL(EINVAL, s.err);
  LONGS_EQUAL(0, os.spi.size());
}

TEST(HalSpidev, EioOnTransferKeepsErrnoRegisterAndDevice) {
  FakeOs os;
  os.fail_ioctl_index = 3;  // after the three setup ioctls
  SpiConfig c;
  c.device = "/dev/spidev0.1";
  SpidevBus bus(os, c);
  CHECK_TRUE(bus.open().ok());
  std::uint8_t d[2];
  const Status s = bus.read(0x2E, d, 2);
  CHECK_FALSE(s.ok());
  CHECK_TRUE(s.code == ErrorCode::kOs);
  CHECK_TRUE(s.op == BusOp::kRead);
  LONGS_EQUAL(EIO, s.err);
  LONGS_EQUAL(0x2E, s.reg);
  STRCMP_EQUAL("/dev/spidev0.1", s.device);
  STRCMP_EQUAL("read of register 0x2E on /dev/spidev0.1 failed: Input/output error (errno 5)",
               message(s).c_str());
}

TEST(HalSpidev, OpenAndSetupFailuresNameTheDevice) {
  FakeOs os;
  os.open_errno = ENOENT;
  SpidevBus bus(os, SpiConfig{});
  Status s = bus.open();
  CHECK_TRUE(s.op == BusOp::kOpen);
  LONGS_EQUAL(ENOENT, s.err);
  STRCMP_EQUAL("open of /dev/spidev0.0 failed: No such file or directory (errno 2)",
               message(s).c_str());
  CHECK_FALSE(bus.is_open());

  FakeOs os2;
  os2.fail_ioctl_index = 2;  // max speed
  os2.fail_errno = EINVAL;
  SpidevBus bus2(os2, SpiConfig{});
  s = bus2.open();
  CHECK_TRUE(s.op == BusOp::kSetup);
  LONGS_EQUAL(EINVAL, s.err);
  CHECK_FALSE(bus2.is_open());
  LONGS_EQUAL(1, os2.closed.size());  // the fd is not leaked
}

TEST_GROUP(HalI2c){};

TEST(HalI2c, ReadIsOneCombinedRdwrOfTwoMessages) {
  FakeOs os;
  os.rx_bytes = {0x68};
  I2cConfig c;
  c.device = "/dev/i2c-1";
  c.address = 0x69;
  I2cDevBus bus(os, c);
  CHECK_TRUE(bus.open().ok());
  std::uint8_t v = 0;
  CHECK_TRUE(bus.read(0x75, &v, 1).ok());
  LONGS_EQUAL(1, os.i2c.size());
  const auto& call = os.i2c[0];
  LONGS_EQUAL(2, call.msgs.size());
  LONGS_EQUAL(0x69, call.msgs[0].addr);
  LONGS_EQUAL(0, call.msgs[0].flags);
  LONGS_EQUAL(1, call.msgs[0].len);
  LONGS_EQUAL(1, call.written[0].size());
  LONGS_EQUAL(0x75, call.written[0][0]);
  LONGS_EQUAL(0x69, call.msgs[1].addr);
  LONGS_EQUAL(I2C_M_RD, call.msgs[1].flags);
  LONGS_EQUAL(1, call.msgs[1].len);
  CHECK_EQUAL(ptr(&v), ptr(call.msgs[1].buf));
  LONGS_EQUAL(0x68, v);
  LONGS_EQUAL(0, os.setup.size());  // the address travels in each message, no I2C_SLAVE
}

TEST(HalI2c, BurstReadLength) {
  FakeOs os;
  os.rx_bytes = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14};
  I2cDevBus bus(os, I2cConfig{});
  CHECK_TRUE(bus.open().ok());
  std::uint8_t d[14] = {};
  CHECK_TRUE(bus.read(0x3B, d, 14).ok());
  LONGS_EQUAL(14, os.i2c[0].msgs[1].len);
  LONGS_EQUAL(0x68, os.i2c[0].msgs[1].addr);
  LONGS_EQUAL(14, d[13]);
}

TEST(HalI2c, WriteIsOneMessageOfRegisterAndValue) {
  FakeOs os;
  I2cDevBus bus(os, I2cConfig{});
  CHECK_TRUE(bus.open().ok());
  CHECK_TRUE(bus.write(0x6B, 0x80).ok());
  const auto& call = os.i2c[0];
  LONGS_EQUAL(1, call.msgs.size());
  LONGS_EQUAL(0x68, call.msgs[0].addr);
  LONGS_EQUAL(0, call.msgs[0].flags);
  LONGS_EQUAL(2, call.msgs[0].len);
  LONGS_EQUAL(0x6B, call.written[0][0]);
  LONGS_EQUAL(0x80, call.written[0][1]);
}

TEST(HalI2c, EioKeepsErrnoRegisterAndDevice) {
  FakeOs os;
  os.fail_ioctl_index = 0;
  I2cDevBus bus(os, I2cConfig{});
  CHECK_TRUE(bus.open().ok());
  const Status s = bus.write(0x6B, 0x01);
  CHECK_TRUE(s.op == BusOp::kWrite);
  LONGS_EQUAL(EIO, s.err);
  LONGS_EQUAL(0x6B, s.reg);
  STRCMP_EQUAL("write of register 0x6B on /dev/i2c-1 failed: Input/output error (errno 5)",
               message(s).c_str());
}
