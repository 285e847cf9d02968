// Fake OS seam (tests/fakes in Memfault's layout): records every open / ioctl / close, copies
// the spi_ioc_transfer and i2c_msg arrays (and the bytes they send) at call time, fills read
// buffers from a script, and fails a chosen ioctl with a chosen errno.
// Create it inside a TEST body (not a TEST_GROUP member): CppUTest's leak check runs per test.
#pragma once

#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "jumptrack/hal/os.hpp"

namespace jt::hal::test {

struct SpiMessage {
  std::vector<spi_ioc_transfer> xfers;
  std::vector<std::vector<std::uint8_t>> tx;  ///< bytes of each transfer's tx_buf (empty if 0)
};

struct I2cCall {
  std::vector<i2c_msg> msgs;
  std::vector<std::vector<std::uint8_t>> written;  ///< bytes of each non-read message
};

struct SetupCall {
  unsigned long request;
  std::uint32_t value;
};

class FakeOs final : public Os {
 public:
  // Script
  int open_errno = 0;         ///< open fails with this errno when non-zero
  int fail_ioctl_index = -1;  ///< 0-based ioctl call that fails
  int fail_errno = EIO;
  std::vector<std::uint8_t> rx_bytes;  ///< consumed in order by rx_buf / I2C_M_RD buffers

  // Record
  std::string opened_path;
  int opened_flags = 0;
  int ioctl_calls = 0;
  std::vector<SetupCall> setup;
  std::vector<SpiMessage> spi;
  std::vector<I2cCall> i2c;
  std::vector<int> closed;

  static constexpr int kFd = 7;

  int open(const char* path, int flags) override {
    opened_path = path;
    opened_flags = flags;
    return open_errno != 0 ? -open_errno : kFd;
  }

  int ioctl(int fd, unsigned long request, void* arg) override {
    const int index = ioctl_calls++;
    if (fd != kFd) return -EBADF;
    if (index == fail_ioctl_index) return -fail_errno;
    if (request == SPI_IOC_WR_MODE || request == SPI_IOC_WR_BITS_PER_WORD) {
      setup.push_back({request, *static_cast<std::uint8_t*>(arg)});
      return 0;
    }
    if (request == SPI_IOC_WR_MAX_SPEED_HZ) {
      setup.push_back({request, *static_cast<std::uint32_t*>(arg)});
      return 0;
    }
    if (request == I2C_RDWR) return i2c_rdwr(*static_cast<i2c_rdwr_ioctl_data*>(arg));
    if (_IOC_TYPE(request) == SPI_IOC_MAGIC && _IOC_NR(request) == 0 &&
        _IOC_DIR(request) == _IOC_WRITE) {
      const unsigned n = _IOC_SIZE(request) / sizeof(spi_ioc_transfer);
      return spi_message(static_cast<spi_ioc_transfer*>(arg), n);
    }
    return -ENOTTY;
  }

  int poll(struct pollfd*, unsigned, int) override { return 0; }
  std::int32_t read(int, void*, std::uint32_t) override { return -ENOSYS; }
  int close(int fd) override {
    closed.push_back(fd);
    return 0;
  }

 private:
  void fill(std::uint8_t* dst, std::uint32_t len) {
    for (std::uint32_t i = 0; i < len; ++i) {
      if (rx_pos_ < rx_bytes.size()) {
        dst[i] = rx_bytes[rx_pos_++];
      } else {
        dst[i] = 0xEE;  // "script ran out": visible in a failing assertion
      }
    }
  }

  int spi_message(spi_ioc_transfer* xfers, unsigned n) {
    SpiMessage m;
    int total = 0;
    for (unsigned i = 0; i < n; ++i) {
      const spi_ioc_transfer& x = xfers[i];
      m.xfers.push_back(x);
      std::vector<std::uint8_t> tx;
      if (x.tx_buf != 0) {
        const auto* p =
            reinterpret_cast<const std::uint8_t*>(static_cast<std::uintptr_t>(x.tx_buf));
        tx.assign(p, p + x.len);
      }
      m.tx.push_back(tx);
      if (x.rx_buf != 0) {
        fill(reinterpret_cast<std::uint8_t*>(static_cast<std::uintptr_t>(x.rx_buf)), x.len);
      }
      total += static_cast<int>(x.len);
    }
    spi.push_back(m);
    return total;
  }

  int i2c_rdwr(const i2c_rdwr_ioctl_data& d) {
    I2cCall c;
    for (std::uint32_t i = 0; i < d.nmsgs; ++i) {
      const i2c_msg& msg = d.msgs[i];
      c.msgs.push_back(msg);
      if ((msg.flags & I2C_M_RD) != 0) {
        c.written.emplace_back();
        fill(msg.buf, msg.len);
      } else {
        c.written.emplace_back(msg.buf, msg.buf + msg.len);
      }
    }
    i2c.push_back(c);
    return static_cast<int>(d.nmsgs);
  }

  std::size_t rx_pos_ = 0;
};

}  // namespace jt::hal::test
