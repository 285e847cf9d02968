// The one result type of every library (issue 13): jt::Status and jt::Result<T>. No exception
// crosses an API; a failed call keeps its cause so it reaches the user as one line.
//   - The HAL (and every per-sample path) fills the structured cause: error code, errno, bus
//     operation, register, expected / read value, chip, device path in a fixed buffer, GPIO
//     line. That needs no heap, also on the error path; format_status() turns it into text
//     in a caller's buffer (docs/hal.md#error-messages).
//   - Host-side code (configuration, calibration fit, Allan, simulator, recordings, the CLI)
//     fails with a message (Status::failure) that names the problem, where it is (file:line of
//     a configuration or import error) and the fix. Only that text uses std::string.
// message() is the text either way. The filter's per-sample status bits are not errors and stay
// FilterStatus.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

namespace jt {

constexpr std::size_t kDevicePathMax = 64;  ///< bytes, including the terminating NUL

enum class ErrorCode : std::uint8_t {
  kOk = 0,
  kOs,               ///< a system call failed; `err` holds errno
  kInvalidArgument,  ///< the caller asked for something the bus or chip cannot do
  kWrongId,          ///< WHO_AM_I mismatch; `expected` / `actual`
  kDisconnected,     ///< every byte reads 0xFF: nothing drives MISO / SDA
  kResetTimeout,     ///< the chip did not report reset done
  kConfigMismatch,   ///< a configuration register read back differently; `expected` / `actual`
  kUnsupported,      ///< a chip / bus / setting combination the HAL does not support; `detail`
  kChipReset,        ///< the chip lost its configuration mid-run (reset itself); `reg` / `actual`
  kFailed,           ///< a host-side failure: the message says what and where
  // Host-side failures by what the user must fix; each has its own exit code of the jumptrack
  // command (README.md#exit-codes). The message says what and where, like kFailed.
  kUsage,          ///< a bad command line, configuration file or --set value
  kBadInput,       ///< an input file that cannot be read or holds invalid values
  kOutputRefused,  ///< an output that exists (no --overwrite), is an input, or is being written
  kWriteFailed,    ///< writing an output failed (disk full, I/O error, permissions)
};

/// What the bus was doing when it failed (part of the message).
/// The kGpio* operations are the data-ready line (libgpiod): `device` holds the gpiochip,
/// `line` the line offset.
enum class BusOp : std::uint8_t {
  kNone = 0,
  kOpen,
  kSetup,
  kRead,
  kWrite,
  kGpioOpen,
  kGpioLine,
  kGpioRequest,
  kGpioWait
};

/// Outcome of a call. Success is a default-constructed Status (no heap).
struct [[nodiscard]] Status {
  ErrorCode code = ErrorCode::kOk;
  BusOp op = BusOp::kNone;
  int err = 0;           ///< errno for kOs (and kInvalidArgument: EINVAL)
  std::uint8_t reg = 0;  ///< register involved (kRead / kWrite / kWrongId ...)
  std::uint8_t expected = 0;
  std::uint8_t actual = 0;
  const char* chip = nullptr;    ///< static chip name, e.g. "ICM-42688-P", or nullptr
  const char* detail = nullptr;  ///< static text for kUnsupported (what to change), or nullptr
  std::uint32_t line = 0;        ///< GPIO line offset for the kGpio* operations
  char device[kDevicePathMax] = {};
  /// The host-side message of kFailed; empty for a structured cause (and on the HAL's paths).
  std::string text;

  bool ok() const { return code == ErrorCode::kOk; }
  explicit operator bool() const { return ok(); }
  /// The text for the user: `text`, else the structured cause formatted (format_status), "ok"
  /// on success. Allocates: host-side use only.
  std::string message() const;

  static Status success() { return Status{}; }
  /// A host-side failure; `why` names the problem and the fix.
  static Status failure(std::string why) { return failure(ErrorCode::kFailed, std::move(why)); }
  /// A host-side failure of one of the categories kUsage .. kWriteFailed (or kFailed).
  static Status failure(ErrorCode category, std::string why) {
    Status s;
    s.code = category;
    s.text = std::move(why);
    return s;
  }
  /// True for the host-side categories (a message in `text`, no structured cause).
  bool is_host_failure() const {
    return code == ErrorCode::kFailed || code == ErrorCode::kUsage ||
           code == ErrorCode::kBadInput || code == ErrorCode::kOutputRefused ||
           code == ErrorCode::kWriteFailed;
  }
};

/// A value or an error. When ok() is false, value() is default-constructed and must not be used.
template <class T>
class [[nodiscard]] Result : public Status {
 public:
  Result() = default;
  Result(T v) : Status{}, value_(std::move(v)) {}       // NOLINT: implicit on purpose
  Result(Status failed) : Status(std::move(failed)) {}  // NOLINT: implicit on purpose

  T& value() { return value_; }
  const T& value() const { return value_; }

 private:
  T value_{};
};

/// Builds a failure. `device` is copied (truncated to kDevicePathMax - 1).
Status make_error(ErrorCode code, BusOp op, int err, std::uint8_t reg, const char* device);

/// Copies `path` into `dst` (kDevicePathMax bytes), always NUL-terminated.
void copy_device_path(char (&dst)[kDevicePathMax], const char* path);

/// The chip a WHO_AM_I value belongs to among the chips jumptrack knows (docs/hal.md: 0x47
/// ICM-42688-P, 0x68 MPU-6050, 0x70 MPU-6500, 0x71 MPU-9250, 0x12 ICM-20602, and the other
/// ICM-426xx ids), or nullptr. Part of the message of a kWrongId cause.
const char* chip_with_who_am_i(std::uint8_t id);

/// One line, e.g. "read of register 0x2E on /dev/spidev0.0 failed: Input/output error (errno 5)",
/// or the host-side message (truncated to the buffer). Writes at most `out_len` bytes including
/// the NUL; returns `out`. No heap: the HAL's error path uses it.
const char* format_status(const Status& status, char* out, std::size_t out_len);

}  // namespace jt
