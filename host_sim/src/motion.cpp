#include "jumptrack/host_sim/motion.hpp"

#include <cmath>
#include <sstream>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::sim {

namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

Status check_range(const char* name, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return Status::success();
  return Status::failure(std::string(name) + " = " + fmt(value) + " is out of range; expected " +
                         fmt(lo) + " to " + fmt(hi));
}

Result<Vec4d> unit_quat(const char* name, const std::array<double, 4>& q) {
  const Vec4d v(q[0], q[1], q[2], q[3]);
  const double n = v.norm();
  if (!std::isfinite(n) || n < 1e-6) {
    return Status::failure(std::string(name) +
                           " must be a non-zero (w, x, y, z) quaternion; it is normalised");
  }
  return Vec4d(v / n);
}

// The six tips of the cube, about axes of the holder's heading frame (x, y horizontal); the
// axis pointing up goes +z, +y, -x, -z, -y, +x, +z. All by +90 deg.
struct CubeTip {
  int axis;  // 0 = x, 1 = y
  double duration_factor;
  double lift_factor;
  double shift_x_m;  // holder moved on the table during the tip (heading frame)
  double shift_y_m;
};
constexpr CubeTip kCubeTips[6] = {
    {0, 0.86, 1.0, 0.04, 0.01},     {1, 1.07, 0.75, -0.02, 0.03}, {0, 0.93, 1.125, 0.03, -0.02},
    {1, 1.14, 0.875, -0.04, -0.03}, {0, 1.0, 1.0, 0.01, 0.02},    {1, 0.86, 1.125, -0.02, -0.01},
};

}  // namespace

TrajectoryMotion::TrajectoryMotion(std::string name, Trajectory trajectory, double duration_s,
                                   std::vector<JumpEvent> jumps)
    : name_(std::move(name)),
      trajectory_(std::move(trajectory)),
      duration_s_(duration_s),
      jumps_(std::move(jumps)) {}

std::vector<std::string> motion_names() { return {"cube", "jump", "static"}; }

Result<std::unique_ptr<Motion>> make_cube_motion(const CubeOptions& o) {
  for (const Status& s : {check_range("cube.initial_rest_s", o.initial_rest_s, kMinRest_s, 1e5),
                          check_range("cube.rest_s", o.rest_s, kMinRest_s, 1e5),
                          check_range("cube.final_rest_s", o.final_rest_s, 0.0, 1e5),
                          check_range("cube.turn_duration_s", o.turn_duration_s, 0.2, 20.0),
                          check_range("cube.lift_height_m", o.lift_height_m, 0.0, 1.0),
                          check_range("cube.yaw_deg", o.yaw_deg, -360.0, 360.0)}) {
    if (!s.ok()) return Status(s);
  }
  const double yaw = o.yaw_deg * kDegToRad;
  const Vec3d heading_x(std::cos(yaw), std::sin(yaw), 0.0);
  const Vec3d heading_y(-std::sin(yaw), std::cos(yaw), 0.0);
  const Vec3d up(0.0, 0.0, 1.0);

  Trajectory traj(Vec4d(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)));
  double t = o.initial_rest_s;
  for (const CubeTip& tip : kCubeTips) {
    const double T = o.turn_duration_s * tip.duration_factor;
    const double lift = o.lift_height_m * tip.lift_factor;
    // Lift, tip (starting while still rising), shift on the way, put down after the tip.
    if (lift > 0.0) traj.add_move(t, 0.6, lift * up);
    traj.add_move(t + 0.3, T + 0.4, tip.shift_x_m * heading_x + tip.shift_y_m * heading_y);
    traj.add_rotation(t + 0.45, T, tip.axis == 0 ? heading_x : heading_y, 0.5 * kPi);
    if (lift > 0.0) traj.add_move(t + 0.35 + T, 0.6, -lift * up);
    t = traj.activity_end_s() + o.rest_s;
  }
  const double duration = traj.activity_end_s() + o.final_rest_s;
  traj.finalize(kMinRest_s);
  return std::unique_ptr<Motion>(
      std::make_unique<TrajectoryMotion>("cube", std::move(traj), duration));
}

Result<std::unique_ptr<Motion>> make_jump_motion(const JumpOptions& o, double g) {
  std::vector<double> heights = o.heights_m;
  if (heights.empty()) {
    if (o.count < 1 || o.count > 1000) {
      return Status::failure("jump.count = " + std::to_string(o.count) +
                             " is out of range; expected 1 to 1000 (or give jump.heights_m)");
    }
    heights.assign(static_cast<std::size_t>(o.count), o.height_m);
  }
  for (const Status& s : {check_range("gravity_mps2", g, 1.0, 30.0),
                          check_range("jump.initial_rest_s", o.initial_rest_s, kMinRest_s, 1e5),
                          check_range("jump.rest_s", o.rest_s, kMinRest_s, 1e5),
                          check_range("jump.squat_depth_m", o.squat_depth_m, 0.01, 1.0),
                          check_range("jump.squat_duration_s", o.squat_duration_s, 0.1, 5.0),
                          check_range("jump.bottom_accel_mps2", o.bottom_accel_mps2, 0.0, 100.0),
                          check_range("jump.push_duration_s", o.push_duration_s, 0.0, 5.0),
                          check_range("jump.takeoff_height_m", o.takeoff_height_m, 0.0, 0.5),
                          check_range("jump.landing_peak_g", o.landing_peak_g, 1.5, 50.0),
                          check_range("jump.landing_rise_s", o.landing_rise_s, 0.005, 0.5),
                          check_range("jump.recovery_s", o.recovery_s, 0.3, 10.0),
                          check_range("jump.lean_deg", o.lean_deg, -45.0, 45.0),
                          check_range("jump.landing_lean_deg", o.landing_lean_deg, -45.0, 45.0)}) {
    if (!s.ok()) return Status(s);
  }
  for (double h : heights) {
    Status s = check_range("jump height", h, o.takeoff_height_m + 0.005, 2.0);
    if (!s.ok()) return s;
  }
  Result<Vec4d> mount = unit_quat("jump.mount_quat", o.mount_quat);
  if (!mount.ok()) return Status(mount);

  Trajectory traj(mount.value());
  const Vec3d pitch_axis(0.0, 1.0, 0.0);  // +y: the person's left; +angle leans forward
  const double D = o.squat_depth_m;
  const double zf = o.takeoff_height_m;
  const double v_ref = std::sqrt(2.0 * g * 0.3);  // touchdown speed of a 0.3 m jump
  // Acceleration at the bottom of the landing squat: 0, so the rise back to standing is a plain
  // minimum-jerk move (monotone for any depth).
  const double a_bottom_landing = 0.0;
  std::vector<JumpEvent> events;

  // Shape check of a piece: the sign of v must not change inside (no overshoot).
  auto monotone = [](const PolySegment& s, double sign) {
    for (int i = 1; i < 200; ++i) {
      double z = 0.0, v = 0.0, a = 0.0;
      s.evaluate(s.duration_s * i / 200.0, z, v, a);
      if (sign * v < -1e-9) return false;
    }
    return true;
  };

  double t = o.initial_rest_s;
  for (double h : heights) {
    JumpEvent ev;
    const double v_to = std::sqrt(2.0 * g * (h - zf));
    const double T_push = o.push_duration_s > 0.0 ? o.push_duration_s : 1.78 * (D + zf) / v_to;
    const double T_flight = 2.0 * v_to / g;

    ev.start_s = t;
    const PolySegment down =
        PolySegment::hermite(t, o.squat_duration_s, 0.0, 0.0, 0.0, -D, 0.0, o.bottom_accel_mps2);
    ev.lowest_s = down.end_s();
    const PolySegment push =
        PolySegment::hermite(ev.lowest_s, T_push, -D, 0.0, o.bottom_accel_mps2, zf, v_to, -g);
    ev.takeoff_s = push.end_s();
    const PolySegment flight =
        PolySegment::constant_jerk(ev.takeoff_s, T_flight, zf, v_to, -g, 0.0);
    ev.touchdown_s = flight.end_s();
    // Impact: acceleration linear from -g to the peak, then linear down until v = 0.
    // Peak proportional to the touchdown speed (a spring-like landing: a_peak = v omega).
    const double A = o.landing_peak_g * g * v_to / v_ref;
    const double T_rise = o.landing_rise_s;
    const PolySegment rise =
        PolySegment::constant_jerk(ev.touchdown_s, T_rise, zf, -v_to, -g, (A + g) / T_rise);
    double z4 = 0.0, v4 = 0.0, a4 = 0.0;
    rise.evaluate(T_rise, z4, v4, a4);
    if (!(v4 < 0.0)) {
      return Status::failure("jump: the landing peak (landing_peak_g = " + fmt(o.landing_peak_g) +
                             ", landing_rise_s = " + fmt(T_rise) + ") stops the fall from " +
                             fmt(h) + " m before the peak; lower either");
    }
    const double T_absorb = -2.0 * v4 / (A + a_bottom_landing);
    const PolySegment absorb = PolySegment::constant_jerk(rise.end_s(), T_absorb, z4, v4, A,
                                                          (a_bottom_landing - A) / T_absorb);
    double z5 = 0.0, v5 = 0.0, a5 = 0.0;
    absorb.evaluate(T_absorb, z5, v5, a5);
    const PolySegment recover =
        PolySegment::hermite(absorb.end_s(), o.recovery_s, z5, 0.0, a5, 0.0, 0.0, 0.0);
    ev.end_s = recover.end_s();

    if (!monotone(down, -1.0) || !monotone(push, 1.0)) {
      return Status::failure(
          "jump: squat_depth_m = " + fmt(D) + ", squat_duration_s = " + fmt(o.squat_duration_s) +
          ", bottom_accel_mps2 = " + fmt(o.bottom_accel_mps2) + " and push duration " +
          fmt(T_push) + " s give a countermovement that overshoots; change them");
    }
    if (z5 >= 0.0) {
      return Status::failure("jump: the landing from " + fmt(h) +
                             " m with takeoff_height_m = " + fmt(zf) +
                             " does not come down below standing height; lower "
                             "takeoff_height_m or raise the jump height");
    }
    if (!monotone(recover, 1.0)) {
      return Status::failure("jump: recovery_s = " + fmt(o.recovery_s) +
                             " overshoots standing height after landing; shorten it");
    }
    for (const PolySegment* piece : {&down, &push, &flight, &rise, &absorb, &recover}) {
      traj.add_vertical(*piece);
    }

    if (o.lean_deg != 0.0) {
      traj.add_rotation(ev.start_s, o.squat_duration_s, pitch_axis, o.lean_deg * kDegToRad);
      traj.add_rotation(ev.lowest_s, T_push, pitch_axis, -o.lean_deg * kDegToRad);
    }
    if (o.landing_lean_deg != 0.0) {
      const double t_upright = absorb.end_s() + 0.15;
      traj.add_rotation(ev.touchdown_s, t_upright - ev.touchdown_s, pitch_axis,
                        o.landing_lean_deg * kDegToRad);
      traj.add_rotation(t_upright, ev.end_s - t_upright, pitch_axis,
                        -o.landing_lean_deg * kDegToRad);
    }

    const double tau_apex = v_to / g;
    double z_apex = 0.0, v_apex = 0.0, a_apex = 0.0;
    flight.evaluate(tau_apex, z_apex, v_apex, a_apex);
    ev.apex_s = ev.takeoff_s + tau_apex;
    ev.apex_height_m = z_apex;
    ev.takeoff_velocity_mps = v_to;
    ev.squat_depth_m = D;
    ev.landing_depth_m = -z5;
    ev.landing_peak_accel_mps2 = A;
    events.push_back(ev);
    t = ev.end_s + o.rest_s;
  }
  const double duration = traj.activity_end_s() + o.rest_s;
  traj.finalize(kMinRest_s);
  return std::unique_ptr<Motion>(
      std::make_unique<TrajectoryMotion>("jump", std::move(traj), duration, std::move(events)));
}

Result<std::unique_ptr<Motion>> make_static_motion(const StaticOptions& o) {
  Status s = check_range("static.duration_s", o.duration_s, 1e-3, 1e7);
  if (!s.ok()) return s;
  Result<Vec4d> q = unit_quat("static.quat", o.quat);
  if (!q.ok()) return Status(q);
  Trajectory traj(q.value());
  traj.finalize(kMinRest_s);
  return std::unique_ptr<Motion>(
      std::make_unique<TrajectoryMotion>("static", std::move(traj), o.duration_s));
}

}  // namespace jt::sim
