// The simulated motions: "cube" (the seed's calibration movement), "jump" (jumps of a body-worn
// sensor: countermovement and squat jumps, hops, drop jumps, series with walking; postural sway
// and strap wobble) and "static" (one long rest). docs/simulator.md describes each.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "jumptrack/host_sim/status.hpp"
#include "jumptrack/host_sim/trajectory.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::sim {

/// Truth of one jump (times from the start of the motion). The metrics are those of the sensor
/// point, measured on the true trajectory (sway and wobble included) by make_jump_motion();
/// landing_saturated is filled by simulate() from the samples. NaN = does not apply.
struct JumpEvent {
  double start_s = 0.0;    ///< end of the standing rest before the jump
  double lowest_s = 0.0;   ///< bottom of the countermovement
  double takeoff_s = 0.0;  ///< acceleration reaches -g: the ballistic flight begins
  double apex_s = 0.0;
  double touchdown_s = 0.0;    ///< flight ends at the take-off height
  double end_s = 0.0;          ///< standing again, start of the next rest
  double apex_height_m = 0.0;  ///< highest point of the sensor above its standing height (0 z)
  double takeoff_velocity_mps = 0.0;     ///< vertical velocity of the sensor at take-off
  double squat_depth_m = 0.0;            ///< lowest point of the countermovement below standing
  double landing_depth_m = 0.0;          ///< lowest point after landing below standing
  double landing_peak_accel_mps2 = 0.0;  ///< peak upward kinematic acceleration at landing
  // The truth_jump metrics (jt::rec::JumpRow), measured on the full trajectory.
  std::string kind = "cmj";               ///< "cmj", "squat_jump", "drop_jump", "hop", "fall"
  double standing_begin_s = 0.0;          ///< the standing the metrics refer to: the one before the
  double standing_end_s = 0.0;            ///< jump (before the bout of hops for a hop)
  double standing_z_m = 0.0;              ///< mean sensor z over [standing_begin_s, standing_end_s]
  double flight_time_s = 0.0;             ///< touchdown - take-off
  double apex_rise_m = 0.0;               ///< highest sensor z in flight - standing_z_m
  double countermovement_depth_m = 0.0;   ///< standing_z_m - lowest z before take-off
  double peak_specific_force_mps2 = 0.0;  ///< peak |a + g| in [touchdown, end] (before clipping)
  double contact_time_s = std::numeric_limits<double>::quiet_NaN();  ///< NaN from standing
  double horizontal_displacement_m = 0.0;  ///< |p_xy(touchdown) - p_xy(take-off)|
  bool landing_saturated = false;          ///< an accelerometer axis clipped in [touchdown, end]
};

/// A motion: truth at any time t (also before 0 and after the end, where it holds still).
class Motion {
 public:
  virtual ~Motion() = default;
  virtual const std::string& name() const = 0;
  virtual MotionState evaluate(double t_s) const = 0;
  /// Natural length, including the final rest.
  virtual double duration_s() const = 0;
  /// Rests (closed intervals; the first starts at -inf, the last ends at +inf).
  virtual std::vector<Interval> rest_intervals() const = 0;
  /// Times where derivatives above the second may jump (see Trajectory::breakpoints).
  virtual std::vector<double> breakpoints() const = 0;
  /// The jumps of a "jump" motion, empty for the others.
  virtual std::vector<JumpEvent> jumps() const { return {}; }
};

/// A Motion over a Trajectory; what the factories below build.
class TrajectoryMotion final : public Motion {
 public:
  TrajectoryMotion(std::string name, Trajectory trajectory, double duration_s,
                   std::vector<JumpEvent> jumps = {});
  const std::string& name() const override { return name_; }
  MotionState evaluate(double t_s) const override { return trajectory_.evaluate(t_s); }
  double duration_s() const override { return duration_s_; }
  std::vector<Interval> rest_intervals() const override { return trajectory_.rest_intervals(); }
  std::vector<double> breakpoints() const override { return trajectory_.breakpoints(); }
  std::vector<JumpEvent> jumps() const override { return jumps_; }

 private:
  std::string name_;
  Trajectory trajectory_;
  double duration_s_;
  std::vector<JumpEvent> jumps_;
};

/// Shortest stretch without movement that counts as a rest (s).
constexpr double kMinRest_s = 0.5;

/// "cube": the holder starts on a table, is lifted, tipped by 90 degrees about a horizontal
/// axis, moved a few centimetres and put down again, six times, so that the axis pointing up
/// is +z, +y, -z, -x, -y, +x and finally +z again (every face down once). It ends where it
/// started, in the start orientation.
struct CubeOptions {
  double initial_rest_s = 3.0;  ///< filters align on it
  double rest_s = 3.0;          ///< between turns
  double final_rest_s = 3.0;
  /// Mean duration of a tip; the six tips take 0.86, 1.07, 0.93, 1.14, 1.0, 0.86 times this
  /// (peak rate 1.875 * (pi/2) / duration: 2.45 rad/s at the shortest default tip).
  double turn_duration_s = 1.4;
  double lift_height_m = 0.08;  ///< mean lift; the six lifts are 0.75 to 1.125 times this
  /// Heading of the holder about the vertical (deg); the tips follow the holder's axes.
  double yaw_deg = 0.0;
};

/// "jump": quiet standing (swaying), countermovement (squat), push-off, exact ballistic flight,
/// landing with an impact peak and strap wobble, settling back to standing; repeated, in the
/// variants of `type`. The body point is the sacrum; `mount` puts the sensor elsewhere.
struct JumpOptions {
  /// "cmj" (countermovement jumps from standing), "squat" (squat jumps: down, hold the bottom
  /// for squat_hold_s, push from rest), "hops" (all heights in one bout of repeated hops: a
  /// small knee bend of hop_depth_m, then each landing turns into the next take-off within
  /// hop_contact_s; one landing and recovery at the end), "drop" (drop jumps: standing on a
  /// box of box_height_m, step off, free fall, drop_contact_s on the floor, rebound jump of the
  /// height; climb back onto the box before the next), "series" (the heights in turn as cmj,
  /// squat, hops (a bout of three), drop, ..., with standing between and 4 s of walking after
  /// every second: steps at 2 Hz, 2 cm vertical and 2 cm lateral oscillation, 2.4 m forward).
  std::string type = "cmj";
  /// Where the sensor is: "sacrum" (the body point itself, a belt), "chest" (sternum strap: 12 cm
  /// forward, 35 cm up, tilted 10 deg), "phone" (held at the chest: 30 cm forward, 5 cm left,
  /// 30 cm up, turned 25 deg about z and 65 deg about y, twice the wobble); the lever arm turns
  /// with the trunk's lean. "shank" (front of the right shin, 25 cm above the ankle: tilts
  /// forward with the body's depth, 35 deg at 0.3 m, upright at take-off, ankle sway, wobble)
  /// and "foot" (instep, 6 cm above the floor: exactly still on the floor, heel up about the
  /// toes in the push, 45 deg at take-off, toes first then heel at landing, no sway or wobble):
  /// the leg model, types cmj, squat and hops only (docs/simulator.md#shank-and-foot). In flight
  /// every mount moves rigidly with the body. mount_quat turns the sensor further.
  std::string mount = "sacrum";
  double box_height_m = 0.3;
  double drop_contact_s = 0.25;
  double squat_hold_s = 1.0;
  double hop_contact_s = 0.2;
  double hop_depth_m = 0.08;
  int count = 3;
  double height_m = 0.3;          ///< apex of the sensor above its standing height
  std::vector<double> heights_m;  ///< one per jump; when not empty, replaces count/height_m
  double initial_rest_s = 3.0;
  double rest_s = 3.0;              ///< standing between jumps and after the last
  double squat_depth_m = 0.3;       ///< lowest point of the countermovement below standing
  double squat_duration_s = 0.6;    ///< standing to the lowest point
  double bottom_accel_mps2 = 15.0;  ///< upward acceleration at the lowest point
  /// Lowest point to take-off; 0 = automatic, 1.78 (squat depth + take-off height) / v_takeoff.
  double push_duration_s = 0.0;
  double takeoff_height_m = 0.0;  ///< sensor at take-off above standing (v_to = sqrt(2g(h - this)))
  /// Peak upward kinematic acceleration at landing, in g, for a 0.3 m fall (touchdown at
  /// 2.43 m/s); proportional to the touchdown speed (a spring-like landing). The default 7.5
  /// gives a peak specific force of about 5.3 g at 0.1 m, 8.5 g at 0.3 m, 11.6 g at 0.6 m
  /// (a sacrum mount; the wobble adds up to wobble_mps2).
  double landing_peak_g = 7.5;
  double landing_rise_s = 0.03;    ///< touchdown to the impact peak (acceleration linear in t)
  double recovery_s = 0.8;         ///< bottom of the landing back to standing
  double lean_deg = 15.0;          ///< forward pitch at the bottom of the countermovement
  double landing_lean_deg = 10.0;  ///< forward pitch while absorbing the landing
  /// Sensor orientation (w, x, y, z) while standing; the person faces +x, pitch is about +y.
  std::array<double, 4> mount_quat = {1.0, 0.0, 0.0, 0.0};

  // Realism (docs/simulator.md#realistic-standing-and-landing). Part of the true trajectory.
  /// Postural sway during every standing phase: a sum of four sinusoids (0.13, 0.27, 0.48,
  /// 0.83 Hz, amplitudes ~ 1/f, phases from `seed`), faded out (minimum-jerk, C2) over
  /// sway_fade_s before each jump and in again over sway_fade_s after it.
  bool sway = true;
  double sway_m = 0.004;            ///< RMS of the horizontal displacement (both axes together)
  double sway_vertical_m = 0.0003;  ///< RMS of the vertical displacement
  double sway_angle_deg = 0.5;      ///< RMS of each of the two tilts (about global x and y)
  double sway_fade_s = 1.0;         ///< fade length; at most half of every rest
  /// Soft-tissue / strap wobble after each landing: a damped oscillation of the sensor along
  /// (0.6, 0, 0.8) (forward and up), acceleration amplitude wobble_mps2, ramped in over one
  /// period, decaying with wobble_decay_s, faded to exactly 0 at the end of the recovery.
  bool wobble = true;
  double wobble_hz = 18.0;
  double wobble_mps2 = 3.0;
  double wobble_decay_s = 0.1;
  /// Seed of the sway phases; simulate() sets it from the run's seed (its own sub-stream, so
  /// the sensor's error draw does not depend on the motion).
  std::uint64_t seed = 0;
};

/// "static": the sensor lies still for the whole run.
struct StaticOptions {
  double duration_s = 60.0;
  std::array<double, 4> quat = {1.0, 0.0, 0.0, 0.0};  ///< (w, x, y, z), normalised
};

Result<std::unique_ptr<Motion>> make_cube_motion(const CubeOptions& options);
Result<std::unique_ptr<Motion>> make_jump_motion(const JumpOptions& options,
                                                 double gravity_mps2 = kStandardGravity_mps2);
Result<std::unique_ptr<Motion>> make_static_motion(const StaticOptions& options);

/// "cube", "jump", "static".
std::vector<std::string> motion_names();

}  // namespace jt::sim
