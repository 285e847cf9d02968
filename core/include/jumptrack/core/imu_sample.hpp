// One IMU sample as every source delivers it (chip driver, simulator, replay, importer).
// Plain arrays, no Eigen: the HAL produces it and its interface stays free of math-library
// types. Defined in core (which depends on nothing but Eigen); hal/imu_sample.hpp names it in
// jt::hal.
#pragma once

#include <cstdint>

namespace jt {

enum SampleFlags : std::uint32_t {
  kFlagNone = 0,
  kFlagSaturatedAccelX = 1u << 0,
  kFlagSaturatedAccelY = 1u << 1,
  kFlagSaturatedAccelZ = 1u << 2,
  kFlagSaturatedRateX = 1u << 3,
  kFlagSaturatedRateY = 1u << 4,
  kFlagSaturatedRateZ = 1u << 5,
  kFlagGapBefore = 1u << 6,  ///< samples were lost before this one
};

constexpr std::uint32_t kFlagSaturatedAny = 0x3Fu;

struct ImuSample {
  std::int64_t time_ns = 0;
  /// Specific force, sensor frame: an axis pointing up reads +g.
  float accel_sensor_mps2[3] = {0.0f, 0.0f, 0.0f};
  float rate_sensor_radps[3] = {0.0f, 0.0f, 0.0f};
  float temperature_c = 0.0f;
  bool has_temperature = false;
  std::uint32_t flags = kFlagNone;
};

}  // namespace jt
