// The result of every HAL call: no exceptions, no heap. A failure keeps its low-level cause
// (errno, register, expected vs read value, device path) so it reaches the user as one line.
#pragma once

#include <cstddef>
#include <cstdint>

namespace jt::hal {

constexpr std::size_t kDevicePathMax = 64;  ///< bytes, including the terminating NUL

enum class ErrorCode : std::uint8_t {
  kOk = 0,
  kOs,              ///< a system call failed; `err` holds errno
  kInvalidArgument, ///< the caller asked for something the bus or chip cannot do
  kWrongId,         ///< WHO_AM_I mismatch; `expected` / `actual`
  kDisconnected,    ///< every byte reads 0xFF: nothing drives MISO / SDA
  kResetTimeout,    ///< the chip did not report reset done
  kConfigMismatch,  ///< a configuration register read back differently; `expected` / `actual`
  kUnsupported,     ///< a chip / bus / setting combination the HAL does not support; `detail`
  kChipReset,       ///< the chip lost its configuration mid-run (reset itself); `reg` / `actual`
};

/// What the bus was doing when it failed (part of the message).
/// The kGpio* operations are the data-ready line (libgpiod): `device` holds the gpiochip,
/// `line` the line offset.
enum class BusOp : std::uint8_t {
  kNone = 0, kOpen, kSetup, kRead, kWrite, kGpioOpen, kGpioLine, kGpioRequest, kGpioWait
};

struct Status {
  ErrorCode code = ErrorCode::kOk;
  BusOp op = BusOp::kNone;
  int err = 0;                    ///< errno for kOs (and kInvalidArgument: EINVAL)
  std::uint8_t reg = 0;           ///< register involved (kRead / kWrite / kWrongId ...)
  std::uint8_t expected = 0;
  std::uint8_t actual = 0;
  const char* chip = nullptr;     ///< static chip name, e.g. "ICM-42688-P", or nullptr
  const char* detail = nullptr;   ///< static text for kUnsupported (what to change), or nullptr
  std::uint32_t line = 0;         ///< GPIO line offset for the kGpio* operations
  char device[kDevicePathMax] = {};

  bool ok() const { return code == ErrorCode::kOk; }
};

/// A success status (the device path is left empty: it is only needed for messages).
inline Status ok_status() { return Status{}; }

/// Builds a failure. `device` is copied (truncated to kDevicePathMax - 1).
Status make_error(ErrorCode code, BusOp op, int err, std::uint8_t reg, const char* device);

/// Copies `path` into `dst` (kDevicePathMax bytes), always NUL-terminated.
void copy_device_path(char (&dst)[kDevicePathMax], const char* path);

/// The chip a WHO_AM_I value belongs to among the chips jumptrack knows (hal-facts §2:
/// 0x47 ICM-42688-P, 0x68 MPU-6050, 0x70 MPU-6500, 0x71 MPU-9250, 0x12 ICM-20602, and the
/// other ICM-426xx ids), or nullptr.
const char* chip_with_who_am_i(std::uint8_t id);

/// One line, e.g. "read of register 0x2E on /dev/spidev0.0 failed: Input/output error (errno 5)".
/// Writes at most `out_len` bytes including the NUL; returns `out`.
const char* format_status(const Status& status, char* out, std::size_t out_len);

}  // namespace jt::hal
