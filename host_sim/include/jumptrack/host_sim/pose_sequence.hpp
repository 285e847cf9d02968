// A simulated person holding the sensor: on request, turns it so that a given sensor axis (or
// any direction) points up, then holds it still until the next request. Samples come one at a
// time, through the same error model as simulate(), for the live calibration and its tests.
// Independent of simulate(): nothing here changes an existing motion or random stream.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <string>

#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/host_sim/imu_model.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/host_sim/status.hpp"
#include "jumptrack/host_sim/trajectory.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::sim {

struct PoseSequenceOptions {
  std::uint64_t seed = 1;
  double rate_hz = 1000.0;
  std::string sensor = "mpu6050";
  double gravity_mps2 = kStandardGravity_mps2;
  ImuErrorOptions imu;           ///< as in SimOptions (random errors from the seed by default)
  double turn_duration_s = 1.5;  ///< one turn (minimum-jerk angle profile)
  double temperature_c = 25.0;
  Vec4d start_quat = Vec4d(1.0, 0.0, 0.0, 0.0);  ///< (w, x, y, z), sensor -> global
};

class PoseSequenceSource {
 public:
  /// Fails on a bad sensor name or error options (the messages of simulate()).
  static Result<std::shared_ptr<PoseSequenceSource>> create(const PoseSequenceOptions& options);

  /// Starts turning now, about a horizontal axis, so that `up_sensor` (sensor frame, any
  /// length > 0) ends pointing up; the sensor then holds still.
  void turn_to(const Vec3d& up_sensor);
  /// Turns so that the sensor axis `axis` (0..2) with `sign` (+1 or -1) points up.
  void turn_to_face(int axis, int sign);
  /// The next sample (time advances by 1 / rate_hz).
  jt::ImuSample next();

  /// True while the turn is in progress.
  bool turning() const;
  const MotionState& state() const { return state_; }
  const jt::SensorErrors& errors() const { return model_.current_errors(); }
  double time_s() const { return static_cast<double>(k_) / options_.rate_hz; }

 private:
  PoseSequenceSource(const PoseSequenceOptions& options, const ImuModelConfig& config);

  PoseSequenceOptions options_;
  ImuModel model_;
  Trajectory trajectory_;
  double turn_end_s_ = 0.0;
  long long k_ = 0;
  MotionState state_;
};

}  // namespace jt::sim
