#include "jumptrack/core/rest_detector.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace jt {

RestDetector::RestDetector(const RestDetectorParams& params) : params_(params) {
  params_.window_samples = std::clamp(params_.window_samples, 1, kMaxWindow);
  params_.sigma_accel_mps2 = std::max(params_.sigma_accel_mps2, 1e-9);
  params_.sigma_rate_radps = std::max(params_.sigma_rate_radps, 1e-12);
  params_.exit_factor = std::max(params_.exit_factor, 1.0);
  params_.adaptive_window_samples =
      std::clamp(params_.adaptive_window_samples, 1, kMaxAdaptiveWindow);
  params_.adaptive_factor = std::max(params_.adaptive_factor, 0.0);
  params_.adaptive_cap_ratio = std::max(params_.adaptive_cap_ratio, 0.0);
  params_.adaptive_center_samples =
      std::clamp(params_.adaptive_center_samples, 0, kMaxAdaptiveWindow - 1);
  params_.threshold_per_radps = std::max(params_.threshold_per_radps, 0.0);
  params_.intensity_time_constant_s = std::max(params_.intensity_time_constant_s, 1e-3);
  window_ = params_.window_samples;
  reset();
}

void RestDetector::reset() {
  head_ = 0;
  filled_ = 0;
  below_s_ = 0.0f;
  statistic_ = std::numeric_limits<float>::quiet_NaN();
  threshold_ = static_cast<float>(params_.threshold);
  at_rest_ = false;
  intensity_radps_ = 0.0f;
  min_head_ = 0;
  min_size_ = 0;
  count_ = 0;
  max_head_ = 0;
  max_size_ = 0;
  max_count_ = 0;
  past_head_ = 0;
  past_filled_ = 0;
}

float RestDetector::push_min(std::array<MinEntry, kMaxAdaptiveWindow>& queue, int& head, int& size,
                             std::uint32_t index, float value, std::uint32_t window) {
  // drop entries that left the window (front), then those larger than the new value (back)
  while (size > 0 && index - queue[static_cast<size_t>(head)].index >= window) {
    head = (head + 1) % kMaxAdaptiveWindow;
    --size;
  }
  while (size > 0 &&
         queue[static_cast<size_t>((head + size - 1) % kMaxAdaptiveWindow)].value >= value)
    --size;
  queue[static_cast<size_t>((head + size) % kMaxAdaptiveWindow)] = {index, value};
  ++size;
  return queue[static_cast<size_t>(head)].value;
}

float RestDetector::rolling_min(float value) {
  return push_min(min_queue_, min_head_, min_size_, count_++, value,
                  static_cast<std::uint32_t>(params_.adaptive_window_samples));
}

float RestDetector::rolling_max(float value) {
  return -push_min(max_queue_, max_head_, max_size_, max_count_++, -value,
                   static_cast<std::uint32_t>(params_.adaptive_window_samples));
}

bool RestDetector::update(const Vec3<float>& accel_sensor_mps2,
                          const Vec3<float>& rate_sensor_radps, float dt_s) {
  if (!accel_sensor_mps2.allFinite() || !rate_sensor_radps.allFinite()) return at_rest_;
  accel_[static_cast<size_t>(head_)] = accel_sensor_mps2;
  rate_[static_cast<size_t>(head_)] = rate_sensor_radps;
  head_ = (head_ + 1) % window_;
  filled_ = std::min(filled_ + 1, window_);
  const auto squared_norm = [](float x, float y, float z) { return x * x + (y * y + z * z); };
  if (params_.threshold_per_radps > 0.0) {
    // A first-order running mean with a rational gain (no exp): the same bits on every target.
    const float dt = std::max(dt_s, 0.0f);
    const float gain = dt / (static_cast<float>(params_.intensity_time_constant_s) + dt);
    const float rate =
        std::sqrt(squared_norm(rate_sensor_radps(0), rate_sensor_radps(1), rate_sensor_radps(2)));
    intensity_radps_ += gain * (rate - intensity_radps_);
  }
  if (filled_ < window_) return at_rest_;

  // Plain scalar arithmetic in a fixed order (the order Eigen's unrolled reductions use on
  // x86-64), and this file is compiled without fused multiply-adds (core/CMakeLists.txt): the
  // same samples give the same bits, so the same rest decisions, on x86-64 and on the board's
  // aarch64 (issue 16; docs/accuracy.md#x-io-on-the-board).
  float mean[3] = {0.0f, 0.0f, 0.0f};
  for (int j = 0; j < window_; ++j)
    for (int c = 0; c < 3; ++c) mean[c] += accel_[static_cast<size_t>(j)](c);
  const float mean_norm = std::sqrt(squared_norm(mean[0], mean[1], mean[2]));
  float gravity[3] = {0.0f, 0.0f, 0.0f};
  const float g = static_cast<float>(params_.gravity_mps2);
  if (mean_norm > 0.0f) {
    for (int c = 0; c < 3; ++c) gravity[c] = g * (mean[c] / mean_norm);
  } else {
    gravity[2] = g;
  }
  float sum_a = 0.0f, sum_w = 0.0f;
  for (int j = 0; j < window_; ++j) {
    const Vec3<float>& a = accel_[static_cast<size_t>(j)];
    const Vec3<float>& w = rate_[static_cast<size_t>(j)];
    sum_a += squared_norm(a(0) - gravity[0], a(1) - gravity[1], a(2) - gravity[2]);
    sum_w += squared_norm(w(0), w(1), w(2));
  }
  const float inv_var_a =
      static_cast<float>(1.0 / (params_.sigma_accel_mps2 * params_.sigma_accel_mps2));
  const float inv_var_w =
      static_cast<float>(1.0 / (params_.sigma_rate_radps * params_.sigma_rate_radps));
  statistic_ = (sum_a * inv_var_a + sum_w * inv_var_w) / static_cast<float>(window_);

  threshold_ = static_cast<float>(params_.threshold);
  if (params_.threshold_per_radps > 0.0)
    threshold_ =
        std::max(threshold_, static_cast<float>(params_.threshold_per_radps) * intensity_radps_);
  if (params_.adaptive_factor > 0.0) {
    float adaptive = static_cast<float>(params_.adaptive_factor) * rolling_min(statistic_);
    if (params_.adaptive_cap_ratio > 0.0)
      adaptive = std::min(adaptive,
                          rolling_max(statistic_) / static_cast<float>(params_.adaptive_cap_ratio));
    threshold_ = std::max(threshold_, adaptive);
  }
  // Centred context: the decision is for the statistic `adaptive_center_samples` back, so the
  // rolling window reaches that far past it.
  float tested = statistic_;
  if (params_.adaptive_center_samples > 0) {
    const int c = params_.adaptive_center_samples;
    past_[static_cast<size_t>(past_head_)] = statistic_;
    past_head_ = (past_head_ + 1) % (c + 1);
    past_filled_ = std::min(past_filled_ + 1, c + 1);
    if (past_filled_ <= c) return at_rest_;
    tested = past_[static_cast<size_t>(past_head_)];  // the oldest: c updates back
  }
  const float enter = threshold_;
  const float leave = threshold_ * static_cast<float>(params_.exit_factor);
  if (at_rest_) {
    if (tested > leave) {
      at_rest_ = false;
      below_s_ = 0.0f;
    }
  } else if (tested < enter) {
    below_s_ += std::max(dt_s, 0.0f);
    if (below_s_ >= static_cast<float>(params_.min_rest_s)) at_rest_ = true;
  } else {
    below_s_ = 0.0f;
  }
  return at_rest_;
}

}  // namespace jt
