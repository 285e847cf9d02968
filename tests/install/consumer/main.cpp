// Embeds the installed filter: a jt::Ekf at rest on a tilted sensor must keep |q| = 1 and an
// attitude that rotates the measured specific force onto the global up axis (+z).
#include <cmath>
#include <cstdio>

#include <jumptrack/core/ekf.hpp>
#include <jumptrack/core/quaternion.hpp>
#include <jumptrack/core/state.hpp>
#include <jumptrack/hal/imu_sample.hpp>
#include "jumptrack/core/constants.hpp"

int main() {
  // One synthetic rest sample: the sensor tilted 30 degrees about x, not rotating.
  const float g = jt::kStandardGravityF_mps2;
  const float tilt = 0.5235988f;
  jt::ImuSample s;
  s.accel_sensor_mps2[1] = g * std::sin(tilt);
  s.accel_sensor_mps2[2] = g * std::cos(tilt);
  const jt::Vec3<float> accel(s.accel_sensor_mps2[0], s.accel_sensor_mps2[1],
                              s.accel_sensor_mps2[2]);
  const jt::Vec3<float> rate(s.rate_sensor_radps[0], s.rate_sensor_radps[1],
                             s.rate_sensor_radps[2]);

  jt::Ekf ekf;
  ekf.align_from_rest(accel);
  for (int i = 0; i < 500; ++i) ekf.step(0.001f, accel, rate, true);

  const jt::Vec4<float> q = ekf.x().segment<4>(jt::state::kQuat.offset);
  const float norm_error = std::fabs(q.norm() - 1.0f);
  // Rotate the measured specific force into the global frame: q (0, a) q*.
  const jt::Vec4<float> a4(0.0f, accel.x(), accel.y(), accel.z());
  const jt::Vec4<float> a_global =
      jt::quat_multiply(jt::quat_multiply(q, a4), jt::quat_conjugate(q));
  const float up = a_global(3) / accel.norm();
  std::printf(
      "consumer: q = (%.6f, %.6f, %.6f, %.6f), | |q| - 1 | = %.2e, up component of g = %.6f\n",
      double(q(0)), double(q(1)), double(q(2)), double(q(3)), double(norm_error), double(up));
  if (!q.allFinite() || norm_error > 1e-5f || up < 0.9999f) {
    std::printf("consumer: FAILED: the attitude is not unit-norm or not gravity-aligned\n");
    return 1;
  }
  std::printf("consumer: ok\n");
  return 0;
}
