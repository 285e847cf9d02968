#include "recording_test_support.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::rec::test {

/// IMU samples covering NaN, saturation and gap flags, and unknown temperature.
jt::ImuSample imu_sample(int i) {
  jt::ImuSample s;
  s.time_ns = 1'000'000'000LL + static_cast<std::int64_t>(i) * 1'000'000LL;
  for (int a = 0; a < 3; ++a) {
    s.accel_sensor_mps2[a] = 0.1f * static_cast<float>(i % 17) - 0.7f * static_cast<float>(a);
    s.rate_sensor_radps[a] = 0.001f * static_cast<float>(i) + 0.25f * static_cast<float>(a);
  }
  s.accel_sensor_mps2[2] += kStandardGravityF_mps2;
  if (i % 5 == 3) s.accel_sensor_mps2[1] = kNaNf;
  s.has_temperature = i % 4 != 0;
  s.temperature_c = s.has_temperature ? 25.0f + 0.01f * static_cast<float>(i) : 0.0f;
  s.flags = static_cast<std::uint32_t>(i % 3 == 1 ? jt::kFlagSaturatedAccelZ : 0u) |
            static_cast<std::uint32_t>(i % 7 == 6 ? jt::kFlagGapBefore : 0u);
  return s;
}

jt::TruthSample truth_sample(int i) {
  jt::TruthSample t;
  t.time_ns = 1'000'000'000LL + static_cast<std::int64_t>(i) * 1'000'000LL;
  const double angle = 0.01 * i;
  t.quat[0] = std::cos(angle / 2);
  t.quat[3] = std::sin(angle / 2);
  for (int a = 0; a < 3; ++a) {
    t.pos_global_m[a] = 0.123456789012345 * i + a;
    t.vel_global_mps[a] = -0.5 * i + 1e-12 * a;
    t.accel_global_mps2[a] = i % 9 == 8 ? kNaN : 1.0 / (i + a + 1);
    t.rate_sensor_radps[a] = 1e-300 * (a + 1);
  }
  t.at_rest = i % 2 == 0;
  return t;
}

EstimateRow estimate_row(int i) {
  EstimateRow r;
  r.time_ns = 1'000'000'000LL + static_cast<std::int64_t>(i) * 1'000'000LL;
  for (int k = 0; k < jt::state::kSize; ++k) {
    r.state[k] = 0.1 * k + 1e-3 * i;
    r.var[k] = 1e-6 * (k + 1) * (i + 1);
  }
  if (i % 4 == 1) r.state[10] = kNaN;
  if (i % 6 == 2) r.var[24] = kNaN;
  r.zero_velocity = i % 3 == 0;
  r.status = static_cast<std::uint32_t>(i) * 0x01010101u;  // uses the high bit too
  return r;
}

}  // namespace jt::rec::test
