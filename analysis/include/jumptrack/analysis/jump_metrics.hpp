// The metrics of one detected jump (flight time, the two heights, apex rise, countermovement
// depth, take-off velocity, landing peak, contact time, RSI, horizontal displacement), each with
// 1 sigma, from the estimate rows around it (smoothed where the smoother ran, else filtered) and
// the detector's timing. docs/jumps.md#metrics defines each value and its sigma. Offline and
// in `run`'s logger thread: may allocate.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "jumptrack/core/constants.hpp"
#include "jumptrack/core/jump_detector.hpp"
#include "jumptrack/recording/rows.hpp"

namespace jt::app {

struct JumpMetricOptions {
  double gravity_mps2 = kStandardGravity_mps2;
  /// Take-off velocity below this (m/s, up > 0): a fall (stepping off a box), not a jump.
  double fall_velocity_mps = 0.3;
  double standing_s = 0.5;        ///< standing averaged for the reference height
  double quiet_speed_mps = 0.05;  ///< |vertical velocity| below this: standing (start, end)
  /// A jump from standing whose push starts from a quiet hold this long (s), below standing by
  /// kSquatMinDepth_m: a squat jump (0: never; jumps.squat_hold_s).
  double squat_hold_s = 0.3;
  /// The estimate's velocity integrates the accelerations as a right sum (the seed's Q: add
  /// g dt / 2 to the flight's velocity, docs/jumps.md#metrics); false with the process noise
  /// over the step (filter.process_noise.noise_over_step), whose trapezoid has no such offset,
  /// and with interval-mean samples (jumps.interval_mean_samples), for which the right sum is
  /// exact (app::right_sum_offset).
  bool right_sum = true;
};
/// A held squat lies at least this far below standing (m); a quiet stand before a
/// countermovement jump does not.
constexpr double kSquatMinDepth_m = 0.05;

/// Rows measure_jump() reads: from this long before the take-off ...
constexpr double kJumpRowsBefore_s = 3.0;
/// ... to this long after the landing.
constexpr double kJumpRowsAfter_s = 1.5;

/// One jump from the detection and the estimate rows (time order, covering the take-off and the
/// landing; more before and after for start, lowest point, standing and end). `previous`: the
/// jump before it in the recording (its kind makes a rebound a drop jump), or null. `smoothed`
/// is copied into the row.
rec::JumpRow measure_jump(const JumpDetection& detection, const std::vector<rec::EstimateRow>& rows,
                          bool smoothed, const rec::JumpRow* previous,
                          const JumpMetricOptions& options);

/// The quick metrics of `jumptrack run` (no rows at hand): flight time, height from flight time,
/// landing peak and contact; the take-off velocity and its height from `takeoff_velocity_mps`
/// (the filtered vertical velocity at take-off) when finite; a jump from standing whose push
/// started from a held squat (`held_squat`, decided by the caller from its estimates) is a
/// squat_jump.
rec::JumpRow quick_jump(const JumpDetection& detection, double takeoff_velocity_mps,
                        double sigma_takeoff_velocity_mps, const rec::JumpRow* previous,
                        const JumpMetricOptions& options, bool held_squat = false);

/// A true jump matched to a detected one (index into the detected jumps, -1: missed).
struct JumpMatch {
  std::size_t truth = 0;
  long detected = -1;
};
/// Each true jump to the detected jump whose flight overlaps its flight most (each used once).
std::vector<JumpMatch> match_jumps(const std::vector<rec::JumpRow>& detected,
                                   const std::vector<rec::JumpRow>& truth);

/// Whether a jump's two heights, from flight time and from take-off velocity, agree: within
/// kHeightsAgree_m or 3 of their combined σ, whichever is larger. They measure the same rise
/// of a body that lands in its take-off posture; more apart, the landing posture differed or
/// the sensor moved against the body (docs/jumps.md#which-height-to-trust). A jump without
/// both (a fall) agrees.
constexpr double kHeightsAgree_m = 0.03;
struct HeightAgreement {
  bool agree = true;
  double difference_m = 0.0;  ///< h_flight - h_velocity
  double sigmas = 0.0;        ///< |difference| over the combined σ (0 when no σ)
};
HeightAgreement height_agreement(const rec::JumpRow& jump);

/// Below this rate a shank's or foot's push onto the toes (about 40 ms) is aliased in
/// instantaneous samples: h_velocity and the apex can be cm off (docs/jumps.md).
constexpr double kLegPushAliasedBelow_hz = 200.0;

/// What the recording says about how its jumps were measured, for the notes under the table.
struct JumpTableContext {
  /// the recording's nominal rate (NaN: unknown); below kLegPushAliasedBelow_hz a note says
  /// what the rate does to leg mounts
  double sample_rate_hz = std::numeric_limits<double>::quiet_NaN();
  /// smoother.covariance = "filtered": the sigmas are the filter's, upper bounds (a note)
  bool sigmas_filtered = false;
};

/// `jumptrack jumps`: a table a coach can read; with truth, the true values under each matched
/// jump and the errors (mean, RMS, max) at the end. Times relative to t0_ns.
std::string jumps_to_table(const std::vector<rec::JumpRow>& jumps,
                           const std::vector<rec::JumpRow>& truth, std::int64_t t0_ns,
                           const JumpTableContext& context = {});
/// `jumptrack jumps --json`: {"jumps": [...], "truth": [...], "errors": {...}}; each detected
/// jump has "heights_agree" (height_agreement).
std::string jumps_to_json(const std::vector<rec::JumpRow>& jumps,
                          const std::vector<rec::JumpRow>& truth, std::int64_t t0_ns);
/// `jumptrack jumps --csv`: one line per jump, the columns of table `jump` (times in s from
/// t0_ns) and heights_agree (1/0), plus truth_ columns when there is truth.
std::string jumps_to_csv(const std::vector<rec::JumpRow>& jumps,
                         const std::vector<rec::JumpRow>& truth, std::int64_t t0_ns);

}  // namespace jt::app
