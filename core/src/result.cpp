// The formatter of jt::Status (core/result.hpp): the HAL's structured causes as one line
// (docs/hal.md#error-messages) without heap, and message() for host code.
#include "jumptrack/core/result.hpp"

#include <cstdio>
#include <cstring>

namespace jt {

void copy_device_path(char (&dst)[kDevicePathMax], const char* path) {
  if (path == nullptr) path = "";
  std::size_t i = 0;
  for (; i + 1 < kDevicePathMax && path[i] != '\0'; ++i) dst[i] = path[i];
  dst[i] = '\0';
}

Status make_error(ErrorCode code, BusOp op, int err, std::uint8_t reg, const char* device) {
  Status s;
  s.code = code;
  s.op = op;
  s.err = err;
  s.reg = reg;
  copy_device_path(s.device, device);
  return s;
}

namespace {

const char* op_name(BusOp op) {
  switch (op) {
    case BusOp::kOpen:
      return "open";
    case BusOp::kSetup:
      return "setup";
    case BusOp::kRead:
      return "read";
    case BusOp::kWrite:
      return "write";
    case BusOp::kGpioOpen:
    case BusOp::kGpioLine:
    case BusOp::kGpioRequest:
    case BusOp::kGpioWait:
      return "gpio";
    case BusOp::kNone:
      break;
  }
  return "access";
}

const char* chip_name(const Status& s) { return s.chip != nullptr ? s.chip : "the chip"; }

// A dangling "; check" clause per GPIO operation: which [device.data_ready] key to look at.
void format_gpio(const Status& s, const char* dev, char* out, std::size_t out_len) {
  const char* why = std::strerror(s.err);
  switch (s.op) {
    case BusOp::kGpioOpen:
      std::snprintf(out, out_len,
                    "cannot open %s: %s (errno %d); check [device.data_ready] gpio_chip", dev, why,
                    s.err);
      break;
    case BusOp::kGpioLine:
      std::snprintf(out, out_len,
                    "%s has no line %u: %s (errno %d); check [device.data_ready] line_offset", dev,
                    static_cast<unsigned>(s.line), why, s.err);
      break;
    case BusOp::kGpioRequest:
      std::snprintf(out, out_len,
                    "cannot request edge events on line %u of %s: %s (errno %d); check that no "
                    "other program holds the line and [device.data_ready] line_offset / bias",
                    static_cast<unsigned>(s.line), dev, why, s.err);
      break;
    default:
      std::snprintf(out, out_len, "waiting for an edge on line %u of %s failed: %s (errno %d)",
                    static_cast<unsigned>(s.line), dev, why, s.err);
      break;
  }
}

bool is_gpio(BusOp op) {
  return op == BusOp::kGpioOpen || op == BusOp::kGpioLine || op == BusOp::kGpioRequest ||
         op == BusOp::kGpioWait;
}

}  // namespace

const char* chip_with_who_am_i(std::uint8_t id) {
  switch (id) {
    case 0x47:
      return "ICM-42688-P";
    case 0x68:
      return "MPU-6050";
    case 0x70:
      return "MPU-6500";
    case 0x71:
      return "MPU-9250";
    case 0x12:
      return "ICM-20602";
    case 0x40:
    case 0x41:
    case 0x42:
    case 0x44:
    case 0x46:
    case 0x5C:
      return "ICM-426xx family chip (not the ICM-42688-P)";
    default:
      return nullptr;
  }
}

namespace {

/// " (0x12 is the WHO_AM_I of an ICM-20602)" when the id is a known other chip, else "".
void known_chip_hint(const Status& s, char* out, std::size_t out_len) {
  const char* other = chip_with_who_am_i(s.actual);
  if (other == nullptr || s.actual == s.expected) {
    out[0] = '\0';
    return;
  }
  std::snprintf(out, out_len, "; 0x%02X is the WHO_AM_I of the %s", static_cast<unsigned>(s.actual),
                other);
}

}  // namespace

const char* format_status(const Status& s, char* out, std::size_t out_len) {
  if (out == nullptr || out_len == 0) return out;
  const char* dev = s.device[0] != '\0' ? s.device : "(unknown device)";
  switch (s.code) {
    case ErrorCode::kOk:
      std::snprintf(out, out_len, "ok");
      break;
    case ErrorCode::kFailed:
    case ErrorCode::kUsage:
    case ErrorCode::kBadInput:
    case ErrorCode::kOutputRefused:
    case ErrorCode::kWriteFailed:
      std::snprintf(out, out_len, "%s", s.text.c_str());
      break;
    case ErrorCode::kOs:
    case ErrorCode::kInvalidArgument:
      if (is_gpio(s.op)) {
        format_gpio(s, dev, out, out_len);
      } else if (s.op == BusOp::kOpen || s.op == BusOp::kSetup) {
        std::snprintf(out, out_len, "%s of %s failed: %s (errno %d)", op_name(s.op), dev,
                      std::strerror(s.err), s.err);
      } else {
        std::snprintf(out, out_len, "%s of register 0x%02X on %s failed: %s (errno %d)",
                      op_name(s.op), static_cast<unsigned>(s.reg), dev, std::strerror(s.err),
                      s.err);
      }
      break;
    case ErrorCode::kWrongId: {
      char hint[96];
      known_chip_hint(s, hint, sizeof hint);
      std::snprintf(out, out_len,
                    "WHO_AM_I of %s reads 0x%02X, expected 0x%02X (%s): check wiring, chip "
                    "select and the 'chip' setting%s",
                    dev, static_cast<unsigned>(s.actual), static_cast<unsigned>(s.expected),
                    chip_name(s), hint);
      break;
    }
    case ErrorCode::kDisconnected:
      std::snprintf(out, out_len,
                    "WHO_AM_I of %s reads 0xFF, expected 0x%02X (%s): no chip answers (bus "
                    "line floating high): check power, wiring and the device path",
                    dev, static_cast<unsigned>(s.expected), chip_name(s));
      break;
    case ErrorCode::kResetTimeout:
      std::snprintf(
          out, out_len, "%s on %s did not report reset done (register 0x%02X reads 0x%02X)",
          chip_name(s), dev, static_cast<unsigned>(s.reg), static_cast<unsigned>(s.actual));
      break;
    case ErrorCode::kConfigMismatch:
      std::snprintf(out, out_len,
                    "%s on %s: register 0x%02X reads back 0x%02X after writing 0x%02X",
                    chip_name(s), dev, static_cast<unsigned>(s.reg),
                    static_cast<unsigned>(s.actual), static_cast<unsigned>(s.expected));
      break;
    case ErrorCode::kUnsupported:
      std::snprintf(out, out_len, "%s on %s is not supported: %s", chip_name(s), dev,
                    s.detail != nullptr ? s.detail : "check the [device] settings");
      break;
    case ErrorCode::kChipReset:
      std::snprintf(out, out_len,
                    "%s on %s lost its configuration (register 0x%02X reads 0x%02X, expected "
                    "0x%02X): it reset itself (power dip?)",
                    chip_name(s), dev, static_cast<unsigned>(s.reg),
                    static_cast<unsigned>(s.actual), static_cast<unsigned>(s.expected));
      break;
  }
  return out;
}

std::string Status::message() const {
  if (ok()) return std::string();
  if (!text.empty()) return text;
  char buf[512];  // longer than any cause's line (docs/hal.md#error-messages)
  return format_status(*this, buf, sizeof buf);
}

}  // namespace jt
