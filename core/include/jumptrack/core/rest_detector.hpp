// Zero-velocity (rest) detector: the SHOE / GLRT statistic of Skog et al. (2010),
//   T = 1/W sum_window [ |a_j - g a_mean/|a_mean||^2 / sigma_a^2 + |w_j|^2 / sigma_w^2 ],
// over a trailing window of W samples, with a minimum rest duration and hysteresis.
// Samples should be corrected for the current bias and scale estimates before they come
// here (the pipeline does that), since SHOE assumes calibrated readings.
// Fixed storage, no heap, no exceptions.
#pragma once

#include <array>
#include <cstdint>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt {

struct RestDetectorParams {
  // Defaults measured on the simulated MPU-6050 cube and jump runs (docs/accuracy.md): a strict
  // threshold and a short exit hysteresis, because a zero-velocity update fused while the
  // sensor already moves costs far more than a rest sample missed.
  int window_samples = 10;         ///< W (at 1 kHz: 10 ms)
  double sigma_accel_mps2 = 0.1;   ///< accelerometer noise assumed by the statistic
  double sigma_rate_radps = 0.02;  ///< gyroscope noise assumed by the statistic
  double threshold = 3.0;          ///< gamma: rest while T < gamma
  double exit_factor = 1.2;        ///< hysteresis: leave rest only when T > gamma * factor
  double min_rest_s = 0.05;        ///< T must stay below gamma this long before rest starts
  double gravity_mps2 = kStandardGravity_mps2;
  /// Used by the caller, not by update(): the rest decision for sample k is the detector's after
  /// sample k + lookahead, so that the window reaches past k and a movement that starts just
  /// after k ends the rest in time. Costs that many samples of latency live.
  int lookahead_samples = 9;  // W - 1: the window at k + 9 spans k .. k + 9
  /// Adaptive threshold (0 = off): gamma_k = max(threshold, adaptive_factor * min T over the
  /// last adaptive_window_samples). The quietest moment of the last stride sets the bar, so a
  /// runner's stance (T far above a walker's) is still found while the fixed threshold stays the
  /// floor for slow motion and long rests.
  double adaptive_factor = 0.0;
  int adaptive_window_samples =
      200;  ///< about one stride (1 s at 200 Hz); at most kMaxAdaptiveWindow
  /// Cap of the adaptive term (0 = off): min(adaptive_factor x min T, max T / adaptive_cap_ratio)
  /// over the same window. A stance is far quieter than the stride around it (a run's stance is
  /// quiet only against its swings); a slow continuous movement has no such contrast, and
  /// without the cap its own rolling minimum would call it rest.
  double adaptive_cap_ratio = 0.0;
  /// Centred context (0 = trailing): the decision is for the statistic this many samples back,
  /// so the adaptive window reaches as far past it as before it (adaptive_window_samples / 2
  /// centres it). The caller adds it to lookahead_samples. At most kMaxAdaptiveWindow - 1.
  int adaptive_center_samples = 0;
  /// Motion-intensity floor (0 = off): the floor rises to threshold_per_radps x m, m the running
  /// mean of |w| (time constant intensity_time_constant_s). A running foot's stance is noisier
  /// than a walking foot's, in proportion to how hard it moves (issue 16, docs/filter.md).
  double threshold_per_radps = 0.0;
  double intensity_time_constant_s = 5.0;
  /// Used by the caller, not by update(): false = never a (strict) rest. A body's sway is not the
  /// v = 0, w = 0 this detector claims: configs/body-worn.toml turns it off and uses
  /// BodyRestDetector.
  bool enabled = true;
};

class RestDetector {
 public:
  static constexpr int kMaxWindow = 256;
  static constexpr int kMaxAdaptiveWindow = 4096;

  /// Parameters are clamped to valid ranges (window 1..kMaxWindow, positive sigmas).
  explicit RestDetector(const RestDetectorParams& params = RestDetectorParams());
  void reset();

  /// Adds one sample (time step dt_s since the previous one) and returns the rest decision.
  bool update(const Vec3<float>& accel_sensor_mps2, const Vec3<float>& rate_sensor_radps,
              float dt_s);

  bool at_rest() const { return at_rest_; }
  /// The last statistic T (NaN until the window has filled).
  float statistic() const { return statistic_; }
  /// The threshold the last decision used (the adaptive one when enabled).
  float threshold() const { return threshold_; }
  const RestDetectorParams& params() const { return params_; }
  /// The running mean of |w| the motion-intensity floor uses (0 while it is off).
  float intensity_radps() const { return intensity_radps_; }

 private:
  RestDetectorParams params_;
  std::array<Vec3<float>, kMaxWindow> accel_{};
  std::array<Vec3<float>, kMaxWindow> rate_{};
  int window_ = 1;
  int head_ = 0;
  int filled_ = 0;
  float below_s_ = 0.0f;  ///< how long T has been below the threshold
  float statistic_ = 0.0f;
  float threshold_ = 0.0f;
  bool at_rest_ = false;
  float intensity_radps_ = 0.0f;  ///< running mean of |w| (threshold_per_radps)
  // Rolling minimum of T for the adaptive threshold: a monotonic queue in a fixed ring.
  struct MinEntry {
    std::uint32_t index;
    float value;
  };
  std::array<MinEntry, kMaxAdaptiveWindow> min_queue_{};
  int min_head_ = 0, min_size_ = 0;
  std::uint32_t count_ = 0;
  // Rolling maximum of T for the adaptive cap (the same queue over -T).
  std::array<MinEntry, kMaxAdaptiveWindow> max_queue_{};
  int max_head_ = 0, max_size_ = 0;
  std::uint32_t max_count_ = 0;
  // The last adaptive_center_samples + 1 statistics (centred context).
  std::array<float, kMaxAdaptiveWindow> past_{};
  int past_head_ = 0, past_filled_ = 0;
  float rolling_min(float value);
  float rolling_max(float value);
  /// Pushes (index, value) into a monotonic queue over `window` entries; returns its minimum.
  static float push_min(std::array<MinEntry, kMaxAdaptiveWindow>& queue, int& head, int& size,
                        std::uint32_t index, float value, std::uint32_t window);
};

}  // namespace jt
