// Register-bus interface: what a chip driver needs from SPI, I2C or an emulated chip.
// Implemented by SpidevBus, I2cDevBus and the host_sim chip emulators (docs/hal.md#layers).
// Per-sample path: no heap, no exceptions; the caller owns the data buffer.
#pragma once

#include <cstdint>

#include "jumptrack/hal/status.hpp"

namespace jt::hal {

class RegisterBus {
 public:
  virtual ~RegisterBus() = default;

  /// Reads `len` bytes starting at register `reg` into `data` (a burst: the chip
  /// auto-increments, or repeats its FIFO data register).
  virtual Status read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) = 0;

  /// Writes one register.
  virtual Status write(std::uint8_t reg, std::uint8_t value) = 0;

  /// Device path (or emulator name) for messages; never nullptr.
  virtual const char* device() const = 0;
};

}  // namespace jt::hal
