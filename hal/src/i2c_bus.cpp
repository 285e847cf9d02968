#include "jumptrack/hal/i2c_bus.hpp"

#include <fcntl.h>
#include <linux/i2c-dev.h>
#include <linux/i2c.h>
#include <sys/ioctl.h>

#include <cerrno>

namespace jt::hal {

I2cDevBus::I2cDevBus(Os& os, const I2cConfig& config) : os_(os), config_(config) {
  copy_device_path(device_, config.device);
}

I2cDevBus::~I2cDevBus() { close(); }

Status I2cDevBus::fail(BusOp op, int err, std::uint8_t reg) const {
  return make_error(err == EINVAL ? ErrorCode::kInvalidArgument : ErrorCode::kOs, op, err, reg,
                    device_);
}

Status I2cDevBus::open() {
  close();
  if (config_.address > 0x7F) return make_error(ErrorCode::kOs, BusOp::kSetup, EINVAL, 0, device_);
  const int fd = os_.open(device_, O_RDWR);
  if (fd < 0) return make_error(ErrorCode::kOs, BusOp::kOpen, -fd, 0, device_);
  fd_ = fd;
  return Status::success();
}

void I2cDevBus::close() {
  if (fd_ >= 0) os_.close(fd_);
  fd_ = -1;
}

Status I2cDevBus::read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) {
  if (fd_ < 0) return fail(BusOp::kRead, EBADF, reg);
  if (data == nullptr || len == 0) return fail(BusOp::kRead, EINVAL, reg);
  std::uint8_t reg_buf = reg;
  i2c_msg msgs[2] = {};
  msgs[0].addr = config_.address;
  msgs[0].flags = 0;
  msgs[0].len = 1;
  msgs[0].buf = &reg_buf;
  msgs[1].addr = config_.address;
  msgs[1].flags = I2C_M_RD;
  msgs[1].len = len;
  msgs[1].buf = data;
  i2c_rdwr_ioctl_data rdwr = {msgs, 2};
  const int r = os_.ioctl(fd_, I2C_RDWR, &rdwr);
  if (r < 0) return fail(BusOp::kRead, -r, reg);
  return Status::success();
}

Status I2cDevBus::write(std::uint8_t reg, std::uint8_t value) {
  if (fd_ < 0) return fail(BusOp::kWrite, EBADF, reg);
  std::uint8_t buf[2] = {reg, value};
  i2c_msg msg = {};
  msg.addr = config_.address;
  msg.flags = 0;
  msg.len = 2;
  msg.buf = buf;
  i2c_rdwr_ioctl_data rdwr = {&msg, 1};
  const int r = os_.ioctl(fd_, I2C_RDWR, &rdwr);
  if (r < 0) return fail(BusOp::kWrite, -r, reg);
  return Status::success();
}

}  // namespace jt::hal
