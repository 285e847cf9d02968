#include "jumptrack/host_sim/pose_sequence.hpp"

#include <cmath>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/host_sim/sensor_profile.hpp"

namespace jt::sim {

Result<std::shared_ptr<PoseSequenceSource>> PoseSequenceSource::create(
    const PoseSequenceOptions& o) {
  if (!(o.rate_hz > 0.0)) return Status::failure("rate_hz must be > 0");
  if (!(o.turn_duration_s >= 0.1)) return Status::failure("turn_duration_s must be at least 0.1 s");
  Result<SensorProfile> profile = find_sensor_profile(o.sensor);
  if (!profile.ok()) return Status(profile);
  SimOptions so;
  so.seed = o.seed;
  so.rate_hz = o.rate_hz;
  so.sensor = o.sensor;
  so.gravity_mps2 = o.gravity_mps2;
  so.imu = o.imu;
  Result<ImuModelConfig> config = make_imu_config(so, profile.value());
  if (!config.ok()) return Status(config);
  return std::shared_ptr<PoseSequenceSource>(new PoseSequenceSource(o, config.value()));
}

PoseSequenceSource::PoseSequenceSource(const PoseSequenceOptions& o, const ImuModelConfig& config)
    : options_(o), model_(config, o.seed), trajectory_(o.start_quat.normalized()) {
  trajectory_.finalize(kMinRest_s);
  state_ = trajectory_.evaluate(0.0);
}

void PoseSequenceSource::turn_to(const Vec3d& up_sensor) {
  const double t0 = time_s();
  const MotionState now = trajectory_.evaluate(t0);
  const Vec3d u = (jt::rotation_sensor_to_global(now.quat) * up_sensor.normalized());
  const Vec3d z(0.0, 0.0, 1.0);
  Vec3d axis = u.cross(z);
  const double s = axis.norm();
  const double angle = std::atan2(s, u.dot(z));
  // Upside down: any horizontal axis does.
  if (s < 1e-9) axis = Vec3d(1.0, 0.0, 0.0);
  Trajectory next(now.quat, now.pos_global_m);
  if (angle > 1e-9) next.add_rotation(t0, options_.turn_duration_s, axis.normalized(), angle);
  next.finalize(kMinRest_s);
  trajectory_ = next;
  turn_end_s_ = t0 + (angle > 1e-9 ? options_.turn_duration_s : 0.0);
}

void PoseSequenceSource::turn_to_face(int axis, int sign) {
  Vec3d up = Vec3d::Zero();
  up(axis < 0 || axis > 2 ? 2 : axis) = sign < 0 ? -1.0 : 1.0;
  turn_to(up);
}

bool PoseSequenceSource::turning() const { return time_s() < turn_end_s_; }

jt::ImuSample PoseSequenceSource::next() {
  const double t = time_s();
  state_ = trajectory_.evaluate(t);
  const ImuReading reading = model_.measure(state_, k_ == 0 ? 0.0 : 1.0 / options_.rate_hz);
  jt::ImuSample s;
  s.time_ns = std::llround(t * 1e9);
  for (int i = 0; i < 3; ++i) {
    s.accel_sensor_mps2[i] = static_cast<float>(reading.accel_sensor_mps2[i]);
    s.rate_sensor_radps[i] = static_cast<float>(reading.rate_sensor_radps[i]);
  }
  s.temperature_c = static_cast<float>(options_.temperature_c);
  s.has_temperature = true;
  s.flags = reading.flags;
  ++k_;
  return s;
}

}  // namespace jt::sim
