// Body-rest ("quiet standing") detector: a person standing still is not a sensor on a table.
// Postural sway moves the trunk by millimetres at 0.1-1 Hz and turns it by a fraction of a
// degree, so the SHOE statistic of RestDetector (which assumes v = 0 and w = 0 exactly) stays
// above its threshold. This detector asks a weaker question, from the raw samples only (no
// bias or scale estimate, which may be wrong): are the specific force and the rate steady?
// It keeps exponentially weighted means and variances of both, with a time constant in
// seconds (rate independent), and reports rest once both standard deviations have stayed
// below their bounds for min_rest_s. The filter then fuses a soft v = 0 with its own sigma
// (MeasurementNoise::body_rest_velocity_mps), never w = 0 (docs/jumps.md#standing).
// Fixed storage, no heap, no exceptions.
#pragma once

#include <array>

#include "jumptrack/core/quaternion.hpp"

namespace jt {

struct BodyRestParams {
  bool enabled = false;  ///< off by default: a hand moving slowly at constant speed looks the same
  double time_constant_s = 0.15;  ///< of the running means and variances (window_s = 0)
  /// > 0: the means and variances over a sliding window of this length (at most kMaxWindow
  /// samples) instead of the running ones. A window forgets a movement once it has passed; the
  /// running variance's tail takes 2·τ·ln(ratio) to fall below the bound (0.7 s after a squat's
  /// descent at τ = 0.15 s), longer than a 1 s squat hold leaves after min_rest_s.
  double window_s = 0.0;
  /// Standing: a few hundredths of m/s^2 of sway (several mm at 0.1-1 Hz) plus noise; the
  /// slowest countermovement, a step or a landing's wobble: metres per s^2.
  double accel_std_mps2 = 0.3;
  double rate_std_radps = 0.1;  ///< trunk rotation while standing: ~0.5 deg at ~0.5 Hz
  double min_rest_s = 0.5;      ///< steady this long before it counts as standing
  /// Used by the caller, not by update(): the decision for sample k is the detector's this much
  /// later (at most RestDetector::kMaxWindow samples), so that standing ends before the movement
  /// does: the running std needs ~0.1 s to see a countermovement's slow start.
  double lookahead_s = 0.1;
};

class BodyRestDetector {
 public:
  static constexpr int kMaxWindow = 256;  ///< samples of the sliding window (0.25 s at 1 kHz)

  explicit BodyRestDetector(const BodyRestParams& params = BodyRestParams());
  void reset();

  /// Adds one raw sample (time step dt_s since the previous one) and returns the decision.
  bool update(const Vec3<float>& accel_sensor_mps2, const Vec3<float>& rate_sensor_radps,
              float dt_s);

  bool at_rest() const { return at_rest_; }
  /// Running standard deviations, |.| over the three axes (NaN before the first sample).
  float accel_std_mps2() const;
  float rate_std_radps() const;
  const BodyRestParams& params() const { return params_; }

 private:
  BodyRestParams params_;
  Vec3<float> mean_accel_ = Vec3<float>::Zero(), var_accel_ = Vec3<float>::Zero();
  Vec3<float> mean_rate_ = Vec3<float>::Zero(), var_rate_ = Vec3<float>::Zero();
  // Sliding window (window_s > 0): the last samples and their sums, in double so that adding
  // and removing a float sample (and its square) is exact enough over any recording length.
  std::array<Vec3<float>, kMaxWindow> win_accel_{}, win_rate_{};
  int win_head_ = 0, win_count_ = 0;
  int win_length_ = kMaxWindow;  ///< samples, from the last sample with dt > 0
  Vec3<double> sum_accel_ = Vec3<double>::Zero(), sum2_accel_ = Vec3<double>::Zero();
  Vec3<double> sum_rate_ = Vec3<double>::Zero(), sum2_rate_ = Vec3<double>::Zero();
  /// Adds the sample to the window, drops the oldest beyond the window's length; false until
  /// the window is full.
  bool update_window(const Vec3<float>& accel, const Vec3<float>& rate, float dt_s);
  float settled_s_ = 0.0f;  ///< time since the first sample (the variances start at zero)
  float steady_s_ = 0.0f;   ///< how long both have been below their bounds
  bool any_ = false, at_rest_ = false;
};

}  // namespace jt
