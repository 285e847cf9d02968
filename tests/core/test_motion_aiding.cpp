// Motion aiding (issue 17, docs/filter.md#gravity-aiding-while-moving): the moving velocity
// bound, the accelerometer disturbance gate and the clip, in the float filter against the double
// reference, against the simulated truth, and in the smoother's prediction.

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "jumptrack/analysis/ekf_reference.hpp"
#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/history.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/core/smoother.hpp"
#include "synthetic_motion.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::state;

namespace {

// Angle between the true and the estimated up axis in the sensor frame (heading-free).
double tilt_error_deg(const Vec4<double>& q_true, const Vec4<double>& q_est) {
  const Vec3<double> up = Vec3<double>::UnitZ();
  const Vec3<double> a = rotation_global_to_sensor(q_true) * up;
  const Vec3<double> b = rotation_global_to_sensor(q_est) * up;
  return std::acos(std::min(1.0, a.dot(b) / (a.norm() * b.norm()))) * 180.0 / kPi;
}

// Hand-like motion without a rest: back-to-back turns and 0.3 m shifts (the velocity returns to
// zero every 2 s, so the mean acceleration is zero), and a gyroscope bias the filter must find.
test::MotionOptions continuous_motion(double duration_s, double rate_hz) {
  test::MotionOptions o;
  o.duration_s = duration_s;
  o.rate_hz = rate_hz;
  o.rest_s = 0.0;
  o.move_s = 2.0;
  o.turn_rad = 0.8;
  o.bias_rate_radps = Vec3<double>(0.004, -0.003, 0.002);
  return o;
}

// Taps: from 1 s on, every 0.7 s a 3-sample zero-mean spike of `peak` m/s^2 on one axis (x, y, z in
// turn), read through a chip that clips at `clip`.
void add_taps(std::vector<test::MotionSample>& motion, double rate_hz, double peak, double clip) {
  const auto every = static_cast<size_t>(0.7 * rate_hz);
  int axis = 0;
  for (size_t k = static_cast<size_t>(rate_hz); k + 3 < motion.size(); k += every) {
    const double shape[3] = {1.0, -0.5, -0.5};  // no net velocity: the hand holds the sensor
    for (int j = 0; j < 3; ++j) {
      double& a = motion[k + static_cast<size_t>(j)].accel_meas_mps2(axis);
      a = std::clamp(a + peak * shape[j], -clip, clip);
    }
    axis = (axis + 1) % 3;
  }
}

FilterParams aided_params() {
  FilterParams p;
  p.motion.velocity_sigma_mps = 0.3;
  p.motion.velocity_time_s = 1.0;
  p.motion.accel_gate_nis = 30.0;
  p.motion.accel_clip_mps2 = 100.0;
  p.process.bias_rate_walk_per_rate_per_sqrts = 3e-4;
  return p;
}

struct TiltRun {
  double max_tilt_deg = 0.0;  ///< over the second half
  unsigned long gated = 0, skipped = 0;
};

TiltRun run_tilt(const std::vector<test::MotionSample>& motion, const FilterParams& params) {
  Ekf ekf(params);
  TiltRun r;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    const double dt = k == 0 ? 0.0 : s.t_s - motion[k - 1].t_s;
    ekf.step(static_cast<float>(dt), s.accel_meas_mps2.cast<float>(),
             s.rate_meas_radps.cast<float>(), s.at_rest);
    if (2 * k >= motion.size())
      r.max_tilt_deg =
          std::max(r.max_tilt_deg, tilt_error_deg(s.quat, ekf.x().segment<4>(0).cast<double>()));
  }
  r.gated = ekf.counters().gated_accel;
  r.skipped = ekf.counters().skipped_saturated;
  return r;
}

}  // namespace

TEST_GROUP(MotionAiding){};

TEST(MotionAiding, FloatAgreesWithTheDoubleReferenceThroughTapsAndTheBound) {
  // Every step: the same status bits (bound fused, gate raised, clipped axes skipped) and the
  // same state, float against the dense double reference.
  auto motion = test::make_motion(continuous_motion(10.0, 500.0));
  add_taps(motion, 500.0, 150.0, 100.0);
  const FilterParams params = aided_params();
  Ekf ekf(params);
  EkfReference ref(params);
  double max_att_deg = 0.0, max_vel_mps = 0.0;
  int gated_steps = 0;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    const double dt = k == 0 ? 0.0 : s.t_s - motion[k - 1].t_s;
    const unsigned sf = ekf.step(static_cast<float>(dt), s.accel_meas_mps2.cast<float>(),
                                 s.rate_meas_radps.cast<float>(), s.at_rest);
    const unsigned sd = ref.step(dt, s.accel_meas_mps2, s.rate_meas_radps, s.at_rest);
    const unsigned bits = kStatusGatedAccel | kStatusVelocityBound | kStatusSkippedSaturated;
    CHECK_EQUAL(sd & bits, sf & bits);
    gated_steps += (sf & kStatusGatedAccel) ? 1 : 0;
    if (k > 0) CHECK((sf & kStatusVelocityBound) != 0);  // moving throughout
    max_att_deg = std::max(
        max_att_deg, tilt_error_deg(ref.x().segment<4>(0), ekf.x().segment<4>(0).cast<double>()));
    max_vel_mps = std::max(
        max_vel_mps,
        (ekf.x().segment<3>(kVel.offset).cast<double>() - ref.x().segment<3>(kVel.offset)).norm());
  }
  const std::string msg = std::to_string(gated_steps) + " gated steps; float vs double: tilt " +
                          std::to_string(max_att_deg) + " deg, velocity " +
                          std::to_string(max_vel_mps * 1e3) + " mm/s";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(gated_steps >= 13, msg.c_str());  // 13 taps of 3 samples in 10 s
  LONGS_EQUAL(ref.counters().gated_accel, ekf.counters().gated_accel);
  LONGS_EQUAL(ref.counters().skipped_saturated, ekf.counters().skipped_saturated);
  CHECK(ekf.counters().skipped_saturated > 0);  // 150 m/s^2 spikes through a 100 m/s^2 clip
  CHECK_TEXT(max_att_deg < 0.01, msg.c_str());
  CHECK_TEXT(max_vel_mps < 1e-3, msg.c_str());
}

TEST(MotionAiding, VelocityBoundKeepsTiltThroughMotionWithoutRest) {
  // 60 s of motion and no rest: with the seed's model (a free random-walk a_g) tilt is not
  // observable and follows the gyroscope's errors; with the bound the mean specific force is
  // gravity. Truth: the analytic motion.
  const auto motion = test::make_motion(continuous_motion(60.0, 200.0));
  FilterParams seed;
  const TiltRun free = run_tilt(motion, seed);
  FilterParams bounded;
  bounded.motion.velocity_sigma_mps = 0.3;
  bounded.motion.velocity_time_s = 1.0;
  const TiltRun aided = run_tilt(motion, bounded);
  const std::string msg = "max tilt error over 30-60 s: seed " + std::to_string(free.max_tilt_deg) +
                          " deg, with the bound " + std::to_string(aided.max_tilt_deg) + " deg";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(aided.max_tilt_deg < 0.5, msg.c_str());
  CHECK_TEXT(aided.max_tilt_deg < 0.25 * free.max_tilt_deg, msg.c_str());
}

TEST(MotionAiding, GateKeepsTapsFromDraggingTheAttitude) {
  // The same motion with taps of 60 m/s^2 (unclipped): without the gate each tap pulls the
  // attitude; with it a_g follows the tap.
  auto motion = test::make_motion(continuous_motion(30.0, 500.0));
  add_taps(motion, 500.0, 60.0, 1e9);
  FilterParams bound_only = aided_params();
  bound_only.motion.accel_gate_nis = 0.0;
  bound_only.motion.accel_clip_mps2 = 0.0;
  FilterParams gated = bound_only;
  gated.motion.accel_gate_nis = 30.0;
  const TiltRun plain = run_tilt(motion, bound_only);
  const TiltRun with_gate = run_tilt(motion, gated);
  const std::string msg = "max tilt error over 15-30 s with taps: bound only " +
                          std::to_string(plain.max_tilt_deg) + " deg, with the gate " +
                          std::to_string(with_gate.max_tilt_deg) + " deg (" +
                          std::to_string(with_gate.gated) + " gated rows)";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(with_gate.gated > 0, msg.c_str());
  // a tap every 0.7 s: 0.77 deg, against 0.29 deg without taps (the test above)
  CHECK_TEXT(with_gate.max_tilt_deg < 1.0, msg.c_str());
  CHECK_TEXT(with_gate.max_tilt_deg < 0.1 * plain.max_tilt_deg, msg.c_str());
}

TEST(MotionAiding, ClippedAxesAreNotFused) {
  // A reading at the clip is skipped as a flagged saturated axis is: same state either way.
  FilterParams clip;
  clip.motion.accel_clip_mps2 = 50.0;
  Ekf a(clip), b{FilterParams()};
  const Vec3<float> f(60.0f, 1.0f, 9.8f), w(0.1f, 0.0f, 0.0f);
  const unsigned sa = a.step(0.001f, f, w, false);
  const unsigned sb = b.step(0.001f, f, w, false, 1u);  // axis x flagged saturated
  CHECK((sa & kStatusSkippedSaturated) != 0);
  CHECK((sb & kStatusSkippedSaturated) != 0);
  CHECK(a.x() == b.x());
  CHECK(a.P() == b.P());
}

TEST(MotionAiding, FlaggedRateAxisIsAClippedOne) {
  // The driver's saturation flag of a gyroscope axis (kFlagSaturatedRateX << i) makes the row a
  // clipped one, as rate_clip_radps does from the value: the same state either way, in the
  // float filter and in the double reference; an unflagged reading under no clip is another.
  FilterParams clip;
  clip.motion.rate_clip_radps = 9.0;
  const Vec3<float> f(0.5f, 1.0f, 9.8f), w(0.2f, 10.0f, 0.1f);
  Ekf a(clip), b{FilterParams()}, plain{FilterParams()};
  const unsigned sa = a.step(0.001f, f, w, false);
  const unsigned sb = b.step(0.001f, f, w, false, kFlagSaturatedRateY);
  plain.step(0.001f, f, w, false);
  CHECK((sa & kStatusSkippedSaturated) != 0);
  CHECK((sb & kStatusSkippedSaturated) != 0);
  LONGS_EQUAL(1, b.counters().skipped_saturated);
  CHECK(a.x() == b.x());
  CHECK(a.P() == b.P());
  CHECK(!(plain.P() == b.P()));
  EkfReference ra(clip), rb{FilterParams()};
  ra.step(0.001, f.cast<double>(), w.cast<double>(), false);
  rb.step(0.001, f.cast<double>(), w.cast<double>(), false, kFlagSaturatedRateY);
  CHECK(((ra.P() - rb.P()).cwiseAbs().maxCoeff()) == 0.0);
  LONGS_EQUAL(1, rb.counters().skipped_saturated);
}

TEST(MotionAiding, GateRaisesTheNisToItsBoundExactly) {
  // After the gate, the largest accelerometer row's nu^2 / S equals the bound: checked on the
  // dense double reference's own prior (P after predict plus q I on a_g), computed here.
  FilterParams p;
  p.motion.accel_gate_nis = 10.83;
  EkfReference ref(p);
  ref.step(0.0, Vec3<double>(0, 0, kStandardGravity_mps2), Vec3<double>::Zero(), false);
  const model::StateVec<double> x0 = ref.x();
  const model::StateMat<double> P0 = ref.P();
  EkfReference probe(p);
  probe.set_state(x0, P0);
  probe.predict(0.002);
  const model::StateMat<double> P_prior = probe.P();
  const Vec3<double> f(30.0, 0.0, kStandardGravity_mps2);
  const model::StateVec<double> x_prior = probe.x();
  const Eigen::Matrix<double, 3, kSize> H1 = model::J_haccel_x<double>(x_prior, p.gravity_mps2);
  const Vec3<double> nu = f - model::h_accel<double>(x_prior, p.gravity_mps2);
  const double r_x = p.measurement.accel_xy_mps2 * p.measurement.accel_xy_mps2;
  const double S_x = H1.row(0) * P_prior * H1.row(0).transpose() + r_x;
  const double h_a2 = H1.row(0).segment<3>(kAccel.offset).squaredNorm();
  const double q_expected = nu(0) * nu(0) / 10.83 - S_x;  // x is the largest innovation
  CHECK(q_expected > 0.0);
  // The reference's posterior a_g variance with the gate equals the ungated update from a prior
  // with q_expected / h_a2 added on the a_g diagonal.
  EkfReference gated(p);
  gated.set_state(x0, P0);
  gated.step(0.002, f, Vec3<double>::Zero(), false);
  FilterParams off = p;
  off.motion.accel_gate_nis = 0.0;
  EkfReference manual(off);
  manual.set_state(x0, P0);
  manual.predict(0.002);
  Eigen::MatrixXd P_in = manual.P();
  P_in.block<3, 3>(kAccel.offset, kAccel.offset) += (q_expected / h_a2) * Mat3<double>::Identity();
  manual.set_state(manual.x(), P_in);
  manual.fuse_imu(f, Vec3<double>::Zero());
  CHECK(((gated.x() - manual.x()).cwiseAbs().maxCoeff()) < 1e-9);
  CHECK(((gated.P() - manual.P()).cwiseAbs().maxCoeff()) < 1e-12);
  LONGS_EQUAL(1, gated.counters().gated_accel);
}

TEST(MotionAiding, SmootherPredictionAddsTheGatesVariance) {
  // The backward pass's P_pred with the gate's variance of a step is its P_pred without it plus
  // that variance on the a_g diagonal, and nothing else.
  Ekf ekf;
  ekf.step(0.0f, Vec3<float>(0.1f, 0.2f, 9.8f), Vec3<float>(0.3f, -0.2f, 0.1f), false);
  ekf.step(0.002f, Vec3<float>(0.1f, 0.2f, 9.8f), Vec3<float>(0.3f, -0.2f, 0.1f), false);
  const RtsSmoother::StateVecD x = ekf.x().cast<double>();
  const RtsSmoother::ErrMat Pe = RtsSmoother::to_tangent(x, ekf.P().cast<double>());
  RtsSmoother::TangentPrediction plain, inflated;
  RtsSmoother::predict_tangent(x, 0.002, ProcessNoise(), Pe, plain);
  RtsSmoother::predict_tangent(x, 0.002, ProcessNoise(), Pe, inflated, false, 4.5);
  RtsSmoother::ErrMat expected = plain.P_pred;
  for (int c = 0; c < 3; ++c)
    expected(tangent::kAccel.offset + c, tangent::kAccel.offset + c) += 4.5;
  CHECK(inflated.P_pred == expected);
  CHECK(inflated.PFt == plain.PFt);
  CHECK(inflated.x_pred == plain.x_pred);
}

TEST(MotionAiding, GyroBiasWalkFollowsTheRate) {
  // Q's b_w block is (q_bw^2 + (k |w_s|)^2) dt on the diagonal (the unmodelled gyroscope scale as
  // a rate-dependent bias walk), written once in model.hpp for the filter, the reference and the
  // smoother: checked against the formula, and against the same state at rest.
  ProcessNoise n;
  n.bias_rate_walk_per_rate_per_sqrts = 2e-3;
  model::StateVec<double> x = model::StateVec<double>::Zero();
  x(kQuat.offset) = 1.0;
  x.segment<3>(kRate.offset) << 3.0, -4.0, 0.0;  // |w| = 5 rad/s
  const double dt = 0.004;
  const model::StateMat<double> Q = model::process_noise<double>(x, dt, n);
  const double q0 = n.bias_rate_walk_radps_per_sqrts, k = n.bias_rate_walk_per_rate_per_sqrts;
  for (int i = 0; i < 3; ++i) {
    const int r = kBiasRate.offset + i;
    DOUBLES_EQUAL((q0 * q0 + k * k * 25.0) * dt, Q(r, r), 1e-18);
  }
  x.segment<3>(kRate.offset).setZero();
  const model::StateMat<double> Q_still = model::process_noise<double>(x, dt, n);
  DOUBLES_EQUAL(q0 * q0 * dt, Q_still(kBiasRate.offset, kBiasRate.offset), 1e-18);
  // everything else is the same
  model::StateMat<double> diff = Q - Q_still;
  for (int i = 0; i < 3; ++i) diff(kBiasRate.offset + i, kBiasRate.offset + i) = 0.0;
  DOUBLES_EQUAL(0.0, diff.cwiseAbs().maxCoeff(), 1e-15);
}

TEST(MotionAiding, InflationIsThatOfTheLastStepOnly) {
  // The history records Ekf::accel_inflation_var() for every step: after a gated step, a step
  // without a disturbance and a rejected sample each report 0 (else the smoother would add the
  // variance of an earlier step again).
  FilterParams p;
  p.motion.accel_gate_nis = 10.83;
  Ekf ekf(p);
  const Vec3<float> still(0.0f, 0.0f, 9.80665f), w = Vec3<float>::Zero();
  ekf.step(0.0f, still, w, false);
  ekf.step(0.002f, still, w, false);
  CHECK(ekf.step(0.002f, Vec3<float>(40.0f, 0.0f, 9.8f), w, false) & kStatusGatedAccel);
  CHECK(ekf.accel_inflation_var() > 0.0f);
  const float nan = std::nanf("");
  CHECK(ekf.step(0.002f, Vec3<float>(nan, 0.0f, 9.8f), w, false) & kStatusRejectedInput);
  DOUBLES_EQUAL(0.0, ekf.accel_inflation_var(), 0.0);
  // back to still: the return is gated too, then the steps settle and report 0 again
  int settled_at = -1;
  for (int k = 0; k < 50 && settled_at < 0; ++k)
    if (!(ekf.step(0.002f, still, w, false) & kStatusGatedAccel)) settled_at = k;
  CHECK(settled_at >= 0);
  DOUBLES_EQUAL(0.0, ekf.accel_inflation_var(), 0.0);
}

namespace {

// Quick turns through a gyroscope that clips: 1.6 rad in 0.25 s (minimum jerk, peak rate
// 1.875 x 1.6 / 0.25 = 12 rad/s) read through a 9 rad/s range, each turn between 1 s rests.
std::vector<test::MotionSample> clipped_turns(double clip_radps) {
  test::MotionOptions o;
  o.duration_s = 12.5;
  o.rate_hz = 1000.0;
  o.rest_s = 1.0;
  o.move_s = 0.25;
  o.turn_rad = 1.6;
  o.shift_m = 0.1;
  auto motion = test::make_motion(o);
  for (auto& s : motion)
    for (int i = 0; i < 3; ++i)
      s.rate_meas_radps(i) = std::clamp(s.rate_meas_radps(i), -clip_radps, clip_radps);
  return motion;
}

FilterParams quick_turn_params() {
  FilterParams p;
  p.process.rate_walk_radps_per_sqrts = 300.0;  // a rate that may change by 150 rad/s^2
  for (InitialBlock<3>* b :
       {&p.initial.bias_accel_mps2, &p.initial.bias_rate_radps, &p.initial.scale_accel})
    for (double& s : b->sigma) s *= 0.01;  // the sensor is calibrated
  return p;
}

// The smoothed attitude error (rad) against the truth over the movements, RMS, and the count of
// clipped rate rows.
struct ClipRun {
  double att_rms_rad = 0.0;
  unsigned long clipped = 0;
};

ClipRun smoothed_attitude_error(const std::vector<test::MotionSample>& motion,
                                const FilterParams& params) {
  Ekf ekf(params);
  HistoryRing ring(motion.size());
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    const float dt = k ? 1e-3f : 0.0f;
    ekf.step(dt, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(), s.at_rest);
    ring.push(static_cast<std::int64_t>(k) * 1000000, dt, ekf.x(), ekf.P());
  }
  double sum2 = 0.0;
  long n = 0;
  RtsSmoother smoother(params);
  smoother.smooth(ring, 0, ring.total_pushed() - 1, [&](const SmoothedSample& s) {
    const auto& truth = motion[static_cast<size_t>(s.index)];
    if (truth.at_rest) return;
    const double e = quat_angle_between<double>(s.x.segment<4>(0).cast<double>(), truth.quat);
    sum2 += e * e;
    ++n;
  });
  return {std::sqrt(sum2 / static_cast<double>(std::max(n, 1L))), ekf.counters().skipped_saturated};
}

}  // namespace

TEST(MotionAiding, ClippedRateIsLeftToTheSmoother) {
  // A clipped reading fused as a measurement holds w at the limit while the body turns faster:
  // each turn falls short by the excess (about 0.1 rad here) and the smoother cannot move w
  // where the rows pinned it. Fused with a wide σ, the rest after the turn reveals the missing
  // rotation and the smoother puts it where the rate was unknown. Truth: the analytic motion.
  const auto motion = clipped_turns(9.0);
  const FilterParams pinned = quick_turn_params();
  FilterParams soft = pinned;
  soft.motion.rate_clip_radps = 9.0;
  soft.motion.rate_clip_sigma_radps = 1.0;
  const ClipRun a = smoothed_attitude_error(motion, pinned);
  const ClipRun b = smoothed_attitude_error(motion, soft);
  // the same turns through a gyroscope that does not clip
  const ClipRun ideal = smoothed_attitude_error(clipped_turns(1e9), pinned);
  const std::string msg = "smoothed attitude RMS over the turns: clipped rows fused as measured " +
                          std::to_string(a.att_rms_rad * 180.0 / kPi) + " deg, with the clip " +
                          std::to_string(b.att_rms_rad * 180.0 / kPi) + " deg (" +
                          std::to_string(b.clipped) + " clipped rows), unclipped gyroscope " +
                          std::to_string(ideal.att_rms_rad * 180.0 / kPi) + " deg";
  UT_PRINT(msg.c_str());
  LONGS_EQUAL(0, a.clipped);
  CHECK_TEXT(b.clipped > 100, msg.c_str());  // about 10 turns of 0.1 s above 9 rad/s
  CHECK_TEXT(b.att_rms_rad < 0.5 * a.att_rms_rad, msg.c_str());
}

TEST(MotionAiding, ClippedRateRowsAsTheDoubleReference) {
  // The float filter softens the same rate rows as the dense double reference, with the same
  // result. (Skipping them instead, tried: the two part by 139 deg within three turns.)
  const auto motion = clipped_turns(9.0);
  for (const double sigma : {1.0, 3.0}) {
    FilterParams p = quick_turn_params();
    p.motion.rate_clip_radps = 9.0;
    p.motion.rate_clip_sigma_radps = sigma;
    Ekf ekf(p);
    EkfReference ref(p);
    double max_att_rad = 0.0;
    for (size_t k = 0; k < 4000; ++k) {  // the first three turns
      const auto& s = motion[k];
      const double dt = k ? 1e-3 : 0.0;
      const unsigned sf = ekf.step(static_cast<float>(dt), s.accel_meas_mps2.cast<float>(),
                                   s.rate_meas_radps.cast<float>(), s.at_rest);
      const unsigned sd = ref.step(dt, s.accel_meas_mps2, s.rate_meas_radps, s.at_rest);
      CHECK_EQUAL(sd & kStatusSkippedSaturated, sf & kStatusSkippedSaturated);
      max_att_rad = std::max(
          max_att_rad,
          quat_angle_between<double>(ekf.x().segment<4>(0).cast<double>(), ref.x().segment<4>(0)));
    }
    const std::string msg = "sigma " + std::to_string(sigma) + ": float vs double attitude " +
                            std::to_string(max_att_rad * 180.0 / kPi) + " deg";
    UT_PRINT(msg.c_str());
    LONGS_EQUAL(ref.counters().skipped_saturated, ekf.counters().skipped_saturated);
    CHECK(ekf.counters().skipped_saturated > 0);
    CHECK_TEXT(max_att_rad < 1e-3, msg.c_str());
  }
}
