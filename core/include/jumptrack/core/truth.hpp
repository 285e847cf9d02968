// Ground truth of one instant, as the simulator produces it and the recording stores it.
// Plain arrays so that the recording and simulator share it without math-library types.
#pragma once

#include <cstdint>

namespace jt {

struct TruthSample {
  std::int64_t time_ns = 0;
  double quat[4] = {1.0, 0.0, 0.0, 0.0};  ///< (w, x, y, z), sensor -> global
  double pos_global_m[3] = {0.0, 0.0, 0.0};
  double vel_global_mps[3] = {0.0, 0.0, 0.0};
  double accel_global_mps2[3] = {0.0, 0.0, 0.0};  ///< kinematic, without gravity
  double rate_sensor_radps[3] = {0.0, 0.0, 0.0};
  bool at_rest = false;
};

/// The sensor errors the simulator applied (and that calibration estimates).
struct SensorErrors {
  double bias_accel_mps2[3] = {0.0, 0.0, 0.0};
  double scale_accel[3] = {1.0, 1.0, 1.0};
  double bias_rate_radps[3] = {0.0, 0.0, 0.0};
  double scale_rate[3] = {1.0, 1.0, 1.0};
  /// Small-angle axis misalignment of the accelerometer (rad): yz, zx, xy.
  double misalignment_accel_rad[3] = {0.0, 0.0, 0.0};
};

}  // namespace jt
