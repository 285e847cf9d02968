#include "jumptrack/core/body_rest_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jt {

BodyRestDetector::BodyRestDetector(const BodyRestParams& params) : params_(params) {
  params_.time_constant_s = std::max(params_.time_constant_s, 1e-3);
  reset();
}

void BodyRestDetector::reset() {
  mean_accel_.setZero();
  var_accel_.setZero();
  mean_rate_.setZero();
  var_rate_.setZero();
  settled_s_ = steady_s_ = 0.0f;
  any_ = at_rest_ = false;
}

float BodyRestDetector::accel_std_mps2() const {
  return any_ ? std::sqrt(var_accel_.sum()) : std::numeric_limits<float>::quiet_NaN();
}

float BodyRestDetector::rate_std_radps() const {
  return any_ ? std::sqrt(var_rate_.sum()) : std::numeric_limits<float>::quiet_NaN();
}

bool BodyRestDetector::update(const Vec3<float>& accel_sensor_mps2,
                              const Vec3<float>& rate_sensor_radps, float dt_s) {
  if (!accel_sensor_mps2.allFinite() || !rate_sensor_radps.allFinite() || !(dt_s >= 0.0f))
    return at_rest_;
  if (!any_) {
    any_ = true;
    mean_accel_ = accel_sensor_mps2;
    mean_rate_ = rate_sensor_radps;
    return at_rest_;
  }
  // Exponentially weighted mean and variance (West 1979): alpha from dt, so that the same
  // time constant holds at 100 Hz and at 1 kHz.
  const float tau_s = static_cast<float>(params_.time_constant_s);
  const float alpha = 1.0f - std::exp(-dt_s / tau_s);
  const Vec3<float> da = accel_sensor_mps2 - mean_accel_;
  const Vec3<float> dw = rate_sensor_radps - mean_rate_;
  mean_accel_ += alpha * da;
  mean_rate_ += alpha * dw;
  var_accel_ = (1.0f - alpha) * (var_accel_ + alpha * da.cwiseAbs2());
  var_rate_ = (1.0f - alpha) * (var_rate_ + alpha * dw.cwiseAbs2());
  settled_s_ += dt_s;

  const bool steady =
      settled_s_ >= tau_s &&
      var_accel_.sum() < static_cast<float>(params_.accel_std_mps2 * params_.accel_std_mps2) &&
      var_rate_.sum() < static_cast<float>(params_.rate_std_radps * params_.rate_std_radps);
  if (!steady) {
    steady_s_ = 0.0f;
    at_rest_ = false;
  } else {
    steady_s_ += dt_s;
    if (steady_s_ >= static_cast<float>(params_.min_rest_s)) at_rest_ = true;
  }
  return at_rest_;
}

}  // namespace jt
