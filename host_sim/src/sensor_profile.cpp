#include "jumptrack/host_sim/sensor_profile.hpp"
#include "jumptrack/core/constants.hpp"

#include <cmath>

namespace jt::sim {

namespace {

SensorProfile make_mpu6050() {
  SensorProfile p;
  p.name = "mpu6050";
  p.model = "MPU-6050";
  // The seed's Allan-variance sigmas (per sample, at the DLPF the seed used).
  p.accel_noise_sigma_mps2 = {0.045, 0.045, 0.07};
  p.gyro_noise_sigma_radps = {0.055 * kDegToRad, 0.055 * kDegToRad, 0.055 * kDegToRad};
  p.gyro_bias_sigma_radps = {5.0 * kDegToRad, 5.0 * kDegToRad, 5.0 * kDegToRad};
  p.source =
      "noise: seed R (sigma_acc_xy 0.045, sigma_acc_z 0.07 m/s^2, sigma_gyr 0.055 deg/s per "
      "sample); errors: seed P0; range/LSB: PS-MPU-6000A (+-16 g, +-2000 dps, 16 bit)";
  return p;
}

SensorProfile make_icm42688() {
  SensorProfile p;
  p.name = "icm42688";
  p.model = "ICM-42688-P";
  const double a = 70e-6 * kStandardGravity_mps2;  // 70 ug/sqrt(Hz)
  const double w = 0.0028 * kDegToRad;             // 0.0028 dps/sqrt(Hz)
  p.accel_noise_density_mps2_per_rthz = {a, a, a};
  p.gyro_noise_density_radps_per_rthz = {w, w, w};
  p.gyro_bias_sigma_radps = {5.0 * kDegToRad, 5.0 * kDegToRad, 5.0 * kDegToRad};
  p.source =
      "noise density: ICM-42688-P datasheet (70 ug/rtHz, 0.0028 dps/rtHz), sigma = density * "
      "sqrt(ODR/2); errors: seed P0; range/LSB: datasheet (+-16 g, +-2000 dps, 16 bit)";
  return p;
}

std::array<double, 3> sigma_at(const std::array<double, 3>& sigma,
                               const std::array<double, 3>& density, double rate_hz) {
  std::array<double, 3> out{};
  for (std::size_t i = 0; i < 3; ++i) {
    out[i] = density[i] > 0.0 ? density[i] * std::sqrt(0.5 * rate_hz) : sigma[i];
  }
  return out;
}

}  // namespace

std::vector<std::string> sensor_profile_names() { return {"mpu6050", "icm42688"}; }

Result<SensorProfile> find_sensor_profile(const std::string& name) {
  if (name == "mpu6050") return make_mpu6050();
  if (name == "icm42688") return make_icm42688();
  std::string valid;
  for (const std::string& n : sensor_profile_names()) valid += (valid.empty() ? "" : ", ") + n;
  return Status::failure("unknown sensor \"" + name + "\"; valid sensors: " + valid);
}

std::array<double, 3> accel_noise_sigma_mps2(const SensorProfile& p, double rate_hz) {
  return sigma_at(p.accel_noise_sigma_mps2, p.accel_noise_density_mps2_per_rthz, rate_hz);
}

std::array<double, 3> gyro_noise_sigma_radps(const SensorProfile& p, double rate_hz) {
  return sigma_at(p.gyro_noise_sigma_radps, p.gyro_noise_density_radps_per_rthz, rate_hz);
}

}  // namespace jt::sim
