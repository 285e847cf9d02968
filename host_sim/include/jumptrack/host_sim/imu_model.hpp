// The IMU error model. With R(q) = rotation_sensor_to_global(q) and g = [0, 0, +g]:
//   accel = sat_q( s_a o (M R(q)^T (a_global + g)) + b_a(t) + n_a )
//   rate  = sat_q( s_w o w_sensor + b_w(t) + n_w )
// o is the per-axis product, M = I + N the accelerometer axis misalignment (N symmetric,
// see misalignment_matrix), n white noise, b(t) = b(0) + random walk, and sat_q rounds to
// the LSB and clips to the ADC range (setting the saturation flag of the axis).
// An axis pointing up reads +g: the filter's h1 (docs/filter.md#correction-6).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>

#include "jumptrack/core/truth.hpp"
#include "jumptrack/host_sim/random.hpp"
#include "jumptrack/host_sim/sensor_profile.hpp"
#include "jumptrack/host_sim/trajectory.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::sim {

struct ImuModelConfig {
  double gravity_mps2 = kStandardGravity_mps2;
  jt::SensorErrors errors;                                         ///< at t = 0
  std::array<double, 3> accel_noise_sigma_mps2 = {0.0, 0.0, 0.0};  ///< per sample
  std::array<double, 3> gyro_noise_sigma_radps = {0.0, 0.0, 0.0};  ///< per sample
  double accel_bias_walk_mps2_per_sqrts = 0.0;  ///< bias random walk: sigma = this * sqrt(dt)
  double gyro_bias_walk_radps_per_sqrts = 0.0;
  double accel_full_scale_mps2 = 16.0 * kStandardGravity_mps2;
  double gyro_full_scale_radps = 2000.0 * kPi / 180.0;
  int adc_bits = 16;
  bool quantize = true;  ///< round to a multiple of the LSB
  bool saturate = true;  ///< clip to the ADC range and flag the axis
};

/// One reading, before it becomes a jt::ImuSample.
struct ImuReading {
  double accel_sensor_mps2[3] = {0.0, 0.0, 0.0};
  double rate_sensor_radps[3] = {0.0, 0.0, 0.0};
  /// ADC codes: round(value / LSB), clipped to [-2^(bits-1), 2^(bits-1) - 1] when saturating.
  std::int32_t accel_code[3] = {0, 0, 0};
  std::int32_t rate_code[3] = {0, 0, 0};
  std::uint32_t flags = 0;  ///< jt::kFlagSaturated* of the clipped axes
};

/// M = I + N with N symmetric, N_yz = N_zy = m_yz / 2, N_zx = N_xz = m_zx / 2,
/// N_xy = N_yx = m_xy / 2 (m = errors.misalignment_accel_rad = {yz, zx, xy}). Row i is the
/// sensitive direction of axis i; to first order the angle between the y and z axes is
/// 90 deg - m_yz (and so on). A rotational (antisymmetric) part would be indistinguishable
/// from the orientation and is left out.
Eigen::Matrix3d misalignment_matrix(const jt::SensorErrors& errors);

/// Specific force in the sensor frame: R(q)^T (a_global + [0, 0, g]).
Vec3d specific_force_sensor(const MotionState& state, double gravity_mps2);
/// Accelerometer and gyroscope readings without noise, rounding or clipping.
Vec3d ideal_accel_reading(const MotionState& state, const jt::SensorErrors& errors,
                          double gravity_mps2);
Vec3d ideal_rate_reading(const MotionState& state, const jt::SensorErrors& errors);

/// Per-device errors drawn from the profile's spreads (always 15 normal draws, so the
/// stream's later use does not depend on which spreads are zero).
jt::SensorErrors draw_sensor_errors(const SensorProfile& profile, double misalignment_sigma_rad,
                                    Rng& rng);

/// Stateful model: noise and bias random walk draw from two streams of `seed`.
class ImuModel {
 public:
  ImuModel(const ImuModelConfig& config, std::uint64_t seed);

  /// Advances the bias random walk by dt_s (0 for the first sample), then measures. Draws the
  /// same amount of random numbers whatever the state, so runs stay aligned.
  ImuReading measure(const MotionState& state, double dt_s);
  /// The same for a specific force and rate given in the sensor frame (their means over the
  /// sample's interval, SimOptions::interval_mean) instead of the state's at its instant.
  ImuReading measure(const Vec3d& force_sensor_mps2, const Vec3d& rate_sensor_radps, double dt_s);

  /// The errors now (biases move when a random walk is configured).
  const jt::SensorErrors& current_errors() const { return errors_; }
  const ImuModelConfig& config() const { return config_; }
  double accel_lsb_mps2() const { return accel_lsb_; }
  double gyro_lsb_radps() const { return gyro_lsb_; }

 private:
  ImuModelConfig config_;
  jt::SensorErrors errors_;
  Eigen::Matrix3d misalignment_;
  Rng noise_rng_;
  Rng walk_rng_;
  double accel_lsb_;
  double gyro_lsb_;
};

}  // namespace jt::sim
