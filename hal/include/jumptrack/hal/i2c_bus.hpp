// Linux i2c-dev register bus (docs/hal.md#linux-bus-apis i2c-dev). A register read is one I2C_RDWR
// with two messages (write the register, then read `len` bytes, repeated start, no stop in
// between); plain read()/write() cannot do this combined transaction. The address goes in every
// message.
#pragma once

#include <cstdint>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/hal/os.hpp"

namespace jt::hal {

struct I2cConfig {
  const char* device = "/dev/i2c-1";
  std::uint16_t address = 0x68;  ///< 7-bit; 0x69 with AD0 high
};

class I2cDevBus final : public RegisterBus {
 public:
  I2cDevBus(Os& os, const I2cConfig& config);
  ~I2cDevBus() override;
  I2cDevBus(const I2cDevBus&) = delete;
  I2cDevBus& operator=(const I2cDevBus&) = delete;

  Status open();
  void close();
  bool is_open() const { return fd_ >= 0; }

  Status read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) override;
  Status write(std::uint8_t reg, std::uint8_t value) override;
  const char* device() const override { return device_; }

 private:
  Status fail(BusOp op, int err, std::uint8_t reg) const;

  Os& os_;
  I2cConfig config_;
  char device_[kDevicePathMax] = {};
  int fd_ = -1;
};

}  // namespace jt::hal
