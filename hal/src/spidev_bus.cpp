#include "jumptrack/hal/spidev_bus.hpp"

#include <fcntl.h>
#include <linux/spi/spidev.h>
#include <sys/ioctl.h>

#include <cerrno>
#include <cstdint>

namespace jt::hal {

namespace {
// spi_ioc_transfer holds buffers as __u64 (docs/hal.md#linux-bus-apis): go through uintptr_t so the
// 32-bit armhf build does not narrow.
__u64 buf_ptr(const void* p) { return static_cast<__u64>(reinterpret_cast<std::uintptr_t>(p)); }
}  // namespace

SpidevBus::SpidevBus(Os& os, const SpiConfig& config) : os_(os), config_(config) {
  copy_device_path(device_, config.device);
}

SpidevBus::~SpidevBus() { close(); }

Status SpidevBus::fail(BusOp op, int err, std::uint8_t reg) const {
  return make_error(err == EINVAL && op != BusOp::kOpen && op != BusOp::kSetup
                        ? ErrorCode::kInvalidArgument
                        : ErrorCode::kOs,
                    op, err, reg, device_);
}

Status SpidevBus::open() {
  close();
  if (config_.dummy_bytes > kMaxDummyBytes) return fail(BusOp::kSetup, EINVAL, 0);
  const int fd = os_.open(device_, O_RDWR);
  if (fd < 0) return make_error(ErrorCode::kOs, BusOp::kOpen, -fd, 0, device_);
  fd_ = fd;
  std::uint8_t mode = config_.mode;
  std::uint8_t bits = config_.bits_per_word;
  std::uint32_t speed = config_.speed_hz;
  int r = os_.ioctl(fd_, SPI_IOC_WR_MODE, &mode);
  if (r >= 0) r = os_.ioctl(fd_, SPI_IOC_WR_BITS_PER_WORD, &bits);
  if (r >= 0) r = os_.ioctl(fd_, SPI_IOC_WR_MAX_SPEED_HZ, &speed);
  if (r < 0) {
    close();
    return make_error(ErrorCode::kOs, BusOp::kSetup, -r, 0, device_);
  }
  return Status::success();
}

void SpidevBus::close() {
  if (fd_ >= 0) os_.close(fd_);
  fd_ = -1;
}

Status SpidevBus::read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) {
  if (fd_ < 0) return fail(BusOp::kRead, EBADF, reg);
  if (data == nullptr || len == 0 ||
      1u + config_.dummy_bytes + static_cast<std::uint32_t>(len) > kMaxMessageBytes ||
      (reg & config_.read_flag) != 0) {
    return fail(BusOp::kRead, EINVAL, reg);
  }
  std::uint8_t tx[1 + kMaxDummyBytes] = {};
  tx[0] = static_cast<std::uint8_t>(reg | config_.read_flag);
  spi_ioc_transfer xfer[2] = {};
  xfer[0].tx_buf = buf_ptr(tx);
  xfer[0].len = 1u + config_.dummy_bytes;
  xfer[0].speed_hz = config_.speed_hz;
  xfer[0].bits_per_word = config_.bits_per_word;
  xfer[0].cs_change = 0;  // keep chip select asserted into the read transfer
  xfer[1].rx_buf = buf_ptr(data);
  xfer[1].len = len;
  xfer[1].speed_hz = config_.speed_hz;
  xfer[1].bits_per_word = config_.bits_per_word;
  const int r = os_.ioctl(fd_, SPI_IOC_MESSAGE(2), xfer);
  if (r < 0) return fail(BusOp::kRead, -r, reg);
  return Status::success();
}

Status SpidevBus::write(std::uint8_t reg, std::uint8_t value) {
  if (fd_ < 0) return fail(BusOp::kWrite, EBADF, reg);
  if ((reg & config_.read_flag) != 0) return fail(BusOp::kWrite, EINVAL, reg);
  std::uint8_t tx[2] = {reg, value};
  spi_ioc_transfer xfer = {};
  xfer.tx_buf = buf_ptr(tx);
  xfer.len = 2;
  xfer.speed_hz = config_.speed_hz;
  xfer.bits_per_word = config_.bits_per_word;
  const int r = os_.ioctl(fd_, SPI_IOC_MESSAGE(1), &xfer);
  if (r < 0) return fail(BusOp::kWrite, -r, reg);
  return Status::success();
}

}  // namespace jt::hal
