// Trajectory building blocks, and the kinematic consistency of every motion: velocity,
// acceleration and body rate are checked against central finite differences of position and
// orientation, across the breakpoints for continuity, and the rates are integrated back into
// the orientation.
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/host_sim/motion.hpp"
#include "jumptrack/host_sim/random.hpp"
#include "jumptrack/host_sim/trajectory.hpp"
#include "jumptrack/core/constants.hpp"
#include "sim_test_support.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::sim;

namespace {

std::unique_ptr<Motion> must(Result<std::unique_ptr<Motion>> r) {
  CHECK_TEXT(r.ok(), r.message().c_str());
  return std::move(r.value());
}

Vec3d body_rate_from_quat_derivative(const Vec4d& q, const Vec4d& q_dot) {
  // w_s = 2 vec(q* (x) dq/dt)
  return 2.0 * jt::quat_multiply(jt::quat_conjugate(q), q_dot).tail<3>();
}

bool near_any(double t, const std::vector<double>& points, double radius) {
  const auto it = std::lower_bound(points.begin(), points.end(), t - radius);
  return it != points.end() && *it <= t + radius;
}

// Central differences at random times (and before/after the motion), away from breakpoints
// where derivatives above the second jump.
// Truncation error of a central difference with step h: h^2/6 * |third derivative|.
//   velocity from position, h = 1e-5: jerk <= 2e3 m/s^3 (the landing ramp) -> 3e-8 m/s;
//   acceleration from velocity, h = 1e-5: snap <= 1e5 m/s^4 -> 2e-6 m/s^2;
//   acceleration from the second difference of position, h = 1e-4: h^2/12 * snap -> 1e-4;
//   rate from the quaternion, h = 1e-5: |q'''| <= 2e3 1/s^3 -> 3e-8 rad/s.
// Rounding adds eps * |x| / h: 3e-11 m/s, 3e-11 m/s^2, 1e-8 m/s^2 (second difference), 2e-11.
// step_scale shrinks both steps for motions with sharper pieces (the leg mounts' 40 ms toe
// lift: jerk 1.3e4 m/s^3, snap 8e5 m/s^4; at 0.3 x the steps the truncation is 11 x smaller).
void check_kinematics(const Motion& m, int samples, std::uint64_t seed, bool still_rests = true,
                      double step_scale = 1.0) {
  Rng rng(seed);
  const std::vector<double> bps = m.breakpoints();
  const double h = 1e-5 * step_scale;
  const double h2 = 1e-4 * step_scale;
  int checked = 0;
  for (int i = 0; i < samples; ++i) {
    const double t = -1.0 + (m.duration_s() + 2.0) * rng.uniform();
    if (near_any(t, bps, 2.0 * h2)) continue;
    ++checked;
    const MotionState s = m.evaluate(t);
    const MotionState sp = m.evaluate(t + h), sm = m.evaluate(t - h);
    const MotionState sp2 = m.evaluate(t + h2), sm2 = m.evaluate(t - h2);

    const Vec3d v_fd = (sp.pos_global_m - sm.pos_global_m) / (2 * h);
    const Vec3d a_fd = (sp.vel_global_mps - sm.vel_global_mps) / (2 * h);
    const Vec3d a_fd2 = (sp2.pos_global_m - 2.0 * s.pos_global_m + sm2.pos_global_m) / (h2 * h2);
    const Vec3d w_fd = body_rate_from_quat_derivative(s.quat, (sp.quat - sm.quat) / (2 * h));

    const std::string at = " at t = " + std::to_string(t) + " s";
    CHECK_TEXT((v_fd - s.vel_global_mps).norm() < 1e-7, ("velocity != dp/dt" + at).c_str());
    CHECK_TEXT((a_fd - s.accel_global_mps2).norm() < 1e-5, ("acceleration != dv/dt" + at).c_str());
    CHECK_TEXT((a_fd2 - s.accel_global_mps2).norm() < 5e-4,
               ("acceleration != d2p/dt2" + at).c_str());
    CHECK_TEXT((w_fd - s.rate_sensor_radps).norm() < 1e-6,
               ("rate != 2 vec(q* dq/dt)" + at).c_str());
    DOUBLES_EQUAL(1.0, s.quat.norm(), 1e-12);
    if (s.at_rest && still_rests) {
      CHECK(s.vel_global_mps == Vec3d::Zero());
      CHECK(s.accel_global_mps2 == Vec3d::Zero());
      CHECK(s.rate_sensor_radps == Vec3d::Zero());
    } else if (s.at_rest) {  // a body's rest: standing, swaying by millimetres
      CHECK(s.vel_global_mps.norm() < 0.03);
      CHECK(s.accel_global_mps2.norm() < 0.2);
      CHECK_TEXT(s.rate_sensor_radps.norm() < 0.1,
                 (std::to_string(t) + " " + std::to_string(s.rate_sensor_radps.norm())).c_str());
    }
  }
  CHECK(checked > samples / 2);
}

// Across every breakpoint position, velocity, acceleration, orientation and rate are
// continuous: over 2 ns they change by at most 2e-9 times their derivative.
void check_continuity(const Motion& m) {
  const double d = 1e-9;
  for (double t : m.breakpoints()) {
    const MotionState a = m.evaluate(t - d), b = m.evaluate(t + d);
    CHECK((a.pos_global_m - b.pos_global_m).norm() < 1e-8);
    CHECK((a.vel_global_mps - b.vel_global_mps).norm() < 1e-6);
    CHECK_TEXT((a.accel_global_mps2 - b.accel_global_mps2).norm() < 1e-4,
               "acceleration jumps at a breakpoint");
    CHECK(jt::quat_angle_between(a.quat, b.quat) < 1e-7);
    CHECK((a.rate_sensor_radps - b.rate_sensor_radps).norm() < 1e-5);
  }
}

// q(t + dt) = q(t) (x) exp(dtheta / 2), dtheta = Simpson's rule over the body rate: the
// filter's Omega(w) q. Rotations are about one axis at a time, so dtheta is exact up to
// dt^5 theta^(5) / 2880 per step (< 1e-12 rad here). Rates given in any other frame than the
// sensor's would compose the six cube tips in the wrong order and miss by radians.
// The leg mounts' short pitch ramps (0.1 to 0.2 s) join with jumps in the third derivative of
// the angle of up to 6e4 rad/s^3; a Simpson step over such a join errs by about J dt^3 / 100
// (6e-7 rad at 1 ms), so they integrate with dt = 0.25 ms.
void check_rates_integrate_to_orientation(const Motion& m, double dt = 1e-3) {
  Vec4d q = m.evaluate(0.0).quat;
  double max_err = 0.0;
  const long n = std::lround(m.duration_s() / dt);
  Vec3d w0 = m.evaluate(0.0).rate_sensor_radps;
  for (long k = 0; k < n; ++k) {
    const double t = static_cast<double>(k) * dt;
    const Vec3d wm = m.evaluate(t + 0.5 * dt).rate_sensor_radps;
    const MotionState end = m.evaluate(t + dt);
    const Vec3d dtheta = (w0 + 4.0 * wm + end.rate_sensor_radps) * (dt / 6.0);
    q = jt::quat_multiply(q, jt::quat_from_rotvec<double>(dtheta)).normalized();
    w0 = end.rate_sensor_radps;
    max_err = std::max(max_err, jt::quat_angle_between(q, end.quat));
  }
  CHECK_TEXT(max_err < 1e-7,
             ("integrated rates drift from the orientation by " + std::to_string(max_err) + " rad")
                 .c_str());
}

}  // namespace

TEST_GROUP(SimTrajectory){};

TEST(SimTrajectory, MinimumJerkBlend) {
  const Blend b0 = minimum_jerk(0.0), b1 = minimum_jerk(1.0), bh = minimum_jerk(0.5);
  CHECK(b0.s == 0.0 && b0.ds == 0.0 && b0.d2s == 0.0);
  CHECK(b1.s == 1.0 && b1.ds == 0.0 && b1.d2s == 0.0);
  DOUBLES_EQUAL(0.5, bh.s, 1e-15);
  DOUBLES_EQUAL(1.875, bh.ds, 1e-15);
  DOUBLES_EQUAL(0.0, bh.d2s, 1e-15);
  CHECK(minimum_jerk(-3.0).s == 0.0);
  CHECK(minimum_jerk(7.0).s == 1.0);
  const double h = 1e-6;
  for (double u = 0.05; u < 1.0; u += 0.05) {
    const Blend b = minimum_jerk(u);
    DOUBLES_EQUAL((minimum_jerk(u + h).s - minimum_jerk(u - h).s) / (2 * h), b.ds, 1e-8);
    DOUBLES_EQUAL((minimum_jerk(u + h).ds - minimum_jerk(u - h).ds) / (2 * h), b.d2s, 1e-7);
    CHECK(b.ds >= 0.0);
  }
  // Near the ends the blend is C2: s'' -> 0.
  CHECK(std::abs(minimum_jerk(1e-6).d2s) < 1e-4);
  CHECK(std::abs(minimum_jerk(1.0 - 1e-6).d2s) < 1e-4);
}

TEST(SimTrajectory, HermiteQuinticMeetsItsEndConditions) {
  Rng rng(3);
  for (int i = 0; i < 50; ++i) {
    const double T = 0.02 + rng.uniform();
    const double z0 = rng.normal(), v0 = rng.normal(), a0 = 10 * rng.normal();
    const double z1 = rng.normal(), v1 = rng.normal(), a1 = 10 * rng.normal();
    const PolySegment s = PolySegment::hermite(1.0, T, z0, v0, a0, z1, v1, a1);
    double z = 0, v = 0, a = 0;
    s.evaluate(0.0, z, v, a);
    DOUBLES_EQUAL(z0, z, 1e-12);
    DOUBLES_EQUAL(v0, v, 1e-12);
    DOUBLES_EQUAL(a0, a, 1e-12);
    s.evaluate(T, z, v, a);
    DOUBLES_EQUAL(z1, z, 1e-9);
    DOUBLES_EQUAL(v1, v, 1e-8);
    DOUBLES_EQUAL(a1, a, 1e-6);
  }
}

TEST(SimTrajectory, HermiteReproducesAParabolaAndConstantJerkIsExact) {
  const double T = 0.5, z0 = 0.1, v0 = 2.0;
  const PolySegment s =
      PolySegment::hermite(0.0, T, z0, v0, -jt::kStandardGravity_mps2,
                           z0 + v0 * T - 0.5 * jt::kStandardGravity_mps2 * T * T,
                           v0 - jt::kStandardGravity_mps2 * T, -jt::kStandardGravity_mps2);
  for (int k = 3; k < 6; ++k) DOUBLES_EQUAL(0.0, s.c[k], 1e-9);
  const PolySegment f = PolySegment::constant_jerk(0.0, T, z0, v0, -jt::kStandardGravity_mps2, 0.0);
  for (double tau = 0.0; tau <= T; tau += 0.01) {
    double z = 0, v = 0, a = 0;
    f.evaluate(tau, z, v, a);
    CHECK(a == -jt::kStandardGravity_mps2);  // bit for bit
    DOUBLES_EQUAL(z0 + v0 * tau - 0.5 * jt::kStandardGravity_mps2 * tau * tau, z, 1e-14);
    DOUBLES_EQUAL(v0 - jt::kStandardGravity_mps2 * tau, v, 1e-14);
  }
}

TEST(SimTrajectory, RotationAboutAGlobalAxisComposesOnTheLeft) {
  const Vec4d q0 = jt::quat_from_euler_zyx(0.3, -0.2, 0.7);
  Trajectory traj(q0);
  const Vec3d axis_g = Vec3d(1.0, 2.0, -0.5).normalized();
  const double angle = 1.2, t0 = 1.0, T = 1.5;
  traj.add_rotation(t0, T, axis_g, angle);
  traj.finalize(kMinRest_s);
  // End: exp(angle axis_g / 2) (x) q0, an independent composition in the global frame.
  const Vec4d q_end = jt::quat_multiply(jt::quat_from_rotvec<double>(angle * axis_g), q0);
  CHECK(jt::quat_angle_between(q_end, traj.evaluate(t0 + T + 1.0).quat) < 1e-12);
  // Mid-way: rate = theta'(t) * axis in the sensor frame; theta'(mid) = 1.875 angle / T.
  const MotionState mid = traj.evaluate(t0 + 0.5 * T);
  const Vec3d axis_s = jt::rotation_sensor_to_global(q0).transpose() * axis_g;
  CHECK((mid.rate_sensor_radps - 1.875 * angle / T * axis_s).norm() < 1e-12);
  // The rate seen in the global frame is along the fixed global axis all the time.
  for (double t = t0 + 0.1; t < t0 + T; t += 0.1) {
    const MotionState s = traj.evaluate(t);
    const Vec3d w_g = jt::rotation_sensor_to_global(s.quat) * s.rate_sensor_radps;
    CHECK(w_g.cross(axis_g).norm() < 1e-12);
  }
}

TEST(SimTrajectory, RestsAreTheLongGapsBetweenActivities) {
  Trajectory traj;
  traj.add_move(1.0, 1.0, Vec3d(0.1, 0.0, 0.0));     // [1, 2]
  traj.add_move(2.2, 1.0, Vec3d(0.0, 0.1, 0.0));     // gap 0.2 s: no rest
  traj.add_rotation(5.0, 1.0, Vec3d(0, 0, 1), 1.0);  // gap 1.8 s: rest
  traj.finalize(0.5);
  const std::vector<Interval>& r = traj.rest_intervals();
  LONGS_EQUAL(3, r.size());
  DOUBLES_EQUAL(1.0, r[0].end_s, 0.0);
  DOUBLES_EQUAL(3.2, r[1].begin_s, 1e-15);
  DOUBLES_EQUAL(5.0, r[1].end_s, 0.0);
  DOUBLES_EQUAL(6.0, r[2].begin_s, 0.0);
  CHECK(traj.evaluate(0.5).at_rest);
  CHECK(!traj.evaluate(2.1).at_rest);  // the short gap
  CHECK(traj.evaluate(2.1).vel_global_mps.norm() == 0.0);
  CHECK(traj.evaluate(4.0).at_rest);
  CHECK(!traj.evaluate(5.5).at_rest);
  CHECK(traj.evaluate(100.0).at_rest);
  CHECK((traj.evaluate(100.0).pos_global_m - Vec3d(0.1, 0.1, 0.0)).norm() < 1e-15);
}

TEST_GROUP(SimKinematics){};

TEST(SimKinematics, CubeDerivativesMatchFiniteDifferences) {
  check_kinematics(*must(make_cube_motion(CubeOptions{})), 3000, 1);
  CubeOptions yawed;
  yawed.yaw_deg = 37.0;
  yawed.turn_duration_s = 1.0;
  check_kinematics(*must(make_cube_motion(yawed)), 1000, 2);
}

TEST(SimKinematics, JumpDerivativesMatchFiniteDifferences) {
  check_kinematics(*must(make_jump_motion(JumpOptions{})), 3000, 3, false);
  JumpOptions still;
  still.sway = false;
  still.wobble = false;
  check_kinematics(*must(make_jump_motion(still)), 1000, 5);
  JumpOptions o;
  o.heights_m = {0.2, 0.45};
  o.takeoff_height_m = 0.05;
  o.mount_quat = {0.9, 0.1, -0.3, 0.2};
  o.seed = 11;
  check_kinematics(*must(make_jump_motion(o)), 1000, 4, false);
  JumpOptions squat;
  squat.type = "squat";
  check_kinematics(*must(make_jump_motion(squat)), 1000, 6, false);
  JumpOptions hops;
  hops.type = "hops";
  hops.heights_m = {0.1, 0.3, 0.2};
  check_kinematics(*must(make_jump_motion(hops)), 1000, 7, false);
  JumpOptions drop;
  drop.type = "drop";
  drop.count = 2;
  check_kinematics(*must(make_jump_motion(drop)), 1000, 8, false);
  check_continuity(*must(make_jump_motion(drop)));
  JumpOptions series;
  series.type = "series";
  series.heights_m = {0.3, 0.2, 0.25, 0.3, 0.2};
  check_kinematics(*must(make_jump_motion(series)), 2000, 9, false);
  check_continuity(*must(make_jump_motion(series)));
  check_rates_integrate_to_orientation(*must(make_jump_motion(series)));
  for (const char* mount : {"chest", "phone"}) {
    JumpOptions m;
    m.mount = mount;
    m.count = 2;
    check_kinematics(*must(make_jump_motion(m)), 1000, 10, false);
    check_continuity(*must(make_jump_motion(m)));
    check_rates_integrate_to_orientation(*must(make_jump_motion(m)));
  }
}

// The shank and foot mounts (leg model): every type they support, two heights, a take-off
// above standing and a turned sensor. At the foot a rest is exactly still.
TEST(SimKinematics, LegMountDerivativesMatchFiniteDifferences) {
  std::uint64_t seed = 20;
  for (const char* mount : {"shank", "foot"}) {
    const bool still = std::string(mount) == "foot";
    for (const char* type : {"cmj", "squat", "hops"}) {
      JumpOptions m;
      m.mount = mount;
      m.type = type;
      m.heights_m = std::string(type) == "hops" ? std::vector<double>{0.1, 0.3, 0.2}
                                                : std::vector<double>{0.2, 0.45};
      m.seed = seed;
      check_kinematics(*must(make_jump_motion(m)), 1500, ++seed, still, 0.15);
      check_continuity(*must(make_jump_motion(m)));
      check_rates_integrate_to_orientation(*must(make_jump_motion(m)), 2.5e-4);
    }
    JumpOptions o;
    o.mount = mount;
    o.heights_m = {0.25, 0.5};
    o.takeoff_height_m = 0.05;  // the body crosses standing height inside the push
    o.mount_quat = {0.9, 0.1, -0.3, 0.2};
    o.seed = 12;
    check_kinematics(*must(make_jump_motion(o)), 1500, ++seed, still, 0.15);
    check_continuity(*must(make_jump_motion(o)));
    check_rates_integrate_to_orientation(*must(make_jump_motion(o)), 2.5e-4);
  }
}

TEST(SimKinematics, StaticIsStill) {
  StaticOptions o;
  o.duration_s = 5.0;
  o.quat = {0.2, 0.3, -0.4, 0.5};
  const std::unique_ptr<Motion> m = must(make_static_motion(o));
  check_kinematics(*m, 200, 5);
  const Vec4d q = Vec4d(0.2, 0.3, -0.4, 0.5).normalized();
  for (double t = 0.0; t < 5.0; t += 0.37) {
    const MotionState s = m->evaluate(t);
    CHECK(s.at_rest);
    CHECK(jt::quat_angle_between(q, s.quat) < 1e-12);
  }
}

TEST(SimKinematics, ContinuousAcrossBreakpoints) {
  check_continuity(*must(make_cube_motion(CubeOptions{})));
  check_continuity(*must(make_jump_motion(JumpOptions{})));
  JumpOptions hops;
  hops.type = "hops";
  check_continuity(*must(make_jump_motion(hops)));
}

TEST(SimKinematics, IntegratedRatesReproduceTheOrientation) {
  check_rates_integrate_to_orientation(*must(make_cube_motion(CubeOptions{})));
  check_rates_integrate_to_orientation(*must(make_jump_motion(JumpOptions{})));
}
