// The offline simulator: a motion, sampled at the IMU rate, through the error model of a
// sensor profile. simulate() is deterministic: the same options (seed included) give
// bit-identical output on one platform and build.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/host_sim/imu_model.hpp"
#include "jumptrack/host_sim/motion.hpp"
#include "jumptrack/host_sim/sensor_profile.hpp"
#include "jumptrack/host_sim/status.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::sim {

/// Overrides of the sensor profile's error model. Defaults: the profile as it is.
struct ImuErrorOptions {
  /// Draw biases and sensitivities from the profile's spreads (the seed's P0); false = ideal
  /// device (zero bias, unit sensitivity, no misalignment). Ignored when `errors` is given.
  bool random_errors = true;
  std::optional<jt::SensorErrors> errors;  ///< exact errors to apply
  double misalignment_sigma_rad = 0.0;     ///< spread of the random misalignment angles
  double noise_scale = 1.0;                ///< multiplies every white-noise sigma (0 = none)
  std::optional<std::array<double, 3>>
      accel_noise_sigma_mps2;  ///< per sample, replaces the profile's
  std::optional<std::array<double, 3>> gyro_noise_sigma_radps;
  double accel_bias_walk_mps2_per_sqrts = 0.0;
  double gyro_bias_walk_radps_per_sqrts = 0.0;
  double accel_range_g = 0.0;   ///< 0 = the profile's
  double gyro_range_dps = 0.0;  ///< 0 = the profile's
  bool quantize = true;
  bool saturate = true;
};

struct SimOptions {
  std::string motion = "cube";  ///< "cube", "jump", "static"
  std::uint64_t seed = 1;
  double rate_hz = 1000.0;
  double duration_s = 0.0;  ///< 0 = the motion's natural length; longer holds still at the end
  std::string sensor = "mpu6050";  ///< "mpu6050", "icm42688"
  double gravity_mps2 = kStandardGravity_mps2;
  CubeOptions cube;
  JumpOptions jump;
  StaticOptions still;  ///< options of the "static" motion
  ImuErrorOptions imu;
  /// Gaussian error of the IMU timestamps (s, 1 sigma). Truth time_ns is the true sampling
  /// instant; the ImuSample's time_ns carries the error, kept >= 0 and strictly increasing.
  double timestamp_jitter_s = 0.0;
  double drop_probability = 0.0;  ///< each sample lost with this probability (not the first)
  /// false: each sample reads the specific force and rate at its instant. true: their means over
  /// the interval since the previous sample (every 0.25 ms or finer), as a chip's decimation
  /// filter delivers them; the truth stays the state at the instant (docs/simulator.md).
  bool interval_mean = false;
  double temperature_c = 25.0;
};

/// Biases at one sample (filled only when a bias random walk is configured).
struct BiasSample {
  double bias_accel_mps2[3] = {0.0, 0.0, 0.0};
  double bias_rate_radps[3] = {0.0, 0.0, 0.0};
};

struct SimResult {
  std::vector<jt::ImuSample> imu;
  std::vector<jt::TruthSample> truth;    ///< truth[i] is the true state at imu[i]
  jt::SensorErrors errors;               ///< the errors applied (biases at t = 0)
  std::vector<BiasSample> bias_history;  ///< per sample, when the biases walk; else empty
  SensorProfile profile;
  ImuModelConfig imu_config;  ///< the effective model: sigmas, full scale, flags
  double accel_lsb_mps2 = 0.0;
  double gyro_lsb_radps = 0.0;
  double gravity_mps2 = kStandardGravity_mps2;
  double rate_hz = 0.0;
  std::vector<double> jump_heights_m;  ///< true apex heights above standing ("jump")
  std::vector<JumpEvent> jumps;
  std::size_t dropped_samples = 0;
  std::shared_ptr<const Motion> motion;  ///< truth at any t
};

/// The motion the options name, with its options; an error names a bad value and the valid ones.
Result<std::unique_ptr<Motion>> make_motion(const SimOptions& options);
/// The error-model configuration of the options (profile plus overrides) and the errors,
/// drawn from `seed`'s error stream when random.
Result<ImuModelConfig> make_imu_config(const SimOptions& options, const SensorProfile& profile);

Result<SimResult> simulate(const SimOptions& options);

/// simulate() in two steps, for a reader that consumes the samples while another thread makes
/// them (EmulatedChipSource): create() checks the options as simulate() does and reserves every
/// sample's room; run() makes them in order into result(), publishing ready() as it goes.
///   auto sim = Simulation::create(options);      // the option errors, here
///   std::thread maker([&] { sim.value()->run(); });
///   // reader: imu()[i] and truth()[i] for i < ready(); all of result() once done()
class Simulation {
 public:
  static Result<std::unique_ptr<Simulation>> create(const SimOptions& options);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Makes the samples (once); stops early after cancel(). Deterministic as simulate().
  void run();
  void cancel();
  /// Samples complete in imu() and truth() (an acquire: read only those while !done()).
  std::size_t ready() const;
  bool done() const;
  /// Stable from create() on (run() never reallocates).
  const jt::ImuSample* imu() const;
  const jt::TruthSample* truth() const;
  /// The whole result: read it only once done() (or run() has returned on this thread).
  const SimResult& result() const;
  SimResult take();

 private:
  struct State;
  explicit Simulation(std::unique_ptr<State> state);
  std::unique_ptr<State> s_;
};

}  // namespace jt::sim
