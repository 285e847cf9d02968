// The result of every HAL call is jt::Status (core/result.hpp): no exceptions, no heap. A failure
// keeps its low-level cause (errno, register, expected vs read value, device path) so it
// reaches the user as one line (docs/hal.md#error-messages). The names below let HAL code say
// Status, ErrorCode, BusOp, make_error ... in jt::hal.
#pragma once

#include "jumptrack/core/result.hpp"

namespace jt::hal {

using jt::BusOp;
using jt::chip_with_who_am_i;
using jt::copy_device_path;
using jt::ErrorCode;
using jt::format_status;
using jt::kDevicePathMax;
using jt::make_error;
using jt::Status;

}  // namespace jt::hal
