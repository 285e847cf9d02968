// What `jumptrack run` needs to open a chip on the board: the `[device]` table of device.toml
// (docs/configuration.md, docs/board-setup.md), parsed by the app into this plain struct so the
// HAL needs no TOML. Fixed-size strings: no heap.
#pragma once

#include <cstdint>

namespace jt::hal {

enum class ChipKind : std::uint8_t { kIcm42688, kMpu6050, kMpu6500, kMpu9250, kIcm20602 };
enum class BusKind : std::uint8_t { kSpi, kI2c };
enum class EdgeKind : std::uint8_t { kRising, kFalling };
enum class BiasKind : std::uint8_t { kAsIs, kDisabled, kPullUp, kPullDown };

constexpr std::uint32_t kNameMax = 64;  ///< bytes of a path or name, including the NUL

struct DataReadyConfig {
  /// gpiochip name or path, e.g. "gpiochip0"; empty: no interrupt line, a timer paces reads.
  char gpio_chip[kNameMax] = {};
  std::uint32_t line_offset = 0;  ///< e.g. 24 for GPIO24 (header pin 18) on a Raspberry Pi
  EdgeKind edge = EdgeKind::kRising;
  BiasKind bias = BiasKind::kAsIs;
  std::int32_t timeout_ms = 100;  ///< a longer wait is a kDataReadyTimeout event
};

struct DeviceConfig {
  ChipKind chip = ChipKind::kIcm42688;
  BusKind bus = BusKind::kSpi;
  char path[kNameMax] = "/dev/spidev0.0";  ///< spidev or i2c-dev node
  std::uint32_t spi_speed_hz = 8000000;
  std::uint8_t spi_mode = 0;  ///< 0 or 3 for these chips
  std::uint8_t i2c_address = 0x68;
  std::uint32_t odr_hz = 1000;  ///< must be a rate the chip supports
  std::uint32_t accel_range_g = 16;
  std::uint32_t gyro_range_dps = 2000;
  std::uint16_t watermark_samples = 8;         ///< FIFO samples per data-ready interrupt
  std::uint16_t max_consecutive_failures = 5;  ///< then the chip is re-initialised
  DataReadyConfig data_ready;
};

}  // namespace jt::hal
