// A small analytic motion for the core tests (the full simulator lives in host_sim/):
// alternating rest phases and movement phases; each movement turns the sensor about one
// body axis by a minimum-jerk angle profile while translating along a minimum-jerk path.
// Rates and accelerations are exact derivatives, so ideal readings follow from the model.
#pragma once

#include <cmath>
#include <random>
#include <vector>

#include "jumptrack/core/model.hpp"
#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::test {

struct MotionSample {
  double t_s;
  Vec4<double> quat;
  Vec3<double> pos_global_m, vel_global_mps, accel_global_mps2, rate_sensor_radps;
  Vec3<double> accel_meas_mps2, rate_meas_radps;  ///< ideal readings plus noise
  bool at_rest;
};

// Minimum-jerk profile s(tau) on [0, 1] and its derivatives.
inline double mj(double u) { return u * u * u * (10.0 + u * (-15.0 + 6.0 * u)); }
inline double mj_d(double u) { return 30.0 * u * u * (1.0 - u) * (1.0 - u); }
inline double mj_dd(double u) { return 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u); }

struct MotionOptions {
  double duration_s = 60.0;
  double rate_hz = 1000.0;
  double rest_s = 2.0;
  double move_s = 2.0;
  double turn_rad = 1.6;
  double shift_m = 0.3;
  double accel_noise_mps2 = 0.045;
  double rate_noise_radps = 0.055 * kPi / 180.0;
  unsigned seed = 7;
  double gravity_mps2 = kStandardGravity_mps2;
  Vec3<double> bias_accel_mps2 = Vec3<double>::Zero();
  Vec3<double> bias_rate_radps = Vec3<double>::Zero();
};

inline std::vector<MotionSample> make_motion(const MotionOptions& o) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> nd(0.0, 1.0);
  const double period = o.rest_s + o.move_s;
  const auto n = static_cast<long>(o.duration_s * o.rate_hz);
  std::vector<MotionSample> out;
  out.reserve(static_cast<size_t>(n));
  Vec4<double> q_start = quat_identity<double>();
  Vec3<double> p_start = Vec3<double>::Zero();
  long phase_index = -1;
  for (long k = 0; k < n; ++k) {
    MotionSample s{};
    s.t_s = static_cast<double>(k) / o.rate_hz;
    const long phase = static_cast<long>(std::floor(s.t_s / period));
    const double in_phase = s.t_s - static_cast<double>(phase) * period;
    // axis and direction change from movement to movement: x, y, z, -x, ...
    const int axis = static_cast<int>(phase % 3);
    const double sign = (phase / 3) % 2 == 0 ? 1.0 : -1.0;
    Vec3<double> e = Vec3<double>::Zero();
    e(axis) = sign;
    Vec3<double> shift_dir(std::cos(0.7 * static_cast<double>(phase)),
                           std::sin(0.7 * static_cast<double>(phase)),
                           (phase % 2 == 0) ? 0.3 : -0.3);
    if (phase != phase_index) {
      // commit the previous movement's end pose as the start of this phase
      if (phase_index >= 0) {
        const int pa = static_cast<int>(phase_index % 3);
        const double ps = (phase_index / 3) % 2 == 0 ? 1.0 : -1.0;
        Vec3<double> pe = Vec3<double>::Zero();
        pe(pa) = ps;
        q_start = quat_multiply(q_start, quat_from_rotvec<double>(o.turn_rad * pe));
        Vec3<double> pdir(std::cos(0.7 * static_cast<double>(phase_index)),
                          std::sin(0.7 * static_cast<double>(phase_index)),
                          (phase_index % 2 == 0) ? 0.3 : -0.3);
        p_start += o.shift_m * pdir;
      }
      phase_index = phase;
    }
    s.at_rest = in_phase < o.rest_s;
    double th = 0, th_d = 0, sh = 0, sh_d = 0, sh_dd = 0;
    if (!s.at_rest) {
      const double u = (in_phase - o.rest_s) / o.move_s;
      th = o.turn_rad * mj(u);
      th_d = o.turn_rad * mj_d(u) / o.move_s;
      sh = o.shift_m * mj(u);
      sh_d = o.shift_m * mj_d(u) / o.move_s;
      sh_dd = o.shift_m * mj_dd(u) / (o.move_s * o.move_s);
    }
    s.quat = quat_multiply(q_start, quat_from_rotvec<double>(th * e));
    s.rate_sensor_radps = th_d * e;  // q = q_start (x) exp(th e / 2): body rate th' e
    s.pos_global_m = p_start + sh * shift_dir;
    s.vel_global_mps = sh_d * shift_dir;
    s.accel_global_mps2 = sh_dd * shift_dir;
    const model::SpecificForce<double> sf =
        model::specific_force<double>(s.quat, s.accel_global_mps2, o.gravity_mps2);
    for (int i = 0; i < 3; ++i) {
      s.accel_meas_mps2(i) =
          sf.force_sensor(i) + o.bias_accel_mps2(i) + o.accel_noise_mps2 * nd(rng);
      s.rate_meas_radps(i) =
          s.rate_sensor_radps(i) + o.bias_rate_radps(i) + o.rate_noise_radps * nd(rng);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace jt::test
