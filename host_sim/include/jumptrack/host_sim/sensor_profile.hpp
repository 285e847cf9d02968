// IMU sensor profiles: full scale, ADC resolution, white noise and the spread of the
// per-device errors. docs/simulator.md gives the source of every number.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "jumptrack/host_sim/status.hpp"

namespace jt::sim {

struct SensorProfile {
  std::string name;                ///< "mpu6050", "icm42688"
  std::string model;               ///< chip name, e.g. "MPU-6050"
  double accel_range_g = 16.0;     ///< full scale +-range (in standard g, 9.80665 m/s^2)
  double gyro_range_dps = 2000.0;  ///< full scale +-range (deg/s)
  int adc_bits = 16;               ///< LSB = range / 2^(bits - 1)

  /// White noise is given either per sample (used as is, at any rate) or as a density:
  /// when a density is non-zero, sigma per sample = density * sqrt(rate_hz / 2).
  std::array<double, 3> accel_noise_sigma_mps2 = {0.0, 0.0, 0.0};
  std::array<double, 3> gyro_noise_sigma_radps = {0.0, 0.0, 0.0};
  std::array<double, 3> accel_noise_density_mps2_per_rthz = {0.0, 0.0, 0.0};
  std::array<double, 3> gyro_noise_density_radps_per_rthz = {0.0, 0.0, 0.0};

  /// Spread (1 sigma) of the per-device errors drawn for a run: the seed's P0.
  std::array<double, 3> accel_bias_sigma_mps2 = {0.6, 0.6, 0.8};
  std::array<double, 3> gyro_bias_sigma_radps = {0.0, 0.0, 0.0};
  std::array<double, 3> accel_scale_sigma = {0.03, 0.03, 0.03};
  std::array<double, 3> gyro_scale_sigma = {0.0, 0.0, 0.0};

  std::string source;  ///< where the numbers come from (one line)
};

/// "mpu6050" or "icm42688"; otherwise an error naming the bad value and the valid ones.
Result<SensorProfile> find_sensor_profile(const std::string& name);
std::vector<std::string> sensor_profile_names();

/// White-noise sigma per sample at the given output rate (see SensorProfile).
std::array<double, 3> accel_noise_sigma_mps2(const SensorProfile& profile, double rate_hz);
std::array<double, 3> gyro_noise_sigma_radps(const SensorProfile& profile, double rate_hz);

}  // namespace jt::sim
