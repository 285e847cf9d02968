// Row types of the estimate, smoothed and event tables. IMU and truth rows use the shared
// jt::ImuSample and jt::TruthSample.
#pragma once

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>

#include "jumptrack/core/state.hpp"

namespace jt::rec {

/// One filter output: the 25 states (jt::state layout) and the diagonal of P.
/// double so that it serves both the float filter and the double reference.
struct EstimateRow {
  std::int64_t time_ns = 0;
  double state[jt::state::kSize] = {};
  double var[jt::state::kSize] = {};  ///< P(i,i), in the state's unit squared
  bool zero_velocity = false;         ///< a zero-velocity update was fused at this sample
  std::uint32_t status = 0;           ///< fusion status bits from the filter (opaque here)
};

/// One smoother output: an EstimateRow plus the rest-to-rest segment it belongs to.
struct SmoothedRow {
  EstimateRow row;
  std::int64_t segment_id = 0;
};

/// Summary of one closed movement segment: what a user reads first; needs no ground truth.
/// Positions are global frame (z up). 1-sigma values: sqrt of the variance the segment added,
/// P(end) - P(start) of the smoothed position (docs/recording-format.md says why).
struct SegmentRow {
  std::int64_t segment_id = 0;
  std::int64_t start_ns = 0, end_ns = 0;                ///< first and last sample smoothed
  std::int64_t moving_start_ns = 0, moving_end_ns = 0;  ///< first and last sample not at rest
  std::int64_t samples = 0;
  double duration_s = 0.0, moving_duration_s = 0.0;
  double displacement_global_m[3] = {0.0, 0.0, 0.0};  ///< p(end) - p(start)
  double sigma_displacement_global_m[3] = {0.0, 0.0, 0.0};
  double displacement_m = 0.0, sigma_displacement_m = 0.0;  ///< |p(end) - p(start)|
  /// Highest z in the segment above the mean z of the rest that precedes the movement.
  double peak_height_m = 0.0, sigma_peak_height_m = 0.0;
  std::int64_t peak_time_ns = 0;
  bool smoothed = true;    ///< false: the RTS pass was rejected, values are the filtered ones
  bool truncated = false;  ///< longer than the smoother history: only its last part is held
};

/// One jump: detected (`jump` table, from the smoothed or the filtered estimate and the IMU) or
/// true (`truth_jump`, the simulator's; sigmas NaN). docs/jumps.md defines every value. NaN where
/// a value does not apply (e.g. contact time of a jump from standing) or is unknown.
struct JumpRow {
  std::int64_t jump_id = 0;
  std::int64_t takeoff_ns = 0;  ///< last sample on the ground (the table's time_ns)
  std::int64_t landing_ns = 0;  ///< first sample on the ground again
  std::int64_t start_ns = 0;    ///< movement starts (end of the standing before it)
  std::int64_t lowest_ns = 0;   ///< bottom of the countermovement (take-off when there is none)
  std::int64_t end_ns = 0;      ///< landing absorbed: standing (or the next take-off) again
  /// "cmj" (countermovement or squat jump from standing), "drop_jump" (after a fall from a box:
  /// contact, rebound), "hop" (a take-off within the contact time of the previous landing),
  /// "fall" (the drop itself: no upward take-off); truth may also say "squat_jump".
  std::string kind;
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double flight_time_s = kNaN, sigma_flight_time_s = kNaN;
  double height_flight_m = kNaN, sigma_height_flight_m = kNaN;      ///< g t^2 / 8
  double height_velocity_m = kNaN, sigma_height_velocity_m = kNaN;  ///< v_to^2 / 2g
  double apex_rise_m = kNaN, sigma_apex_rise_m = kNaN;  ///< highest z in flight above standing
  double takeoff_velocity_mps = kNaN, sigma_takeoff_velocity_mps = kNaN;  ///< vertical, up > 0
  double countermovement_depth_m = kNaN, sigma_countermovement_depth_m = kNaN;  ///< below standing
  /// Peak |specific force| within the landing (m/s^2); a lower bound when landing_saturated.
  double peak_landing_accel_mps2 = kNaN, sigma_peak_landing_accel_mps2 = kNaN;
  double contact_time_s = kNaN, sigma_contact_time_s = kNaN;  ///< previous landing to take-off
  double rsi = kNaN, sigma_rsi = kNaN;  ///< reactive strength index: height_flight_m / contact
  double horizontal_displacement_m = kNaN,
         sigma_horizontal_displacement_m = kNaN;  ///< |p_xy(landing) - p_xy(take-off)|
  bool landing_saturated = false;  ///< an accelerometer axis clipped during the landing
  bool smoothed = false;           ///< 1: from the RTS smoother; 0: from the forward filter
};

/// Common values of Event::kind (others are allowed).
namespace event_kind {
constexpr const char* kGap = "gap";                         ///< samples were dropped
constexpr const char* kSaturation = "saturation";           ///< an axis hit its full scale
constexpr const char* kRejectedUpdate = "rejected_update";  ///< the filter refused an update
constexpr const char* kError = "error";                     ///< anything that went wrong
constexpr const char* kNote = "note";                       ///< informational
}  // namespace event_kind

/// Something worth noting at an instant: dropped samples, saturation, rejected updates, errors.
struct Event {
  std::int64_t time_ns = 0;
  std::string kind;  ///< short machine-readable word, e.g. "gap", "saturation", "error"
  std::string text;  ///< free text for people
};

}  // namespace jt::rec
