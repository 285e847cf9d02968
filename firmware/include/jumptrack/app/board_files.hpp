// Recording files on a board without a real-time clock (docs/logging.md): names from the boot
// id and a counter, a free-space check before starting, and the device source seam.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "jumptrack/core/result.hpp"
#include "jumptrack/hal/device_config.hpp"
#include "jumptrack/hal/imu_source.hpp"

namespace jt::app {

/// First 8 hex digits of /proc/sys/kernel/random/boot_id ("nobootid" when unreadable).
std::string boot_id8(const std::string& boot_id_path = "/proc/sys/kernel/random/boot_id");

/// run-<bootid8>-<NNNN>.db, NNNN = 1 + the highest counter of any run-*-NNNN.db in `dir`, so
/// names keep increasing across boots too (a new boot id restarts nothing).
std::string next_run_name(const std::string& dir, const std::string& boot_id8);
/// The same name with counter `counter` (rotation: the next parts).
std::string run_name(const std::string& dir, const std::string& boot_id8, int counter);
/// The counter of a run-*-NNNN.db name, or -1.
int run_counter(const std::string& file_name);

/// Free bytes for an unprivileged writer in the directory holding `path` (statvfs).
Result<std::uint64_t> free_bytes(const std::string& path);
/// Ok, or the refusal: "<dir>: only X MB free, below log.min_free_mb = Y MB: ...".
Status check_free_space(const std::string& path, double min_free_mb);

/// Opens the chip of a [device] table. Not built in this version: returns the error
/// "chip sources are not built in this version" (wired up when the HAL branch is merged).
Result<std::unique_ptr<hal::ImuSource>> open_device_source(const hal::DeviceConfig& device);

}  // namespace jt::app
