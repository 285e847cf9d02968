// Linux spidev register bus (docs/hal.md#linux-bus-apis spidev). A register read is one
// SPI_IOC_MESSAGE(2): a write transfer [reg | read_flag, dummy bytes...] and a read transfer of
// `len` bytes into the caller's buffer, cs_change = 0 between them (as ArduPilot's SPIDevice.cpp).
#pragma once

#include <cstdint>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/hal/os.hpp"

namespace jt::hal {

struct SpiConfig {
  const char* device = "/dev/spidev0.0";
  std::uint8_t mode = 0;             ///< SPI_MODE_0..3 (PilotPi uses 0, the DT example 3)
  std::uint32_t speed_hz = 8000000;  ///< ICM-42688-P allows up to 24 MHz
  std::uint8_t bits_per_word = 8;
  std::uint8_t read_flag = 0x80;  ///< OR-ed into the register on reads (InvenSense)
  std::uint8_t dummy_bytes = 0;   ///< sent after the register on reads (e.g. BMI088 accel)
};

class SpidevBus final : public RegisterBus {
 public:
  static constexpr std::uint8_t kMaxDummyBytes = 3;
  /// spidev's default bufsiz is 4096 bytes per message (docs/hal.md#linux-bus-apis).
  static constexpr std::uint32_t kMaxMessageBytes = 4096;

  SpidevBus(Os& os, const SpiConfig& config);
  ~SpidevBus() override;
  SpidevBus(const SpidevBus&) = delete;
  SpidevBus& operator=(const SpidevBus&) = delete;

  /// Opens the device and sets mode, bits per word and maximum speed.
  Status open();
  void close();
  bool is_open() const { return fd_ >= 0; }

  Status read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) override;
  Status write(std::uint8_t reg, std::uint8_t value) override;
  const char* device() const override { return device_; }

 private:
  Status fail(BusOp op, int err, std::uint8_t reg) const;

  Os& os_;
  SpiConfig config_;
  char device_[kDevicePathMax] = {};
  int fd_ = -1;
};

}  // namespace jt::hal
