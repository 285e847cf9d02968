// Jump (flight) detector on the raw IMU: a flight is free fall, the specific-force norm |f|
// below a threshold for at least a minimum time. It never looks at filter estimates (which can
// be wrong); parameters are in seconds and m/s^2, so one configuration serves 100 Hz and
// 1000 Hz. Take-off and landing are refined to a fraction of a sample: each is where the
// straight line through the two samples of its edge meets zero, on |f - f_flight| where f_flight
// is the mean specific-force vector in flight (the accelerometer bias: in free fall the
// accelerometer reads its bias, which would otherwise round the edges). docs/jumps.md#detection.
// Fixed storage, no heap, no exceptions: it runs in the board's real-time thread.
#pragma once

#include <array>
#include <cstdint>

#include "jumptrack/core/imu_sample.hpp"

namespace jt {

struct JumpDetectorParams {
  /// |f| below this is free fall (m/s^2). A sacrum belt in flight reads up to ~4 m/s^2 (trunk
  /// rotation, soft tissue): g/2 leaves room, and walking never stays below it for long.
  float flight_threshold_mps2 = 5.0f;
  float min_flight_s = 0.15f;  ///< shorter dips (countermovement, after a landing) are no flight
  float max_flight_s = 2.0f;   ///< longer: a dropped sensor, not a jump
  /// In flight, |f| above the threshold for at most this long (a strap jolt) is no landing.
  float max_excursion_s = 0.02f;
  /// Take-off this soon after the previous landing: a ground contact (hop, drop jump).
  float max_contact_s = 0.5f;
  /// The landing's peak |f| is searched this long after touchdown; the jump is reported then.
  float landing_window_s = 0.15f;
  /// false: each sample is the specific force at its instant (the simulator's default). true:
  /// the mean over the interval since the previous sample (a chip that averages or decimates;
  /// sim.interval_mean): an edge inside an interval leaves a partial mean, from which the edge's
  /// instant is solved (docs/jumps.md#detection).
  bool interval_mean_samples = false;
};

/// One detected flight, reported landing_window_s after its touchdown.
struct JumpDetection {
  std::uint32_t index = 0;           ///< 0, 1, ... in detection order
  std::int64_t takeoff_ns = 0;       ///< refined: |f| reaches the flight floor
  std::int64_t landing_ns = 0;       ///< refined: the impact leaves the flight floor
  std::int64_t last_ground_ns = 0;   ///< last sample before the flight (|f| >= threshold)
  std::int64_t first_ground_ns = 0;  ///< first sample of the landing (|f| >= threshold)
  float flight_time_s = 0.0f;
  float sample_period_s = 0.0f;    ///< around the take-off: the timing resolution
  float floor_mps2 = 0.0f;         ///< |mean f| in flight (the accelerometer bias, ideally)
  float peak_landing_mps2 = 0.0f;  ///< largest |f| within landing_window_s of touchdown
  std::int64_t peak_ns = 0;
  bool landing_saturated = false;  ///< an accelerometer axis clipped in the landing window
  /// Take-off within max_contact_s of the previous landing: contact_time_s is that interval.
  bool after_contact = false;
  float contact_time_s = 0.0f;
};

class JumpDetector {
 public:
  /// Samples kept before a flight and before a landing: the edges above a quarter of the
  /// threshold, which a soft landing (a hop's contact) stretches over 10+ ms (10+ samples at 1
  /// kHz).
  static constexpr int kEdge = 32;
  static constexpr int kExcursionHead = 16;  ///< first samples of an excursion kept
  static constexpr int kFlightHead = 64;     ///< first flight samples kept for the take-off edge

  /// Parameters out of range (not finite, not positive; max_excursion_s and max_contact_s may be
  /// 0) are replaced by the defaults.
  explicit JumpDetector(const JumpDetectorParams& params = JumpDetectorParams());
  void reset();

  /// One sample. True when a jump's landing window has closed: `out` holds it.
  bool update(std::int64_t time_ns, const float accel_sensor_mps2[3], std::uint32_t flags,
              JumpDetection& out);
  bool update(const ImuSample& s, JumpDetection& out) {
    return update(s.time_ns, s.accel_sensor_mps2, s.flags, out);
  }
  /// End of data: a landed jump whose window is still open is reported now.
  bool finish(JumpDetection& out);

  bool in_flight() const { return state_ == State::kFlight; }
  const JumpDetectorParams& params() const { return params_; }

 private:
  struct Point {
    std::int64_t t_ns = 0;
    float a[3] = {0.0f, 0.0f, 0.0f};  ///< specific force, sensor frame
    float f = 0.0f;                   ///< |a|
  };
  /// |p.a - floor_|: the specific force the contact adds to what the sensor reads in flight.
  float edge(const Point& p) const;
  enum class State : std::uint8_t { kGround, kFlight, kLanding };

  void start_flight(const Point& p);
  /// Ends the flight at the excursion that began at excursion_[1]; false when too short/long.
  bool land();
  void emit(JumpDetection& out);
  std::int64_t refine_takeoff() const;
  std::int64_t refine_landing() const;

  JumpDetectorParams params_;
  State state_ = State::kGround;
  std::array<Point, kEdge> ring_{};  ///< the last kEdge samples (ring)
  int ring_head_ = 0, ring_size_ = 0;
  // flight
  std::array<Point, kEdge>
      before_{};  ///< the samples before the first flight sample (oldest first)
  int before_size_ = 0;
  std::array<Point, kFlightHead> head_{};  ///< the first flight samples
  int head_size_ = 0;
  double floor_sum_[3] = {0.0, 0.0, 0.0};
  float floor_[3] = {0.0f, 0.0f, 0.0f};  ///< mean specific force in flight (set at landing)
  std::uint32_t floor_count_ = 0;
  std::array<Point, kEdge + kExcursionHead>
      excursion_{};  ///< samples before and of an excursion above threshold
  int excursion_before_ = 0, excursion_size_ = 0;
  bool in_excursion_ = false;
  // landing
  JumpDetection pending_;
  std::int64_t previous_landing_ns_ = 0;
  bool any_landing_ = false;
  std::uint32_t count_ = 0;
};

}  // namespace jt
