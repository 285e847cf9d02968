#include "jumptrack/core/body_rest_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "jumptrack/core/constants.hpp"

namespace jt {

BodyRestDetector::BodyRestDetector(const BodyRestParams& params) : params_(params) {
  params_.time_constant_s = std::max(params_.time_constant_s, 1e-3);
  reset();
}

void BodyRestDetector::reset() {
  win_head_ = win_count_ = 0;
  win_length_ = kMaxWindow;
  sum_accel_.setZero();
  sum2_accel_.setZero();
  sum_rate_.setZero();
  sum2_rate_.setZero();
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

bool BodyRestDetector::update_window(const Vec3<float>& accel, const Vec3<float>& rate,
                                     float dt_s) {
  // The window's length in samples at this sample's rate (jitter shortens or lengthens it by
  // a sample), at least 2, at most the storage; a sample with dt = 0 (a duplicate time stamp)
  // keeps the last length.
  if (dt_s > 0.0f) {
    const double n = std::round(params_.window_s / static_cast<double>(dt_s));
    win_length_ = static_cast<int>(std::clamp(n, 2.0, static_cast<double>(kMaxWindow)));
  }
  const int length = win_length_;
  while (win_count_ >= length) {  // drop the oldest
    const int oldest = (win_head_ - win_count_ + kMaxWindow) % kMaxWindow;
    const Vec3<double> a = win_accel_[oldest].cast<double>();
    const Vec3<double> w = win_rate_[oldest].cast<double>();
    sum_accel_ -= a;
    sum2_accel_ -= a.cwiseAbs2();
    sum_rate_ -= w;
    sum2_rate_ -= w.cwiseAbs2();
    --win_count_;
  }
  win_accel_[win_head_] = accel;
  win_rate_[win_head_] = rate;
  win_head_ = (win_head_ + 1) % kMaxWindow;
  ++win_count_;
  const Vec3<double> a = accel.cast<double>();
  const Vec3<double> w = rate.cast<double>();
  sum_accel_ += a;
  sum2_accel_ += a.cwiseAbs2();
  sum_rate_ += w;
  sum2_rate_ += w.cwiseAbs2();
  const double n = static_cast<double>(win_count_);
  // Population variances, clamped at 0 against rounding.
  var_accel_ = ((sum2_accel_ - sum_accel_.cwiseAbs2() / n) / n).cwiseMax(0.0).cast<float>();
  var_rate_ = ((sum2_rate_ - sum_rate_.cwiseAbs2() / n) / n).cwiseMax(0.0).cast<float>();
  mean_accel_ = (sum_accel_ / n).cast<float>();
  mean_rate_ = (sum_rate_ / n).cast<float>();
  return win_count_ >= length;
}

bool BodyRestDetector::update(const Vec3<float>& accel_sensor_mps2,
                              const Vec3<float>& rate_sensor_radps, float dt_s) {
  if (!accel_sensor_mps2.allFinite() || !rate_sensor_radps.allFinite() || !(dt_s >= 0.0f))
    return at_rest_;
  const bool windowed = params_.window_s > 0.0;
  if (!any_) {
    any_ = true;
    mean_accel_ = accel_sensor_mps2;
    mean_rate_ = rate_sensor_radps;
    if (windowed) update_window(accel_sensor_mps2, rate_sensor_radps, dt_s);
    return at_rest_;
  }
  bool settled = false;
  if (windowed) {
    settled = update_window(accel_sensor_mps2, rate_sensor_radps, dt_s);
  } else {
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
    settled = settled_s_ >= tau_s;
  }

  // A body standing reads about g. Free fall reads about 0 and is as steady: without this, a
  // window over a long flight (0.7 s of a 0.6 m jump) called it standing.
  const float kMinStandingAccel_mps2 = 0.5f * static_cast<float>(kStandardGravity_mps2);
  const bool steady =
      settled && mean_accel_.norm() > kMinStandingAccel_mps2 &&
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
