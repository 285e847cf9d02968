#include "jumptrack/host_sim/imu_model.hpp"

#include <algorithm>
#include <cmath>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/imu_sample.hpp"

namespace jt::sim {

namespace {

constexpr std::uint32_t kAccelFlag[3] = {jt::kFlagSaturatedAccelX, jt::kFlagSaturatedAccelY,
                                         jt::kFlagSaturatedAccelZ};
constexpr std::uint32_t kRateFlag[3] = {jt::kFlagSaturatedRateX, jt::kFlagSaturatedRateY,
                                        jt::kFlagSaturatedRateZ};

// Rounds to the LSB and clips to the ADC range. Sets `saturated` when clipped.
double convert(double value, double lsb, double code_min, double code_max, bool quantize,
               bool saturate, std::int32_t& code, bool& saturated) {
  // Clamp before converting to an integer; far beyond any 32-bit ADC range.
  const double raw = std::max(-2e9, std::min(2e9, std::round(value / lsb)));
  double c = raw;
  saturated = false;
  if (saturate && (raw > code_max || raw < code_min)) {
    saturated = true;
    c = raw > code_max ? code_max : code_min;
  }
  code = static_cast<std::int32_t>(c);
  if (quantize) return c * lsb;
  if (saturated) return c * lsb;
  return value;
}

}  // namespace

Eigen::Matrix3d misalignment_matrix(const jt::SensorErrors& e) {
  const double yz = 0.5 * e.misalignment_accel_rad[0];
  const double zx = 0.5 * e.misalignment_accel_rad[1];
  const double xy = 0.5 * e.misalignment_accel_rad[2];
  Eigen::Matrix3d m;
  m << 1.0, xy, zx,  //
      xy, 1.0, yz,   //
      zx, yz, 1.0;
  return m;
}

Vec3d specific_force_sensor(const MotionState& s, double g) {
  return jt::rotation_sensor_to_global(s.quat).transpose() *
         (s.accel_global_mps2 + Vec3d(0.0, 0.0, g));
}

Vec3d ideal_accel_reading(const MotionState& s, const jt::SensorErrors& e, double g) {
  const Vec3d f = misalignment_matrix(e) * specific_force_sensor(s, g);
  Vec3d out;
  for (int i = 0; i < 3; ++i) out(i) = e.scale_accel[i] * f(i) + e.bias_accel_mps2[i];
  return out;
}

Vec3d ideal_rate_reading(const MotionState& s, const jt::SensorErrors& e) {
  Vec3d out;
  for (int i = 0; i < 3; ++i) {
    out(i) = e.scale_rate[i] * s.rate_sensor_radps(i) + e.bias_rate_radps[i];
  }
  return out;
}

jt::SensorErrors draw_sensor_errors(const SensorProfile& p, double misalignment_sigma_rad,
                                    Rng& rng) {
  jt::SensorErrors e;
  for (std::size_t i = 0; i < 3; ++i)
    e.bias_accel_mps2[i] = p.accel_bias_sigma_mps2[i] * rng.normal();
  for (std::size_t i = 0; i < 3; ++i)
    e.scale_accel[i] = 1.0 + p.accel_scale_sigma[i] * rng.normal();
  for (std::size_t i = 0; i < 3; ++i)
    e.bias_rate_radps[i] = p.gyro_bias_sigma_radps[i] * rng.normal();
  for (std::size_t i = 0; i < 3; ++i) e.scale_rate[i] = 1.0 + p.gyro_scale_sigma[i] * rng.normal();
  for (std::size_t i = 0; i < 3; ++i) {
    e.misalignment_accel_rad[i] = misalignment_sigma_rad * rng.normal();
  }
  return e;
}

ImuModel::ImuModel(const ImuModelConfig& config, std::uint64_t seed)
    : config_(config),
      errors_(config.errors),
      misalignment_(misalignment_matrix(config.errors)),
      noise_rng_(derive_seed(seed, 101)),
      walk_rng_(derive_seed(seed, 102)),
      accel_lsb_(config.accel_full_scale_mps2 / std::ldexp(1.0, config.adc_bits - 1)),
      gyro_lsb_(config.gyro_full_scale_radps / std::ldexp(1.0, config.adc_bits - 1)) {}

ImuReading ImuModel::measure(const MotionState& state, double dt_s) {
  return measure(specific_force_sensor(state, config_.gravity_mps2), state.rate_sensor_radps, dt_s);
}

ImuReading ImuModel::measure(const Vec3d& force_sensor_mps2, const Vec3d& rate_sensor_radps,
                             double dt_s) {
  const double sqrt_dt = std::sqrt(std::max(0.0, dt_s));
  for (int i = 0; i < 3; ++i) {
    errors_.bias_accel_mps2[i] +=
        config_.accel_bias_walk_mps2_per_sqrts * sqrt_dt * walk_rng_.normal();
  }
  for (int i = 0; i < 3; ++i) {
    errors_.bias_rate_radps[i] +=
        config_.gyro_bias_walk_radps_per_sqrts * sqrt_dt * walk_rng_.normal();
  }

  const Vec3d f = misalignment_ * force_sensor_mps2;
  const double code_max = std::ldexp(1.0, config_.adc_bits - 1) - 1.0;
  const double code_min = -std::ldexp(1.0, config_.adc_bits - 1);
  ImuReading r;
  for (int i = 0; i < 3; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double accel = errors_.scale_accel[i] * f(i) + errors_.bias_accel_mps2[i] +
                         config_.accel_noise_sigma_mps2[k] * noise_rng_.normal();
    bool sat = false;
    r.accel_sensor_mps2[i] = convert(accel, accel_lsb_, code_min, code_max, config_.quantize,
                                     config_.saturate, r.accel_code[i], sat);
    if (sat) r.flags |= kAccelFlag[i];
  }
  for (int i = 0; i < 3; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    const double rate = errors_.scale_rate[i] * rate_sensor_radps(i) + errors_.bias_rate_radps[i] +
                        config_.gyro_noise_sigma_radps[k] * noise_rng_.normal();
    bool sat = false;
    r.rate_sensor_radps[i] = convert(rate, gyro_lsb_, code_min, code_max, config_.quantize,
                                     config_.saturate, r.rate_code[i], sat);
    if (sat) r.flags |= kRateFlag[i];
  }
  return r;
}

}  // namespace jt::sim
