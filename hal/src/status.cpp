#include "jumptrack/hal/status.hpp"

#include <cstdio>
#include <cstring>

namespace jt::hal {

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
    case BusOp::kOpen: return "open";
    case BusOp::kSetup: return "setup";
    case BusOp::kRead: return "read";
    case BusOp::kWrite: return "write";
    case BusOp::kNone: break;
  }
  return "access";
}

const char* chip_name(const Status& s) { return s.chip != nullptr ? s.chip : "the chip"; }

}  // namespace

const char* format_status(const Status& s, char* out, std::size_t out_len) {
  if (out == nullptr || out_len == 0) return out;
  const char* dev = s.device[0] != '\0' ? s.device : "(unknown device)";
  switch (s.code) {
    case ErrorCode::kOk:
      std::snprintf(out, out_len, "ok");
      break;
    case ErrorCode::kOs:
    case ErrorCode::kInvalidArgument:
      if (s.op == BusOp::kOpen || s.op == BusOp::kSetup) {
        std::snprintf(out, out_len, "%s of %s failed: %s (errno %d)", op_name(s.op), dev,
                      std::strerror(s.err), s.err);
      } else {
        std::snprintf(out, out_len, "%s of register 0x%02X on %s failed: %s (errno %d)",
                      op_name(s.op), static_cast<unsigned>(s.reg), dev, std::strerror(s.err),
                      s.err);
      }
      break;
    case ErrorCode::kWrongId:
      std::snprintf(out, out_len,
                    "WHO_AM_I of %s reads 0x%02X, expected 0x%02X (%s): check wiring, chip "
                    "select and the 'chip' setting",
                    dev, static_cast<unsigned>(s.actual), static_cast<unsigned>(s.expected),
                    chip_name(s));
      break;
    case ErrorCode::kDisconnected:
      std::snprintf(out, out_len,
                    "WHO_AM_I of %s reads 0xFF, expected 0x%02X (%s): no chip answers (bus "
                    "line floating high): check power, wiring and the device path",
                    dev, static_cast<unsigned>(s.expected), chip_name(s));
      break;
    case ErrorCode::kResetTimeout:
      std::snprintf(out, out_len,
                    "%s on %s did not report reset done (register 0x%02X reads 0x%02X)",
                    chip_name(s), dev, static_cast<unsigned>(s.reg),
                    static_cast<unsigned>(s.actual));
      break;
    case ErrorCode::kConfigMismatch:
      std::snprintf(out, out_len,
                    "%s on %s: register 0x%02X reads back 0x%02X after writing 0x%02X",
                    chip_name(s), dev, static_cast<unsigned>(s.reg),
                    static_cast<unsigned>(s.actual), static_cast<unsigned>(s.expected));
      break;
  }
  return out;
}

}  // namespace jt::hal
