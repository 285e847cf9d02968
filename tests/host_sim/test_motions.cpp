// The motions against their specification: the cube shows every face down with long rests
// between turns and ends where it started; the jump has exact ballistic flights of the
// configured height and an impact at landing; options are validated.
#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "sim_test_support.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>
#include "jumptrack/core/constants.hpp"

using namespace jt::sim;
using namespace jt::sim::test;

namespace {

Vec3d pos_of(const MotionState& s) { return s.pos_global_m; }

// The jump as it was before the realism: perfectly still rests, no wobble.
void still_jump(SimOptions& o) {
  o.jump.sway = false;
  o.jump.wobble = false;
}

}  // namespace

TEST_GROUP(SimCube){};

TEST(SimCube, EveryFaceDownAtLeastOnceWithLongRestsBetweenTurns) {
  SimOptions o;
  o.motion = "cube";
  o.rate_hz = 200.0;
  const SimResult r = run_ok(o);
  const auto& tr = r.truth;
  const auto rests = runs(tr.size(), [&](std::size_t i) { return tr[i].at_rest; });
  std::set<std::string> up_axes;
  std::vector<std::string> sequence;
  for (const auto& [first, last] : rests) {
    const std::string up = axis_up(quat(tr[first]));
    CHECK_TEXT(!up.empty(), "a rest with no sensor axis vertical");
    CHECK(axis_up(quat(tr[last])) == up);
    up_axes.insert(up);
    sequence.push_back(up);
  }
  // Six turns: initial rest, five rests between turns, final rest.
  LONGS_EQUAL(7, rests.size());
  LONGS_EQUAL(6, up_axes.size());  // each of +-x, +-y, +-z pointed up once, so each face down
  for (std::size_t k = 1; k < sequence.size(); ++k) CHECK(sequence[k] != sequence[k - 1]);

  const double dt = 1.0 / o.rate_hz;
  const double initial = static_cast<double>(rests.front().second - rests.front().first) * dt;
  CHECK(rests.front().first == 0);
  CHECK(initial >= 3.0 - 1e-9);
  for (std::size_t k = 1; k + 1 < rests.size(); ++k) {
    const double len = static_cast<double>(rests[k].second - rests[k].first) * dt;
    CHECK_TEXT(len >= 2.0, "rest between turns shorter than 2 s");
  }
  // Turns between rests last 1 to 3 s (lift, tip, put down), rates up to a few rad/s.
  double max_rate = 0.0;
  for (std::size_t k = 0; k + 1 < rests.size(); ++k) {
    const double gap = static_cast<double>(rests[k + 1].first - rests[k].second) * dt;
    CHECK(gap > 1.0 && gap < 3.5);
  }
  for (const auto& s : tr) max_rate = std::max(max_rate, rate(s).norm());
  CHECK(max_rate > 1.0 && max_rate < 6.0);
}

TEST(SimCube, LiftsAndHandMovementsAreSmallAndItEndsNearTheStart) {
  SimOptions o;
  o.motion = "cube";
  o.rate_hz = 200.0;
  const SimResult r = run_ok(o);
  double z_max = 0.0, horizontal_max = 0.0;
  for (const auto& s : r.truth) {
    z_max = std::max(z_max, s.pos_global_m[2]);
    horizontal_max = std::max(horizontal_max, std::hypot(s.pos_global_m[0], s.pos_global_m[1]));
    CHECK(s.pos_global_m[2] >= -1e-12);                         // never below the table
    if (s.at_rest) CHECK(std::abs(s.pos_global_m[2]) < 1e-12);  // rests on the table
  }
  CHECK(z_max > 0.05 && z_max < 0.15);
  CHECK(horizontal_max > 0.01 && horizontal_max < 0.2);
  const auto& first = r.truth.front();
  const auto& last = r.truth.back();
  CHECK((pos(last) - pos(first)).norm() < 0.05);
  CHECK(jt::quat_angle_between(quat(first), quat(last)) < 1.0 * jt::kDegToRad);
  CHECK(last.at_rest);
}

TEST(SimCube, YawedHolderStillShowsEveryFace) {
  SimOptions o;
  o.motion = "cube";
  o.rate_hz = 100.0;
  o.cube.yaw_deg = 50.0;
  o.cube.rest_s = 2.0;
  const SimResult r = run_ok(o);
  std::set<std::string> up_axes;
  for (const auto& s : r.truth) {
    if (s.at_rest) up_axes.insert(axis_up(quat(s)));
  }
  LONGS_EQUAL(6, up_axes.size());
  CHECK(up_axes.count("") == 0);
}

TEST(SimCube, BadOptionsAreRejectedWithTheName) {
  SimOptions o;
  o.motion = "cube";
  o.cube.rest_s = 0.1;
  Result<SimResult> r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("cube.rest_s", r.message().c_str());
}

TEST_GROUP(SimJump){};

TEST(SimJump, ApexHeightsAndExactBallisticFlight) {
  SimOptions o;
  o.motion = "jump";
  still_jump(o);
  const SimResult r = run_ok(o);
  const auto& tr = r.truth;
  // Flight = the sensor above its standing height (take-off is at standing height by default;
  // 1 um keeps rounding noise of the pieces that end at standing height out).
  const auto flights = runs(tr.size(), [&](std::size_t i) { return tr[i].pos_global_m[2] > 1e-6; });
  LONGS_EQUAL(3, flights.size());
  LONGS_EQUAL(3, r.jump_heights_m.size());
  for (const auto& [first, last] : flights) {
    double apex = 0.0;
    for (std::size_t i = first; i <= last; ++i) {
      apex = std::max(apex, tr[i].pos_global_m[2]);
      CHECK(tr[i].accel_global_mps2[0] == 0.0);
      CHECK(tr[i].accel_global_mps2[1] == 0.0);
      DOUBLES_EQUAL(-jt::kStandardGravity_mps2, tr[i].accel_global_mps2[2], 1e-12);
      CHECK(rate(tr[i]).norm() == 0.0);
      CHECK(!tr[i].at_rest);
    }
    DOUBLES_EQUAL(0.3, apex, 1e-3);
    // Flight time of a 0.3 m jump: 2 sqrt(2 h / g) = 0.4947 s.
    DOUBLES_EQUAL(2.0 * std::sqrt(2.0 * 0.3 / jt::kStandardGravity_mps2),
                  static_cast<double>(last - first + 1) * 1e-3, 2e-3);
  }
  for (double h : r.jump_heights_m) DOUBLES_EQUAL(0.3, h, 1e-9);
}

TEST(SimJump, TakeoffVelocityAndAccelerationReachMinusGContinuously) {
  Result<std::unique_ptr<Motion>> m = make_jump_motion(JumpOptions{});
  CHECK(m.ok());
  const std::vector<JumpEvent> jumps = m.value()->jumps();
  LONGS_EQUAL(3, jumps.size());
  for (const JumpEvent& j : jumps) {
    const MotionState before = m.value()->evaluate(j.takeoff_s - 1e-7);
    const MotionState after = m.value()->evaluate(j.takeoff_s + 1e-7);
    DOUBLES_EQUAL(std::sqrt(2.0 * jt::kStandardGravity_mps2 * 0.3), after.vel_global_mps(2), 1e-5);
    DOUBLES_EQUAL(-jt::kStandardGravity_mps2, before.accel_global_mps2(2), 1e-2);
    CHECK(after.accel_global_mps2(2) == -jt::kStandardGravity_mps2);
    const MotionState land_before = m.value()->evaluate(j.touchdown_s - 1e-7);
    const MotionState land_after = m.value()->evaluate(j.touchdown_s + 1e-7);
    CHECK(land_before.accel_global_mps2(2) == -jt::kStandardGravity_mps2);
    DOUBLES_EQUAL(-jt::kStandardGravity_mps2, land_after.accel_global_mps2(2), 1e-2);
    DOUBLES_EQUAL(-std::sqrt(2.0 * jt::kStandardGravity_mps2 * 0.3), land_after.vel_global_mps(2),
                  1e-5);
    DOUBLES_EQUAL(0.3, m.value()->evaluate(j.apex_s).pos_global_m(2), 1e-12);
  }
}

TEST(SimJump, CountermovementAndLandingImpact) {
  SimOptions o;
  o.motion = "jump";
  still_jump(o);
  const SimResult r = run_ok(o);
  const auto& tr = r.truth;
  for (const JumpEvent& j : r.jumps) {
    const auto in = [&](double a, double b) {
      return std::make_pair(static_cast<std::size_t>(a * 1000.0),
                            static_cast<std::size_t>(b * 1000.0));
    };
    // Squat: down about 0.3 m, with a small forward pitch.
    double z_min = 0.0, pitch_max = 0.0;
    const auto [s0, s1] = in(j.start_s, j.takeoff_s);
    for (std::size_t i = s0; i <= s1; ++i) {
      z_min = std::min(z_min, tr[i].pos_global_m[2]);
      pitch_max = std::max(pitch_max, std::acos(std::min(1.0, up_in_sensor(quat(tr[i]))(2))));
    }
    DOUBLES_EQUAL(-0.3, z_min, 1e-3);
    CHECK(pitch_max > 5.0 * jt::kDegToRad && pitch_max < 30.0 * jt::kDegToRad);
    // Landing: several g upward within about 50-150 ms of touchdown.
    double a_peak = 0.0;
    std::size_t above_g = 0;
    const auto [l0, l1] = in(j.touchdown_s, j.end_s);
    for (std::size_t i = l0; i <= l1; ++i) {
      a_peak = std::max(a_peak, tr[i].accel_global_mps2[2]);
      if (tr[i].accel_global_mps2[2] > jt::kStandardGravity_mps2) ++above_g;
    }
    CHECK(a_peak > 3.0 * jt::kStandardGravity_mps2 && a_peak < 8.0 * jt::kStandardGravity_mps2);
    CHECK(above_g >= 40 && above_g <= 150);
    // Then standing again, at rest, at the start height.
    const auto& stand =
        tr[std::min(tr.size() - 1, static_cast<std::size_t>(j.end_s * 1000.0) + 10)];
    CHECK(stand.at_rest);
    DOUBLES_EQUAL(0.0, stand.pos_global_m[2], 1e-12);
  }
  // Rests between jumps.
  const auto rests = runs(tr.size(), [&](std::size_t i) { return tr[i].at_rest; });
  LONGS_EQUAL(4, rests.size());
  for (const auto& [first, last] : rests)
    CHECK(static_cast<double>(last - first) * 1e-3 >= 3.0 - 2e-3);
}

TEST(SimJump, PerJumpHeightsAndTakeoffAboveStanding) {
  SimOptions o;
  o.motion = "jump";
  still_jump(o);
  o.rate_hz = 2000.0;
  o.jump.heights_m = {0.2, 0.35, 0.5, 0.25};
  o.jump.takeoff_height_m = 0.05;
  o.jump.rest_s = 2.0;
  const SimResult r = run_ok(o);
  const auto& tr = r.truth;
  const auto flights = runs(tr.size(), [&](std::size_t i) {
    return std::abs(tr[i].accel_global_mps2[2] + jt::kStandardGravity_mps2) < 1e-12 &&
           tr[i].pos_global_m[2] > 0.05;
  });
  LONGS_EQUAL(4, flights.size());
  for (std::size_t k = 0; k < flights.size(); ++k) {
    double apex = 0.0;
    for (std::size_t i = flights[k].first; i <= flights[k].second; ++i) {
      apex = std::max(apex, tr[i].pos_global_m[2]);
    }
    DOUBLES_EQUAL(o.jump.heights_m[k], apex, 1e-3);
    DOUBLES_EQUAL(o.jump.heights_m[k], r.jump_heights_m[k], 1e-9);
    DOUBLES_EQUAL(std::sqrt(2.0 * jt::kStandardGravity_mps2 * (o.jump.heights_m[k] - 0.05)),
                  r.jumps[k].takeoff_velocity_mps, 1e-12);
  }
}

TEST(SimJump, BadOptionsAreRejectedWithTheName) {
  SimOptions o;
  o.motion = "jump";
  still_jump(o);
  o.jump.count = 0;
  Result<SimResult> r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("jump.count", r.message().c_str());
  o.jump.count = 2;
  o.jump.landing_peak_g = 100.0;
  r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("landing_peak_g", r.message().c_str());
  o.jump.landing_peak_g = 5.0;
  o.jump.takeoff_height_m = 0.1;
  o.jump.heights_m = {0.3};  // lands on the toes and never gets below standing
  r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("takeoff_height_m", r.message().c_str());
  o.jump.takeoff_height_m = 0.0;
  o.jump.heights_m = {0.3, -0.1};
  r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("height", r.message().c_str());
}

TEST_GROUP(SimStatic){};

TEST(SimStatic, RestsInTheGivenOrientationForTheGivenTime) {
  SimOptions o;
  o.motion = "static";
  o.still.duration_s = 4.0;
  o.still.quat = {0.0, 1.0, 0.0, 0.0};  // upside down: sensor -z up
  const SimResult r = run_ok(o);
  LONGS_EQUAL(4000, r.imu.size());
  for (const auto& s : r.truth) {
    CHECK(s.at_rest);
    CHECK(axis_up(quat(s)) == "-z");
    CHECK(pos(s).norm() == 0.0 && vel(s).norm() == 0.0 && acc(s).norm() == 0.0);
  }
}

// The realism of the jump motion (docs/simulator.md#realistic-standing-and-landing): sway while
// standing, wobble after landing, landing peaks, and the sensor's errors independent of it.
TEST_GROUP(SimJumpRealism){};

TEST(SimJumpRealism, StandingSwaysMillimetresAtLowFrequencyAndStopsForTheFlight) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 100.0;
  o.jump.count = 1;
  o.jump.initial_rest_s = 120.0;  // long enough for the RMS of 0.13 Hz content
  const SimResult r = run_ok(o);
  const auto& tr = r.truth;
  const JumpEvent& j = r.jumps.at(0);
  // The standing before the jump, without its fade.
  const std::size_t n = static_cast<std::size_t>((j.start_s - o.jump.sway_fade_s) * o.rate_hz);
  Vec3d mean = Vec3d::Zero();
  for (std::size_t i = 0; i < n; ++i) mean += pos(tr[i]);
  mean /= static_cast<double>(n);
  double h2 = 0.0, z2 = 0.0, v2 = 0.0, a2 = 0.0, tilt2 = 0.0;
  std::size_t still = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3d d = pos(tr[i]) - mean;
    h2 += d.head<2>().squaredNorm();
    z2 += d(2) * d(2);
    v2 += vel(tr[i]).squaredNorm();
    a2 += acc(tr[i]).squaredNorm();
    tilt2 += std::pow(std::acos(std::min(1.0, up_in_sensor(quat(tr[i]))(2))), 2);
    if (vel(tr[i]).norm() == 0.0) ++still;
    CHECK(tr[i].at_rest);  // a body's rest: standing, not still
  }
  const double N = static_cast<double>(n);
  const double h_rms = std::sqrt(h2 / N), z_rms = std::sqrt(z2 / N);
  CHECK_TEXT(h_rms > 0.003 && h_rms < 0.005, std::to_string(h_rms).c_str());  // 4 mm
  CHECK(z_rms > 1e-4 && z_rms < 1e-3);                                        // < 1 mm
  CHECK(std::sqrt(v2 / N) > 0.001 && std::sqrt(v2 / N) < 0.01);               // a few mm/s
  CHECK(std::sqrt(a2 / N) < 0.1);  // no high-frequency content
  // Tilt of the vertical: two axes of 0.5 deg RMS each.
  const double tilt_rms_deg = std::sqrt(tilt2 / N) / jt::kDegToRad;
  CHECK_TEXT(tilt_rms_deg > 0.5 && tilt_rms_deg < 0.9, std::to_string(tilt_rms_deg).c_str());
  LONGS_EQUAL(0, still);
  // The flight stays exactly ballistic: the sway is faded out, the wobble not started.
  for (std::size_t i = 0; i < tr.size(); ++i) {
    const double t = static_cast<double>(tr[i].time_ns) * 1e-9;
    if (t <= j.takeoff_s || t >= j.touchdown_s) continue;
    CHECK(tr[i].accel_global_mps2[0] == 0.0 && tr[i].accel_global_mps2[1] == 0.0);
    DOUBLES_EQUAL(-jt::kStandardGravity_mps2, tr[i].accel_global_mps2[2], 1e-12);
    CHECK(!tr[i].at_rest);
  }
}

TEST(SimJumpRealism, SwayIsSwitchableAndSeedDependent) {
  JumpOptions a;
  a.count = 1;
  a.seed = 7;
  JumpOptions b = a;
  b.seed = 8;
  JumpOptions off = a;
  off.sway = false;
  off.wobble = false;
  auto ma = make_jump_motion(a), mb = make_jump_motion(b), moff = make_jump_motion(off);
  CHECK(ma.ok() && mb.ok() && moff.ok());
  const MotionState sa = ma.value()->evaluate(1.0), sb = mb.value()->evaluate(1.0);
  const MotionState s0 = moff.value()->evaluate(1.0);
  CHECK((pos_of(sa) - pos_of(sb)).norm() > 1e-5);
  CHECK(s0.vel_global_mps.norm() == 0.0 && s0.pos_global_m.norm() == 0.0);
  CHECK(s0.rate_sensor_radps.norm() == 0.0);
}

TEST(SimJumpRealism, WobbleRingsAfterEachLandingAndDiesBeforeStanding) {
  JumpOptions on;
  on.sway = false;
  JumpOptions off = on;
  off.wobble = false;
  auto m_on = make_jump_motion(on), m_off = make_jump_motion(off);
  CHECK(m_on.ok() && m_off.ok());
  for (const JumpEvent& j : m_on.value()->jumps()) {
    double peak = 0.0, disp = 0.0;
    int crossings = 0;
    double prev = 0.0;
    for (double t = j.touchdown_s - 0.05; t < j.end_s + 0.05; t += 1e-4) {
      const MotionState x = m_on.value()->evaluate(t), y = m_off.value()->evaluate(t);
      const Vec3d da = x.accel_global_mps2 - y.accel_global_mps2;
      if (t <= j.touchdown_s || t >= j.end_s) {
        CHECK(da.norm() == 0.0);
        continue;
      }
      peak = std::max(peak, da.norm());
      disp = std::max(disp, (x.pos_global_m - y.pos_global_m).norm());
      const double s = da(2);
      if (t < j.touchdown_s + 0.3 && prev * s < 0.0) ++crossings;
      if (s != 0.0) prev = s;
    }
    CHECK_TEXT(peak > 1.5 && peak < 4.0, std::to_string(peak).c_str());  // 3 m/s^2
    CHECK(disp < 5e-4);                                                  // tiny displacement
    // 18 Hz: two zero crossings per period, 10.8 in 0.3 s.
    CHECK_TEXT(crossings >= 9 && crossings <= 12, std::to_string(crossings).c_str());
  }
}

TEST(SimJumpRealism, LandingPeaksOf5To15gClipAtALowAccelerometerRange) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 500.0;
  o.jump.heights_m = {0.1, 0.3, 0.6};
  const SimResult full = run_ok(o);
  for (const JumpEvent& j : full.jumps) {
    const double g = jt::kStandardGravity_mps2;
    CHECK_TEXT(j.peak_specific_force_mps2 > 5.0 * g && j.peak_specific_force_mps2 < 15.0 * g,
               std::to_string(j.peak_specific_force_mps2 / g).c_str());
    CHECK(!j.landing_saturated);  // 16 g
  }
  o.imu.accel_range_g = 8.0;
  const SimResult low = run_ok(o);
  for (std::size_t k = 0; k < low.jumps.size(); ++k) {
    const JumpEvent& j = low.jumps[k];
    // The true peak is the same; the chip clipped where it exceeds 8 g (plus errors).
    DOUBLES_EQUAL(full.jumps[k].peak_specific_force_mps2, j.peak_specific_force_mps2, 0.0);
    std::size_t flagged = 0;
    for (std::size_t i = 0; i < low.imu.size(); ++i) {
      const double t = static_cast<double>(low.truth[i].time_ns) * 1e-9;
      if (t >= j.touchdown_s && t <= j.end_s && (low.imu[i].flags & 0x7u) != 0u) ++flagged;
    }
    CHECK_EQUAL(j.landing_saturated, flagged > 0);
    // 0.1 m: about 5.3 g, far below the range; 0.6 m: about 11.6 g, far above it.
    if (k == 0) CHECK(!j.landing_saturated);
    if (k == 2) CHECK(j.landing_saturated);
  }
}

TEST(SimJumpRealism, TheSensorErrorsDoNotDependOnTheMotion) {
  SimOptions cube;
  cube.motion = "cube";
  cube.seed = 42;
  cube.duration_s = 1.0;
  SimOptions jump = cube;
  jump.motion = "jump";
  SimOptions still = jump;
  still.jump.sway = false;
  still.jump.wobble = false;
  const SimResult a = run_ok(cube), b = run_ok(jump), c = run_ok(still);
  for (int i = 0; i < 3; ++i) {
    CHECK(a.errors.bias_accel_mps2[i] == b.errors.bias_accel_mps2[i]);
    CHECK(a.errors.scale_accel[i] == b.errors.scale_accel[i]);
    CHECK(a.errors.bias_rate_radps[i] == b.errors.bias_rate_radps[i]);
    CHECK(a.errors.bias_accel_mps2[i] == c.errors.bias_accel_mps2[i]);
    CHECK(a.errors.scale_accel[i] == c.errors.scale_accel[i]);
  }
  // Same seed, same bytes.
  const SimResult b2 = run_ok(jump);
  CHECK(b.imu.size() == b2.imu.size());
  for (std::size_t i = 0; i < b.imu.size(); ++i) {
    for (int k = 0; k < 3; ++k)
      CHECK(b.imu[i].accel_sensor_mps2[k] == b2.imu[i].accel_sensor_mps2[k]);
  }
}

TEST(SimJump, SquatJumpsHoldTheBottomAndPushFromRest) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 500.0;
  o.jump.type = "squat";
  o.jump.heights_m = {0.2, 0.4};
  const SimResult r = run_ok(o);
  LONGS_EQUAL(2, r.jumps.size());
  for (std::size_t k = 0; k < r.jumps.size(); ++k) {
    const JumpEvent& j = r.jumps[k];
    STRCMP_EQUAL("squat_jump", j.kind.c_str());
    // The hold: still at the bottom for squat_hold_s before the push, and not a rest.
    const MotionState bottom = r.motion->evaluate(j.lowest_s - 0.5 * o.jump.squat_hold_s);
    DOUBLES_EQUAL(-o.jump.squat_depth_m, bottom.pos_global_m(2), 1e-12);
    CHECK(bottom.vel_global_mps.norm() == 0.0 && bottom.accel_global_mps2.norm() == 0.0);
    CHECK(!bottom.at_rest);
    // Then pushed from rest: velocity only upward until the take-off.
    for (double t = j.lowest_s; t < j.takeoff_s; t += 1e-3)
      CHECK(r.motion->evaluate(t).vel_global_mps(2) >= -1e-12);
    DOUBLES_EQUAL(o.jump.heights_m[k], j.apex_rise_m, 2e-3);  // sway: standing mean not 0
    DOUBLES_EQUAL(o.jump.squat_depth_m, j.countermovement_depth_m, 2e-3);
    CHECK(std::isnan(j.contact_time_s));
  }
}

TEST(SimJump, HopsTurnEachLandingIntoTheNextTakeoff) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 1000.0;
  o.jump.type = "hops";
  o.jump.heights_m = {0.15, 0.2, 0.25, 0.2};
  const SimResult r = run_ok(o);
  LONGS_EQUAL(4, r.jumps.size());
  const double g = jt::kStandardGravity_mps2;
  for (std::size_t k = 0; k < r.jumps.size(); ++k) {
    const JumpEvent& j = r.jumps[k];
    STRCMP_EQUAL(k == 0 ? "cmj" : "hop", j.kind.c_str());
    DOUBLES_EQUAL(2.0 * std::sqrt(2.0 * o.jump.heights_m[k] / g), j.flight_time_s, 1e-12);
    if (k == 0) {
      CHECK(std::isnan(j.contact_time_s));
      continue;
    }
    const JumpEvent& prev = r.jumps[k - 1];
    DOUBLES_EQUAL(0.2, j.contact_time_s, 1e-12);
    DOUBLES_EQUAL(j.takeoff_s - prev.touchdown_s, j.contact_time_s, 1e-12);
    DOUBLES_EQUAL(j.takeoff_s, prev.end_s, 0.0);
    // The contact: on the ground (below take-off height), never at rest, specific force high.
    double peak = 0.0;
    for (double t = prev.touchdown_s + 1e-4; t < j.takeoff_s; t += 1e-4) {
      const MotionState s = r.motion->evaluate(t);
      CHECK(s.pos_global_m(2) < 0.01 && !s.at_rest);
      peak = std::max(peak, (s.accel_global_mps2 + Vec3d(0.0, 0.0, g)).norm());
    }
    CHECK_TEXT(peak > 3.0 * g && peak < 10.0 * g, std::to_string(peak / g).c_str());
    CHECK(j.lowest_s > prev.touchdown_s && j.lowest_s < j.takeoff_s);
    // The ground only pushes (vertical specific force >= 0), and the force starts as a
    // spring-mass contact's half sine does: slope pi^2 dv / (2 T^2) at touchdown. Heights up and
    // down (0.15, 0.2, 0.25, 0.2): a landing slower and faster than the next take-off.
    for (double t = prev.touchdown_s + 1e-4; t < j.takeoff_s; t += 1e-4)
      CHECK(r.motion->evaluate(t).accel_global_mps2(2) + g > -1e-9);
    const double dv = prev.takeoff_velocity_mps + j.takeoff_velocity_mps;
    // (over 10 us: the strap wobble that each landing starts ramps in smoothly from zero)
    const double slope =
        (r.motion->evaluate(prev.touchdown_s + 1e-5).accel_global_mps2(2) + g) / 1e-5;
    DOUBLES_EQUAL(jt::kPi * jt::kPi * dv / (2.0 * 0.2 * 0.2), slope, 1e-3 * slope);
    // ... and ends as one: the same slope, down, into the take-off (within 2 %: the landing's
    // strap wobble, decayed but not gone, adds its own)
    const double slope_off =
        (r.motion->evaluate(j.takeoff_s - 1e-5).accel_global_mps2(2) + g) / 1e-5;
    DOUBLES_EQUAL(slope, slope_off, 2e-2 * slope);
    // Every flight exactly ballistic (no sway, no wobble inside).
    for (double t = j.takeoff_s + 1e-4; t < j.touchdown_s; t += 1e-3) {
      const MotionState s = r.motion->evaluate(t);
      CHECK(s.accel_global_mps2(0) == 0.0 && s.accel_global_mps2(1) == 0.0);
      DOUBLES_EQUAL(-g, s.accel_global_mps2(2), 1e-12);
    }
  }
  // One bout: no rest from the first knee bend to the final landing's end.
  for (double t = r.jumps.front().start_s + 1e-4; t < r.jumps.back().end_s; t += 1e-3)
    CHECK(!r.motion->evaluate(t).at_rest);
  o.jump.type = "skip";
  Result<SimResult> bad = simulate(o);
  CHECK(!bad.ok());
  STRCMP_CONTAINS("jump.type", bad.message().c_str());
}

TEST(SimJump, DropJumpsFallFromTheBoxThenRebound) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 1000.0;
  o.jump.type = "drop";
  o.jump.box_height_m = 0.4;
  o.jump.heights_m = {0.3, 0.25};
  const SimResult r = run_ok(o);
  LONGS_EQUAL(4, r.jumps.size());  // fall, drop_jump, fall, drop_jump
  const double g = jt::kStandardGravity_mps2;
  CHECK(std::abs(r.truth.front().pos_global_m[2] - 0.4) < 0.003);  // standing on the box
  for (std::size_t k = 0; k < 4; k += 2) {
    const JumpEvent& fall = r.jumps[k];
    const JumpEvent& dj = r.jumps[k + 1];
    STRCMP_EQUAL("fall", fall.kind.c_str());
    STRCMP_EQUAL("drop_jump", dj.kind.c_str());
    // The fall: ballistic from the box edge (2 cm below standing, 0.3 m/s down) to the floor.
    DOUBLES_EQUAL(-0.3, fall.takeoff_velocity_mps, 1e-9);
    DOUBLES_EQUAL(0.4 - 0.02, r.motion->evaluate(fall.takeoff_s).pos_global_m(2), 1e-9);
    CHECK(std::abs(r.motion->evaluate(fall.touchdown_s).pos_global_m(2)) < 1e-9);
    for (double t = fall.takeoff_s + 1e-4; t < fall.touchdown_s; t += 1e-3)
      DOUBLES_EQUAL(-g, r.motion->evaluate(t).accel_global_mps2(2), 1e-12);
    // Contact on the floor, then the rebound of the given height above the floor.
    DOUBLES_EQUAL(0.25, dj.contact_time_s, 1e-12);
    DOUBLES_EQUAL(dj.takeoff_s - fall.touchdown_s, dj.contact_time_s, 1e-12);
    DOUBLES_EQUAL(fall.end_s, dj.takeoff_s, 0.0);
    DOUBLES_EQUAL(o.jump.heights_m[k / 2], r.motion->evaluate(dj.apex_s).pos_global_m(2), 1e-9);
    DOUBLES_EQUAL(o.jump.heights_m[k / 2], dj.apex_rise_m, 3e-3);  // above the floor standing
    CHECK(fall.peak_specific_force_mps2 > 3.0 * g);
    // After it: standing on the floor.
    CHECK(std::abs(r.motion->evaluate(dj.end_s + 0.1).pos_global_m(2)) < 0.003);
  }
}

TEST(SimJump, ASeriesMixesTheTypesWithStandingAndWalkingBetween) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 200.0;
  o.jump.type = "series";
  o.jump.heights_m = {0.3, 0.25, 0.2, 0.35, 0.4};
  const SimResult r = run_ok(o);
  std::vector<std::string> kinds;
  for (const JumpEvent& j : r.jumps) kinds.push_back(j.kind);
  const std::vector<std::string> expected = {"cmj", "squat_jump", "cmj",       "hop",
                                             "hop", "fall",       "drop_jump", "cmj"};
  std::string got;
  for (const auto& k : kinds) got += k + " ";
  CHECK_TEXT(kinds == expected, got.c_str());
  // Walking after the 1st and the 3rd item: forward travel of 2.4 m each, steps, no flight.
  const auto& tr = r.truth;
  DOUBLES_EQUAL(4.8, tr.back().pos_global_m[0], 0.01);
  const double g = jt::kStandardGravity_mps2;
  const double walk_from = r.jumps[0].end_s + o.jump.rest_s, walk_to = walk_from + 4.0;
  double z_min = 1.0, z_max = -1.0;
  for (double t = walk_from + 1.0; t < walk_to - 1.0; t += 1e-3) {
    const MotionState s = r.motion->evaluate(t);
    CHECK(s.accel_global_mps2(2) > -g + 1.0);  // always on the ground
    CHECK(!s.at_rest);
    z_min = std::min(z_min, s.pos_global_m(2));
    z_max = std::max(z_max, s.pos_global_m(2));
  }
  CHECK(z_max - z_min > 0.03 && z_max - z_min < 0.06);  // a few cm of vertical oscillation
  // Every flight is exactly ballistic.
  for (const JumpEvent& j : r.jumps) {
    for (double t = j.takeoff_s + 1e-4; t < j.touchdown_s; t += 2e-3) {
      DOUBLES_EQUAL(-g, r.motion->evaluate(t).accel_global_mps2(2), 1e-12);
      CHECK(r.motion->evaluate(t).accel_global_mps2.head<2>().norm() == 0.0);
    }
  }
}

TEST(SimJump, ChestAndPhoneMountsSwingWithTheTrunkAndFlyBallistically) {
  for (const char* mount : {"chest", "phone"}) {
    SimOptions o;
    o.motion = "jump";
    o.rate_hz = 500.0;
    o.jump.mount = mount;
    o.jump.count = 1;
    const SimResult r = run_ok(o);
    const JumpEvent& j = r.jumps.at(0);
    const MotionState stand = r.motion->evaluate(1.0);
    const Vec3d lever =
        std::string(mount) == "chest" ? Vec3d(0.12, 0.0, 0.35) : Vec3d(0.3, 0.05, 0.3);
    CHECK((stand.pos_global_m - lever).norm() < 0.02);  // at the lever arm, swaying
    // The 15 deg lean of the countermovement carries the sensor forward.
    const double x_low = r.motion->evaluate(j.lowest_s).pos_global_m(0);
    CHECK_TEXT(x_low - lever(0) > 0.05, std::to_string(x_low).c_str());
    // Upright again at take-off: the flight is ballistic at the lever arm, apex 0.3 m above
    // the standing sensor.
    for (double t = j.takeoff_s + 1e-4; t < j.touchdown_s; t += 1e-3) {
      const MotionState s = r.motion->evaluate(t);
      CHECK(s.accel_global_mps2.head<2>().norm() == 0.0);
      DOUBLES_EQUAL(-jt::kStandardGravity_mps2, s.accel_global_mps2(2), 1e-12);
    }
    DOUBLES_EQUAL(0.3, j.apex_rise_m, 2e-3);
    // The body goes down 0.30 m; the lever adds 1.2 cm (chest) or 8.8 cm (phone, in front).
    CHECK_TEXT(j.countermovement_depth_m > 0.30 && j.countermovement_depth_m < 0.40,
               std::to_string(j.countermovement_depth_m).c_str());
  }
  SimOptions bad;
  bad.motion = "jump";
  bad.jump.mount = "knee";
  Result<SimResult> r = simulate(bad);
  CHECK(!r.ok());
  STRCMP_CONTAINS("jump.mount", r.message().c_str());
}

// The shank and foot mounts (docs/simulator.md#shank-and-foot): a foot exactly still on the
// floor, flights that are free fall for the sensor exactly between the body's take-off and
// touchdown, the shank's tilt with the depth, a harder impact at the foot.
TEST_GROUP(SimJumpLeg){};

namespace {

double pitch_of_sensor_z_deg(const Vec4d& q) {  // forward tilt of the sensor's z axis
  const Vec3d z = jt::rotation_sensor_to_global(q) * Vec3d(0.0, 0.0, 1.0);
  return std::atan2(z(0), z(2)) / jt::kDegToRad;
}

}  // namespace

TEST(SimJumpLeg, FootIsExactlyStillWhileStandingInTheCountermovementAndTheSquatHold) {
  for (const char* type : {"cmj", "squat"}) {
    JumpOptions o;  // sway and wobble on: the body sways, the foot does not
    o.mount = "foot";
    o.type = type;
    o.count = 2;
    auto m = make_jump_motion(o);
    CHECK_TEXT(m.ok(), m.message().c_str());
    const Motion& motion = *m.value();
    const std::vector<JumpEvent> jumps = motion.jumps();
    LONGS_EQUAL(2, jumps.size());
    const Vec3d p_stand = motion.evaluate(0.0).pos_global_m;
    std::size_t checked = 0;
    auto still = [&](double t) {
      const MotionState s = motion.evaluate(t);
      CHECK_TEXT(s.vel_global_mps.norm() < 1e-9, std::to_string(t).c_str());
      CHECK_TEXT(s.rate_sensor_radps.norm() < 1e-9, std::to_string(t).c_str());
      CHECK(s.accel_global_mps2.norm() < 1e-9);
      CHECK((s.pos_global_m - p_stand).norm() < 1e-12);  // flat on the floor, where it stood
      CHECK(s.at_rest);                                  // a true rest: the foot's rest intervals
      ++checked;
    };
    for (double t = 0.0; t < jumps[0].start_s; t += 1e-2) still(t);
    for (const JumpEvent& j : jumps) {
      // Standing, the squat down and (squat jump) the hold: the body moves, the foot does not.
      for (double t = j.start_s; t <= j.lowest_s; t += 1e-3) still(t);
      // Standing again after the landing, once the heel is down (heel down in 0.12 s).
      for (double t = j.touchdown_s + 0.2; t < j.end_s + o.rest_s; t += 1e-2) still(t);
      // But it moves in the push and from take-off to touchdown.
      CHECK(!motion.evaluate(j.takeoff_s - 0.05).at_rest);
      CHECK(motion.evaluate(j.takeoff_s - 0.05).rate_sensor_radps.norm() > 0.1);
      // Plantarflexed 45 deg at take-off (the heel up, pitched about the toes).
      DOUBLES_EQUAL(45.0, pitch_of_sensor_z_deg(motion.evaluate(j.takeoff_s).quat), 1e-9);
    }
    CHECK(checked > 1000);
  }
}

TEST(SimJumpLeg, FlightIsFreeFallExactlyBetweenTheTruthTakeoffAndTouchdown) {
  const double g = jt::kStandardGravity_mps2;
  const Vec3d up(0.0, 0.0, g);
  for (const double rate_hz : {100.0, 1000.0}) {
    for (const char* type : {"cmj", "squat", "hops"}) {
      SimOptions base;
      base.motion = "jump";
      base.rate_hz = rate_hz;
      base.jump.type = type;
      base.jump.heights_m = {0.15, 0.35};
      const SimResult sacrum = run_ok(base);
      for (const char* mount : {"shank", "foot"}) {
        SimOptions o = base;
        o.jump.mount = mount;
        const SimResult r = run_ok(o);
        const std::string what = std::string(mount) + " " + type + " " + std::to_string(rate_hz);
        LONGS_EQUAL(sacrum.jumps.size(), r.jumps.size());
        std::size_t inside = 0;
        for (std::size_t k = 0; k < r.jumps.size(); ++k) {
          const JumpEvent& j = r.jumps[k];
          // The same flight as the body's: the take-off, touchdown and flight time.
          DOUBLES_EQUAL(sacrum.jumps[k].takeoff_s, j.takeoff_s, 0.0);
          DOUBLES_EQUAL(sacrum.jumps[k].touchdown_s, j.touchdown_s, 0.0);
          DOUBLES_EQUAL(sacrum.jumps[k].flight_time_s, j.flight_time_s, 0.0);
          for (std::size_t i = 0; i < r.truth.size(); ++i) {
            const double t = static_cast<double>(r.truth[i].time_ns) * 1e-9;
            if (t <= j.takeoff_s || t >= j.touchdown_s) continue;
            CHECK_TEXT((acc(r.truth[i]) + up).norm() < 1e-6, what.c_str());
            CHECK_TEXT(rate(r.truth[i]).norm() < 1e-9, what.c_str());
            ++inside;
          }
          // A few ms outside the flight the sensor is pushed or stopped: more than 1 g.
          for (double t : {j.takeoff_s - 3e-3, j.touchdown_s + 3e-3}) {
            const double f = (r.motion->evaluate(t).accel_global_mps2 + up).norm();
            CHECK_TEXT(f > g, (what + " " + std::to_string(f / g)).c_str());
          }
        }
        CHECK(inside > static_cast<std::size_t>(0.2 * rate_hz));
      }
    }
  }
}

TEST(SimJumpLeg, ShankTiltsWithTheDepthIsUprightAtTakeoffAndSwaysAtTheAnkle) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 100.0;
  o.jump.mount = "shank";
  o.jump.count = 1;
  o.jump.initial_rest_s = 120.0;  // long enough for the RMS of 0.13 Hz content
  const SimResult r = run_ok(o);
  const JumpEvent& j = r.jumps.at(0);
  // 0.3 m countermovement: 35 deg forward at the bottom (docs/simulator.md#shank-and-foot).
  DOUBLES_EQUAL(35.0, pitch_of_sensor_z_deg(r.motion->evaluate(j.lowest_s).quat), 0.5);
  // Upright and still at take-off, through the flight.
  const MotionState to = r.motion->evaluate(j.takeoff_s);
  DOUBLES_EQUAL(0.0, pitch_of_sensor_z_deg(to.quat), 1e-9);
  CHECK(to.rate_sensor_radps.norm() < 1e-9);
  // Deeper bends tilt more, monotonically in the depth.
  double prev = -1.0;
  for (double t = j.start_s; t <= j.lowest_s; t += 1e-2) {
    const double p = pitch_of_sensor_z_deg(r.motion->evaluate(t).quat);
    CHECK(p >= prev - 1e-9);
    prev = p;
  }
  // Standing: an ankle-strategy sway of 0.4 deg RMS per axis (0.8 x sway_angle_deg), no
  // translation other than what the tilt about the ankle gives.
  const std::size_t n = static_cast<std::size_t>((j.start_s - o.jump.sway_fade_s) * o.rate_hz);
  double tilt2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    tilt2 += std::pow(std::acos(std::min(1.0, up_in_sensor(quat(r.truth[i]))(2))), 2);
    CHECK(r.truth[i].at_rest);  // the body's standing
  }
  const double tilt_rms_deg = std::sqrt(tilt2 / static_cast<double>(n)) / jt::kDegToRad;
  // Two axes of 0.4 deg RMS: about 0.57 deg of the vertical.
  CHECK_TEXT(tilt_rms_deg > 0.4 && tilt_rms_deg < 0.75, std::to_string(tilt_rms_deg).c_str());
  // The shank's rests are the body's.
  SimOptions sacrum = o;
  sacrum.jump.mount = "sacrum";
  const SimResult s = run_ok(sacrum);
  for (std::size_t i = 0; i < s.truth.size(); i += 7)
    CHECK(s.truth[i].at_rest == r.truth[i].at_rest);
}

TEST(SimJumpLeg, FootImpactIsHarderThanTheTrunksAndTheFootDoesNotSway) {
  SimOptions o;
  o.motion = "jump";
  o.rate_hz = 500.0;
  o.jump.heights_m = {0.1, 0.3, 0.6};
  const SimResult sacrum = run_ok(o);
  o.jump.mount = "foot";
  const SimResult foot = run_ok(o);
  const double g = jt::kStandardGravity_mps2;
  for (std::size_t k = 0; k < foot.jumps.size(); ++k) {
    const double f = foot.jumps[k].peak_specific_force_mps2;
    CHECK_TEXT(f > 1.15 * sacrum.jumps[k].peak_specific_force_mps2, std::to_string(f / g).c_str());
    if (k == 1) CHECK_TEXT(f > 10.0 * g && f < 20.0 * g, std::to_string(f / g).c_str());
    // The sensor's apex above its standing: the body's rise plus the toe lift and the pitch.
    CHECK(foot.jumps[k].apex_rise_m > o.jump.heights_m[k]);
    DOUBLES_EQUAL(0.0, foot.jumps[k].countermovement_depth_m, 1e-12);  // never below standing
  }
  for (const auto& s : foot.truth) CHECK(s.pos_global_m[2] >= -0.94 - 1e-12);  // floor + 6 cm
}

TEST(SimJumpLeg, BadMountsAndUnsupportedTypesAreRejectedWithTheNames) {
  SimOptions o;
  o.motion = "jump";
  o.jump.mount = "knee";
  Result<SimResult> r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("jump.mount", r.message().c_str());
  STRCMP_CONTAINS("sacrum, chest, phone, shank or foot", r.message().c_str());
  for (const char* mount : {"shank", "foot"}) {
    for (const char* type : {"drop", "series"}) {
      o.jump.mount = mount;
      o.jump.type = type;
      r = simulate(o);
      CHECK(!r.ok());
      STRCMP_CONTAINS("sim.jump.mount", r.message().c_str());
      STRCMP_CONTAINS("sim.jump.type", r.message().c_str());
      STRCMP_CONTAINS("cmj, squat and hops", r.message().c_str());
    }
  }
}

TEST(SimJumpLeg, APushSampledAt100HzIsAliasedForEveryLinearRule) {
  // The take-off velocity from instantaneous samples: the vertical acceleration of the true
  // motion sampled on a grid at phase phi of the period T relative to the take-off, integrated
  // from standing to mid-flight (docs/jumps.md#what-100-hz-samples-of-a-leg-push-hold). Every
  // linear rule that integrates a constant exactly and treats every sample alike (right sum,
  // trapezoid, Simpson, splines) sums the same aliases: T sum a(kT + phi) = sum_m A(m / T)
  // e^(2 pi i m phi), whose m != 0 terms depend on the phase; they differ only by end terms, which
  // vanish in free fall and nearly in standing (the shank's ankle sway). The trapezoid and the
  // cubic (Catmull-Rom) rule agree here to 1e-5 m/s. A foot's or shank's 40 ms push onto the toes
  // has content at 100 Hz: at some phase the height from take-off velocity is more than 1 cm off
  // for a 0.2 m jump, whatever the rule, while the trunk's push does not (and 200 Hz holds the leg
  // within 1 cm at every phase).
  const double g = jt::kStandardGravity_mps2;
  for (const char* mount : {"foot", "shank", "sacrum"}) {
    for (const double rate_hz : {100.0, 200.0, 1000.0}) {
      JumpOptions o;
      o.mount = mount;
      o.heights_m = {0.2};
      auto m = make_jump_motion(o);
      CHECK_TEXT(m.ok(), m.message().c_str());
      const Motion& motion = *m.value();
      const JumpEvent j = motion.jumps().at(0);
      const double T = 1.0 / rate_hz, v_to = j.takeoff_velocity_mps;
      double worst_m = 0.0, lo = 1e9, hi = -1e9;
      for (int p = 0; p < 10; ++p) {
        const double phi = 0.1 * p;
        const int first = -static_cast<int>(std::ceil((j.takeoff_s - j.start_s + 0.5) / T));
        const int last = static_cast<int>(std::floor(0.5 * (j.touchdown_s - j.takeoff_s) / T));
        auto t_of = [&](int k) { return j.takeoff_s + (k + phi) * T; };
        auto a_of = [&](int k) { return motion.evaluate(t_of(k)).accel_global_mps2(2); };
        double trapezoid = 0.0, cubic = 0.0;
        for (int k = first; k < last; ++k) {
          trapezoid += 0.5 * T * (a_of(k) + a_of(k + 1));
          cubic += T * (-a_of(k - 1) + 13.0 * a_of(k) + 13.0 * a_of(k + 1) - a_of(k + 2)) / 24.0;
        }
        const double exact = motion.evaluate(t_of(last)).vel_global_mps(2) -
                             motion.evaluate(t_of(first)).vel_global_mps(2);
        DOUBLES_EQUAL(trapezoid, cubic, 1e-5);
        const double dv = trapezoid - exact;
        const double dh = ((v_to + dv) * (v_to + dv) - v_to * v_to) / (2.0 * g);
        worst_m = std::max(worst_m, std::abs(dh));
        lo = std::min(lo, dv);
        hi = std::max(hi, dv);
      }
      const std::string what = std::string(mount) + " at " + std::to_string(rate_hz) +
                               " Hz: take-off velocity " + std::to_string(lo) + " .. " +
                               std::to_string(hi) + " m/s off over 10 phases, height up to " +
                               std::to_string(100.0 * worst_m) + " cm";
      UT_PRINT(what.c_str());
      const bool leg = std::string(mount) != "sacrum";
      if (leg && rate_hz == 100.0) {
        CHECK_TEXT(worst_m > 0.01, what.c_str());
        CHECK_TEXT(hi - lo > 0.1, what.c_str());  // the phase alone moves it by 2 cm of height
      } else if (leg && rate_hz == 200.0) {
        CHECK_TEXT(worst_m < 0.01, what.c_str());
      } else {
        CHECK_TEXT(worst_m < 0.0005, what.c_str());
      }
    }
  }
}
