// The float EKF against the double reference, its numerical safeguards, and the
// filter-behaviour corrections of docs/filter.md (#correction-7, 9, 10, 11).

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "jumptrack/core/ekf.hpp"
#include "jumptrack/analysis/ekf_reference.hpp"
#include "jumptrack/core/constants.hpp"
#include "synthetic_motion.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

using namespace jt;
using namespace jt::state;

namespace {

double attitude_error_deg(const Vec4<double>& a, const Vec4<double>& b) {
  return quat_angle_between(a, b) / kDegToRad;
}

double min_eig_ratio(const Ekf::StateMat& P) {
  const Eigen::MatrixXd Pd = P.cast<double>();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(Pd);
  return es.eigenvalues().minCoeff() / Pd.trace();
}

double asymmetry(const Ekf::StateMat& P) { return (P - P.transpose()).cwiseAbs().maxCoeff(); }

struct Comparison {
  double max_att_deg = 0, max_pos_m = 0;
  long worst_step = -1;
};

// Runs both filters over the motion and records the largest float-vs-double difference.
Comparison compare_with_reference(const std::vector<test::MotionSample>& motion,
                                  const FilterParams& params) {
  Ekf ekf(params);
  EkfReference ref(params);
  Comparison c;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    const double dt = k == 0 ? 0.0 : s.t_s - motion[k - 1].t_s;
    ekf.step(static_cast<float>(dt), s.accel_meas_mps2.cast<float>(),
             s.rate_meas_radps.cast<float>(), s.at_rest);
    ref.step(dt, s.accel_meas_mps2, s.rate_meas_radps, s.at_rest);
    const Vec4<double> qf = ekf.x().segment<4>(kQuat.offset).cast<double>();
    const Vec4<double> qd = ref.x().segment<4>(kQuat.offset);
    const double att = attitude_error_deg(qf, qd);
    const double pos =
        (ekf.x().segment<3>(kPos.offset).cast<double>() - ref.x().segment<3>(kPos.offset)).norm();
    if (att > c.max_att_deg || pos > c.max_pos_m) c.worst_step = static_cast<long>(k);
    c.max_att_deg = std::max(c.max_att_deg, att);
    c.max_pos_m = std::max(c.max_pos_m, pos);
  }
  return c;
}

// calibrated = the filter starts from the true sensor errors with 1 % of the seed's P0 for
// them, as it runs after calibration. Uncalibrated, position is ill-conditioned (biases and
// scales unobservable from one pose, docs/filter.md#numerics-of-the-float-filter): float and double
// then drift apart by millimetres in position while still agreeing in attitude.
void check_comparison(double duration_s, bool calibrated, double max_att_deg, double max_pos_m,
                      double accel_time_constant_s = 0.0, double vel_walk_mps_per_sqrts = 0.0) {
  test::MotionOptions o;
  o.duration_s = duration_s;
  o.bias_accel_mps2 = Vec3<double>(0.05, -0.03, 0.08);
  o.bias_rate_radps = Vec3<double>(0.01, -0.005, 0.002);
  const auto motion = test::make_motion(o);
  FilterParams params;
  params.process.accel_time_constant_s = accel_time_constant_s;
  params.process.vel_walk_mps_per_sqrts = vel_walk_mps_per_sqrts;
  if (calibrated) {
    InitialState& init = params.initial;
    for (int i = 0; i < 3; ++i) {
      init.bias_accel_mps2.value[i] = o.bias_accel_mps2(i);
      init.bias_rate_radps.value[i] = o.bias_rate_radps(i);
    }
    for (InitialBlock<3>* b : {&init.bias_accel_mps2, &init.bias_rate_radps, &init.scale_accel})
      for (double& s : b->sigma) s *= 0.01;
  }
  const Comparison c = compare_with_reference(motion, params);
  const std::string msg = "float vs double: max attitude " + std::to_string(c.max_att_deg) +
                          " deg, max position " + std::to_string(c.max_pos_m * 1e3) +
                          " mm (worst at step " + std::to_string(c.worst_step) + ")";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(c.max_att_deg <= max_att_deg, msg.c_str());
  CHECK_TEXT(c.max_pos_m <= max_pos_m, msg.c_str());
}

// An overconfident start: the accelerometer bias is 0.3 m/s^2 off per axis but P0 claims
// 1e-4 m/s^2, so through a movement velocity drifts far outside P_vv: the case that
// Safeguards::velocity_reset_nis is for.
FilterParams overconfident_params(const test::MotionOptions& o, double velocity_reset_nis) {
  FilterParams params;
  InitialState& init = params.initial;
  for (int i = 0; i < 3; ++i) {
    init.bias_accel_mps2.value[i] = o.bias_accel_mps2(i) + 0.3;
    init.bias_rate_radps.value[i] = o.bias_rate_radps(i);
    init.bias_accel_mps2.sigma[i] = 1e-4;
  }
  for (InitialBlock<3>* b : {&init.bias_rate_radps, &init.scale_accel})
    for (double& s : b->sigma) s *= 0.01;
  params.safeguards.velocity_reset_nis = velocity_reset_nis;
  return params;
}

/// The synthetic motion's default sensor, 10 s (rest, movement, rest).
std::vector<test::MotionSample> ten_seconds_of_motion() {
  test::MotionOptions o;
  o.duration_s = 10.0;
  return test::make_motion(o);
}

test::MotionOptions reset_motion_options() {
  test::MotionOptions o;
  o.duration_s = 10.0;
  o.bias_accel_mps2 = Vec3<double>(0.05, -0.03, 0.08);
  o.bias_rate_radps = Vec3<double>(0.01, -0.005, 0.002);
  return o;
}

}  // namespace

TEST_GROUP(EkfVsReference){};

TEST(EkfVsReference, VelocityResetAgreesEveryStep) {
  // The NIS test and the re-initialisation, float against the dense double reference: the same
  // steps reset, and the states agree at every step.
  const test::MotionOptions o = reset_motion_options();
  const auto motion = test::make_motion(o);
  const FilterParams params = overconfident_params(o, 100.0);
  Ekf ekf(params);
  EkfReference ref(params);
  double max_att_deg = 0.0, max_vel_mps = 0.0;
  int resets = 0;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    const double dt = k == 0 ? 0.0 : s.t_s - motion[k - 1].t_s;
    const unsigned sf = ekf.step(static_cast<float>(dt), s.accel_meas_mps2.cast<float>(),
                                 s.rate_meas_radps.cast<float>(), s.at_rest);
    const unsigned sd = ref.step(dt, s.accel_meas_mps2, s.rate_meas_radps, s.at_rest);
    CHECK_EQUAL((sd & kStatusVelocityReset) != 0, (sf & kStatusVelocityReset) != 0);
    if (sf & kStatusVelocityReset) {
      ++resets;
      CHECK(s.at_rest && !motion[k - 1].at_rest);  // the first zero-velocity update of a rest
    }
    max_att_deg = std::max(max_att_deg, attitude_error_deg(ekf.x().segment<4>(0).cast<double>(),
                                                           ref.x().segment<4>(0)));
    max_vel_mps = std::max(
        max_vel_mps,
        (ekf.x().segment<3>(kVel.offset).cast<double>() - ref.x().segment<3>(kVel.offset)).norm());
  }
  const std::string msg = std::to_string(resets) + " resets; float vs double: attitude " +
                          std::to_string(max_att_deg) + " deg, velocity " +
                          std::to_string(max_vel_mps * 1e3) + " mm/s";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(resets >= 2, msg.c_str());  // 10 s: rests at 4 and 8 s follow a movement
  LONGS_EQUAL(resets, ekf.counters().velocity_resets);
  LONGS_EQUAL(resets, ref.counters().velocity_resets);
  CHECK_TEXT(max_att_deg < 0.01, msg.c_str());
  CHECK_TEXT(max_vel_mps < 1e-3, msg.c_str());
}

TEST(EkfVsReference, RollingRestAgreesEveryStepAndIsTheRowsVariance) {
  // MeasurementNoise::zero_velocity_lever_m: each v = 0 row's variance adds (lever |w|)^2, w the
  // filter's body rate at the row. (1) Over a synthetic motion, float against the dense double
  // reference, which writes the same variance, with the lever large enough to matter. (2) One
  // rest step after a moving one: the same as a filter without the lever whose zero-velocity
  // sigma is sqrt(sigma^2 + (lever |w|)^2) for that w.
  const auto motion = ten_seconds_of_motion();
  FilterParams params;
  params.measurement.zero_velocity_mps = 0.01;
  // 0.5 m: the synthetic rests are still (|w| is the gyro's noise), so a foot's few cm would
  // hardly move the estimate
  params.measurement.zero_velocity_lever_m = 0.5;
  params.measurement.fuse_zero_rate = false;  // a rolling foot: v = 0 only
  for (double& sigma : params.initial.bias_rate_radps.sigma) sigma = 1e-4;  // w takes the rate
  const Comparison c = compare_with_reference(motion, params);
  FilterParams stiff = params;
  stiff.measurement.zero_velocity_lever_m = 0.0;
  Ekf with(params), without(stiff);
  double moved_mps = 0.0;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& m = motion[k];
    const float dt = k ? 1e-3f : 0.0f;
    with.step(dt, m.accel_meas_mps2.cast<float>(), m.rate_meas_radps.cast<float>(), m.at_rest);
    without.step(dt, m.accel_meas_mps2.cast<float>(), m.rate_meas_radps.cast<float>(), m.at_rest);
    moved_mps = std::max(
        moved_mps,
        static_cast<double>(
            (with.x().segment<3>(kVel.offset) - without.x().segment<3>(kVel.offset)).norm()));
  }
  const std::string msg = "rolling rest, float vs double: attitude " +
                          std::to_string(c.max_att_deg) + " deg, position " +
                          std::to_string(c.max_pos_m * 1e3) + " mm; against no lever: velocity " +
                          std::to_string(moved_mps * 1e3) + " mm/s apart";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(c.max_att_deg <= 0.01, msg.c_str());
  CHECK_TEXT(c.max_pos_m <= 1e-3, msg.c_str());
  CHECK_TEXT(moved_mps > 1e-4, msg.c_str());  // the lever does reach the estimate

  Ekf a(params);
  const Vec3<float> rate(0.8f, -0.5f, 1.5f), accel(0.3f, -0.2f, 9.9f);
  for (int k = 0; k < 50; ++k) a.step(k ? 1e-3f : 0.0f, accel, rate, false);  // w follows the gyro
  const double w = a.x().segment<3>(kRate.offset).cast<double>().norm();
  FilterParams equivalent = stiff;
  equivalent.measurement.zero_velocity_mps = std::sqrt(0.01 * 0.01 + 0.5 * 0.5 * w * w);
  Ekf b(equivalent);
  for (int k = 0; k < 50; ++k) b.step(k ? 1e-3f : 0.0f, accel, rate, false);
  a.step(1e-3f, accel, rate, true);
  b.step(1e-3f, accel, rate, true);
  CHECK_TEXT(w > 1.0, std::to_string(w).c_str());
  const double dv = (a.x() - b.x()).cast<double>().cwiseAbs().maxCoeff();
  const double dp = (a.P() - b.P()).cast<double>().cwiseAbs().maxCoeff() /
                    b.P().cast<double>().cwiseAbs().maxCoeff();
  CHECK_TEXT(dv < 1e-6 && dp < 1e-5,
             ("one rest step: x " + std::to_string(dv) + ", P " + std::to_string(dp)).c_str());
}

// Short version for the sanitizer and qemu passes; the 60 s version is in EkfLong.
TEST(EkfVsReference, TenSecondsAgreeEveryStep) { check_comparison(10.0, true, 0.01, 1e-3); }

TEST(EkfVsReference, MeanRevertingAccelerationAgreesEveryStep) {
  check_comparison(10.0, true, 0.01, 1e-3, 0.5);
}

TEST(EkfVsReference, VelocityNoiseAgreesEveryStep) {
  // with the mean-reverting a_g, as configs/broad.toml combines them
  check_comparison(10.0, true, 0.01, 1e-3, 0.02, 0.5);
}

TEST(EkfVsReference, UncalibratedTenSecondsAttitudeAgrees) {
  check_comparison(10.0, false, 0.01, 2e-2);
}

TEST(EkfVsReference, PredictAloneMatchesDenseForm) {
  // The structured F P F^T + Q against the dense reference after one step from a random P.
  std::mt19937 rng(3);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd A(kSize, kSize);
  for (int i = 0; i < kSize; ++i)
    for (int j = 0; j < kSize; ++j) A(i, j) = 0.1 * nd(rng);
  Eigen::MatrixXd P = A * A.transpose() + 0.01 * Eigen::MatrixXd::Identity(kSize, kSize);
  Eigen::VectorXd x(kSize);
  for (int i = 0; i < kSize; ++i) x(i) = nd(rng);
  x.segment<4>(0).normalize();
  // random-walk a_g, mean-reverting, velocity noise, without the q-w cross term, and the seed's
  // printed F (the float filter and the reference share model.hpp's blocks, but the reference
  // forms F and Q densely and multiplies them out: F P F^T + Q)
  struct Case {
    double tau_s, vel_walk;
    bool cross_term, printed;
  };
  const Case cases[] = {{0.0, 0.0, true, false},
                        {0.05, 0.0, true, false},
                        {0.0, 0.8, true, false},
                        {0.0, 0.0, false, false},
                        {0.05, 0.8, true, true}};
  for (const Case& c : cases) {
    const double tau_s = c.tau_s;
    FilterParams params;
    params.process.accel_time_constant_s = tau_s;
    params.process.vel_walk_mps_per_sqrts = c.vel_walk;
    params.process.quat_rate_cross_term = c.cross_term;
    if (c.printed) params.variant = ModelVariant::kOriginalDerivation;
    Ekf ekf(params);
    EkfReference ref(params);
    ekf.set_state(x.cast<float>(), P.cast<float>());
    ref.set_state(x, P);
    ekf.predict(0.01f);
    ref.predict(0.01);
    const double err = (ekf.P().cast<double>() - ref.P()).cwiseAbs().maxCoeff();
    DOUBLES_EQUAL(0.0, err, 1e-5 * ref.P().cwiseAbs().maxCoeff());
    DOUBLES_EQUAL(0.0, (ekf.x().cast<double>() - ref.x()).cwiseAbs().maxCoeff(), 1e-5);
    DOUBLES_EQUAL(0.0, asymmetry(ekf.P()), 0.0);
    if (tau_s > 0.0)  // the decay did act: a_g shrank by exp(-dt / tau)
      DOUBLES_EQUAL(std::exp(-0.01 / tau_s) * x(kAccel.offset), ref.x()(kAccel.offset), 1e-12);
  }
}

TEST(EkfVsReference, StartFromTheSeedsX0AndP0) {
  // InitialState's defaults are the seed's x0 and P0 (docs/filter.md#state), written through
  // the layout: q = (1, 0, 0, 0), s_a = 1, everything else 0; sigma 1e-6 for q, a, v, p, w,
  // (0.6, 0.6, 0.8) m/s^2 for b_a, 5 deg/s for b_w, 0.03 for s_a.
  const double x0[kSize] = {1, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
                            0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 1, 1};
  const double deg = kPi / 180.0;
  double sigma0[kSize];
  for (int i = 0; i < 16; ++i) sigma0[i] = 1e-6;
  const double sensor[9] = {0.6, 0.6, 0.8, 5 * deg, 5 * deg, 5 * deg, 0.03, 0.03, 0.03};
  for (int i = 0; i < 9; ++i) sigma0[16 + i] = sensor[i];
  const Ekf ekf;
  const EkfReference ref{FilterParams()};
  for (int i = 0; i < kSize; ++i) {
    DOUBLES_EQUAL(x0[i], ekf.x()(i), 0.0);
    DOUBLES_EQUAL(x0[i], ref.x()(i), 0.0);
    const float s = static_cast<float>(sigma0[i]);
    DOUBLES_EQUAL(s * s, ekf.P()(i, i), 0.0);  // float(sigma)^2, as before the struct
    DOUBLES_EQUAL(sigma0[i] * sigma0[i], ref.P()(i, i), 1e-15 * sigma0[i] * sigma0[i]);
  }
  CHECK((ekf.P() - Ekf::StateMat(ekf.P().diagonal().asDiagonal())).isZero(0.0f));
  // a value set on a named block lands at that block's place in the state
  FilterParams p;
  p.initial.bias_rate_radps.value[1] = 0.25;
  p.initial.vel_global_mps.sigma[2] = 0.5;
  const Ekf moved(p);
  DOUBLES_EQUAL(0.25, moved.x()(kBiasRate.offset + 1), 0.0);
  DOUBLES_EQUAL(0.25f, moved.P()(kVel.offset + 2, kVel.offset + 2), 0.0);
}

TEST(EkfVsReference, ImuUpdateMatchesBatchUpdate) {
  // Sequential scalar fusion at one linearisation point equals the dense batch update.
  test::MotionOptions o;
  o.duration_s = 6.0;
  const auto motion = test::make_motion(o);
  Ekf ekf;
  EkfReference ref;
  for (size_t k = 0; k < 3500; ++k) {  // into the first movement
    const auto& s = motion[k];
    ekf.step(k ? 1e-3f : 0.0f, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(),
             s.at_rest);
  }
  ref.set_state(ekf.x().cast<double>(), ekf.P().cast<double>());
  const Ekf::StateVec x0 = ekf.x();
  ekf.fuse_imu(Vec3<float>(0.3f, -0.2f, 9.9f), Vec3<float>(0.1f, 0.2f, -0.3f));
  ref.fuse_imu(Vec3<double>(0.3, -0.2, 9.9), Vec3<double>(0.1, 0.2, -0.3));
  const Eigen::VectorXd dx_f = (ekf.x() - x0).cast<double>();
  const Eigen::VectorXd dx_d = ref.x() - x0.cast<double>();
  CHECK(dx_d.norm() > 1e-4);
  DOUBLES_EQUAL(0.0, (dx_f - dx_d).norm() / dx_d.norm(), 1e-3);
  DOUBLES_EQUAL(0.0, (ekf.P().cast<double>() - ref.P()).cwiseAbs().maxCoeff(),
                1e-4 * ref.P().cwiseAbs().maxCoeff());
}

TEST_GROUP(EkfLong){};

TEST(EkfLong, SixtySecondsAgreeEveryStep) { check_comparison(60.0, true, 0.01, 1e-3); }

// Ten minutes at 1 kHz, zero-velocity fusion half of the time: P symmetric and PSD to float
// precision, nothing NaN, |q| = 1 (docs/filter.md#correction-7, #correction-9).
TEST(EkfLong, TenMinutesStayConsistent) {
  test::MotionOptions o;
  o.duration_s = 600.0;
  const auto motion = test::make_motion(o);
  Ekf ekf;
  double worst_eig = 1.0, worst_norm = 0.0, worst_asym = 0.0;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    ekf.step(k ? 1e-3f : 0.0f, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(),
             s.at_rest);
    CHECK(ekf.x().allFinite());
    worst_norm =
        std::max(worst_norm, std::abs(static_cast<double>(ekf.x().segment<4>(0).norm()) - 1.0));
    if (k % 997 == 0) {
      CHECK(ekf.P().allFinite());
      worst_eig = std::min(worst_eig, min_eig_ratio(ekf.P()));
      worst_asym = std::max(worst_asym, asymmetry(ekf.P()));
    }
  }
  const std::string msg = "min eig/trace " + std::to_string(worst_eig) + ", max | |q|-1 | " +
                          std::to_string(worst_norm) + ", rejected updates " +
                          std::to_string(ekf.counters().rejected_updates);
  UT_PRINT(msg.c_str());
  CHECK_TEXT(worst_eig >= -1e-6, msg.c_str());
  CHECK_TEXT(worst_norm <= 1e-6, msg.c_str());
  DOUBLES_EQUAL(0.0, worst_asym, 0.0);
  // the filter tracked the motion: attitude of the last sample within a degree of truth
  const double att = attitude_error_deg(ekf.x().segment<4>(0).cast<double>(), motion.back().quat);
  CHECK_TEXT(att < 1.0, ("final attitude error " + std::to_string(att) + " deg").c_str());
}

TEST_GROUP(EkfSafeguards){};

TEST(EkfSafeguards, VelocityResetKeepsTheVelocityErrorOutOfTheOtherStates) {
  // At the first zero-velocity update after the overconfident movement, the reset must leave
  // every state but v as if no zero-velocity row had been fused (the same sample fused without
  // it, zero-rate rows off so that the IMU rows are all that remain). Without the reset the same
  // update moves the attitude: the inconsistent velocity error would go there.
  const test::MotionOptions o = reset_motion_options();
  const auto motion = test::make_motion(o);
  for (const double nis : {100.0, 0.0}) {
    FilterParams params = overconfident_params(o, nis);
    params.measurement.fuse_zero_rate = false;
    Ekf ekf(params);
    size_t k = 1;
    for (; k < motion.size(); ++k) {
      const auto& s = motion[k];
      if (s.at_rest && !motion[k - 1].at_rest)
        break;  // the first zero-velocity update after a movement
      ekf.step(1e-3f, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(), s.at_rest);
    }
    CHECK(k < motion.size());
    const auto& s = motion[k];
    Ekf with_zv = ekf, without_zv = ekf;
    const float v_before_mps = ekf.x().segment<3>(kVel.offset).norm();
    const unsigned status =
        with_zv.step(1e-3f, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(), true);
    without_zv.step(1e-3f, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(), false);
    const double att_deg = attitude_error_deg(with_zv.x().segment<4>(0).cast<double>(),
                                              without_zv.x().segment<4>(0).cast<double>());
    const std::string msg = "nis " + std::to_string(nis) + ": |v| before " +
                            std::to_string(v_before_mps) + " m/s, attitude moved by the update " +
                            std::to_string(att_deg) + " deg";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(v_before_mps > 0.1f, msg.c_str());  // the drift is real
    if (nis > 0.0) {
      CHECK((status & kStatusVelocityReset) != 0);
      for (int i = 0; i < kSize; ++i) {
        if (i >= kVel.offset && i < kVel.end()) continue;
        DOUBLES_EQUAL(without_zv.x()(i), with_zv.x()(i),
                      1e-6 * (1.0 + std::abs(without_zv.x()(i))));
        for (int j = 0; j < kSize; ++j) {
          if (j >= kVel.offset && j < kVel.end()) {
            DOUBLES_EQUAL(0.0, with_zv.P()(i, j), 0.0);  // v is independent of the rest
            continue;
          }
          DOUBLES_EQUAL(without_zv.P()(i, j), with_zv.P()(i, j),
                        1e-6 * std::abs(without_zv.P()(i, i)) + 1e-12);
        }
      }
      CHECK(with_zv.x().segment<3>(kVel.offset).norm() < 1e-6f);
    } else {
      CHECK((status & kStatusVelocityReset) == 0);
      CHECK_TEXT(att_deg > 0.05, msg.c_str());
    }
  }
}

TEST(EkfSafeguards, RejectedInputsLeaveStateBitIdentical) {
  Ekf ekf;
  for (int k = 0; k < 100; ++k)
    ekf.step(1e-3f, Vec3<float>(0.1f, 0.0f, 9.8f), Vec3<float>(0.01f, 0, 0), false);
  const Ekf::StateVec x = ekf.x();
  const Ekf::StateMat P = ekf.P();
  const float nan = std::nanf(""), inf = INFINITY;
  const Vec3<float> ok(0, 0, 9.8f), bad(nan, 0, 9.8f), worse(0, inf, 0);
  LONGS_EQUAL(kStatusRejectedInput, ekf.step(1e-3f, bad, ok, false));
  LONGS_EQUAL(kStatusRejectedInput, ekf.step(1e-3f, ok, worse, true));
  LONGS_EQUAL(kStatusRejectedInput, ekf.step(-1e-3f, ok, ok, false));
  LONGS_EQUAL(kStatusRejectedInput, ekf.step(nan, ok, ok, false));
  LONGS_EQUAL(kStatusRejectedInput, ekf.step(1e6f, ok, ok, false));
  LONGS_EQUAL(kStatusRejectedInput, ekf.predict(inf));
  LONGS_EQUAL(kStatusRejectedInput, ekf.fuse_imu(bad, ok));
  CHECK(std::memcmp(x.data(), ekf.x().data(), sizeof(float) * kSize) == 0);
  CHECK(std::memcmp(P.data(), ekf.P().data(), sizeof(float) * kSize * kSize) == 0);
  LONGS_EQUAL(7, ekf.counters().rejected_inputs);
}

TEST(EkfSafeguards, ZeroDtFusesWithoutPredicting) {
  Ekf ekf;
  ekf.step(1e-3f, Vec3<float>(0, 0, 9.8f), Vec3<float>(0.5f, 0, 0), false);
  const Ekf::StateVec before = ekf.x();
  LONGS_EQUAL(kStatusOk, ekf.predict(0.0f));
  CHECK(std::memcmp(before.data(), ekf.x().data(), sizeof(float) * kSize) == 0);
  // a duplicate-timestamp sample still fuses: the rate estimate moves toward the reading
  ekf.step(0.0f, Vec3<float>(0, 0, 9.8f), Vec3<float>(0.6f, 0, 0), false);
  CHECK(ekf.x()(kRate.offset) > before(kRate.offset));
}

TEST(EkfSafeguards, NoHeapAllocationInSteadyState) {
  // the defaults, and the options of issue 6 on (a limit low enough that the reset fires)
  FilterParams options;
  options.safeguards.velocity_reset_nis = 1e-3;
  options.process.vel_walk_mps_per_sqrts = 0.5;
  options.process.accel_time_constant_s = 0.02;
  for (const FilterParams& params : {FilterParams(), options}) {
    Ekf ekf(params);
    for (int k = 0; k < 10; ++k)
      ekf.step(1e-3f, Vec3<float>(0, 0, 9.8f), Vec3<float>(0, 0, 0), true);
    GlobalMemoryAccountant accountant;
    accountant.start();
    Eigen::internal::set_is_malloc_allowed(false);  // Eigen asserts on any allocation
    for (int k = 0; k < 1000; ++k) {
      ekf.step(1e-3f, Vec3<float>(0.2f, 0.1f, 9.8f), Vec3<float>(0.3f, -0.2f, 0.1f), k % 2 == 0);
      ekf.align_from_rest(Vec3<float>(0.1f, 0.0f, 9.8f));
    }
    for (int k = 0; k < 1000; ++k)  // 50 ms moving, 50 ms at rest: the first v = 0 after each
      ekf.step(1e-3f, Vec3<float>(1.5f, 0.1f, 9.8f), Vec3<float>(0.3f, -0.2f, 0.1f), k % 100 >= 50);
    Eigen::internal::set_is_malloc_allowed(true);
    accountant.stop();
    const SimpleString report = accountant.report();
    STRCMP_CONTAINS("has not noticed any allocations", report.asCharString());
    if (params.safeguards.velocity_reset_nis > 0.0) CHECK(ekf.counters().velocity_resets > 0);
  }
}

TEST(EkfSafeguards, AllocationAccountantSeesAllocations) {
  // Control for the test above: the same accountant does report a heap allocation.
  GlobalMemoryAccountant accountant;
  accountant.start();
  std::vector<double>* v = new std::vector<double>(100, 1.0);
  delete v;
  accountant.stop();
  const SimpleString report = accountant.report();
  CHECK(report.contains("has not noticed") == false);
}

// docs/filter.md#correction-9: hard pseudo-measurements with duplicate timestamps (dt = 0) keep P
// PSD.
TEST(EkfSafeguards, Item9_HardZeroVelocityAtDuplicateTimestamps) {
  FilterParams p;
  p.measurement.zero_velocity_mps = 1e-9;  // the seed's value, not representable in float
  p.measurement.zero_rate_radps = 1e-9;
  Ekf ekf(p);
  for (int k = 0; k < 2000; ++k) {
    const float dt = (k % 5 == 0) ? 0.0f : 1e-3f;
    ekf.step(dt, Vec3<float>(0.05f, -0.02f, 9.81f), Vec3<float>(0.001f, 0, 0), true);
  }
  CHECK(ekf.x().allFinite() && ekf.P().allFinite());
  CHECK(ekf.P().diagonal().minCoeff() >= 0.0f);
  CHECK(min_eig_ratio(ekf.P()) >= -1e-6);
  // the seed's sigma was handled by the conditioning rule, and the handling was counted
  CHECK(ekf.counters().inflated_updates > 0);
}

// docs/filter.md#correction-10: each part of h3 is switchable: v = 0 alone leaves w unconstrained.
TEST(EkfSafeguards, Item10_ZeroVelocityPartsSwitchable) {
  FilterParams p;
  p.measurement.fuse_zero_rate = false;
  Ekf ekf(p);
  Ekf::StateVec x = ekf.x();
  x.segment<3>(kVel.offset) = Vec3<float>(0.5f, -0.5f, 0.2f);
  x.segment<3>(kRate.offset) = Vec3<float>(0.3f, 0.0f, 0.0f);
  Ekf::StateMat P = ekf.P();
  for (int i = 0; i < 3; ++i) {
    P(kVel.offset + i, kVel.offset + i) = 1.0f;
    P(kRate.offset + i, kRate.offset + i) = 1.0f;
  }
  ekf.set_state(x, P);
  ekf.fuse_zero_velocity();
  CHECK(ekf.x().segment<3>(kVel.offset).norm() < 1e-3f);
  DOUBLES_EQUAL(0.3, ekf.x()(kRate.offset), 1e-6);
  p.measurement.fuse_zero_rate = true;
  p.measurement.fuse_zero_velocity = false;
  ekf.set_params(p);
  ekf.set_state(x, P);
  ekf.fuse_zero_velocity();
  DOUBLES_EQUAL(0.5, ekf.x()(kVel.offset), 1e-6);
  CHECK(std::abs(ekf.x()(kRate.offset)) < 1e-3f);
}

// docs/filter.md#correction-11: huge process noise makes the gyro update ill-conditioned in float;
// the ratio is bounded by inflating R, counted, and the filter stays finite with no negative
// variance.
TEST(EkfSafeguards, Item11_ConditioningRatioBounded) {
  FilterParams p;
  p.process.rate_walk_radps_per_sqrts = 100.0 / std::sqrt(1e-3);  // 100 rad/s per step
  p.process.accel_walk_mps2_per_sqrts = 100.0 / std::sqrt(1e-3);
  Ekf ekf(p);
  test::MotionOptions o;
  o.duration_s = 5.0;
  const auto motion = test::make_motion(o);
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    ekf.step(k ? 1e-3f : 0.0f, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(),
             s.at_rest);
  }
  CHECK(ekf.counters().inflated_updates > 0);
  CHECK(ekf.x().allFinite());
  CHECK(ekf.P().diagonal().minCoeff() >= 0.0f);
  CHECK(attitude_error_deg(ekf.x().segment<4>(0).cast<double>(), motion.back().quat) < 2.0);
}

// docs/filter.md#correction-7: after every fusion |q| = 1 and the norm direction carries no
// variance.
TEST(EkfSafeguards, Item7_QuaternionNormalisedAndProjected) {
  Ekf ekf;
  test::MotionOptions o;
  o.duration_s = 5.0;
  const auto motion = test::make_motion(o);
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    ekf.step(k ? 1e-3f : 0.0f, s.accel_meas_mps2.cast<float>(), s.rate_meas_radps.cast<float>(),
             s.at_rest);
    DOUBLES_EQUAL(1.0, ekf.x().segment<4>(0).norm(), 1e-6);
  }
  const Vec4<float> q = ekf.x().segment<4>(0);
  const Mat4<float> Pqq = ekf.P().topLeftCorner<4, 4>();
  const float along = q.dot(Pqq * q);
  CHECK(std::abs(along) <= 1e-6f * Pqq.trace());
}

TEST_GROUP(EkfAlignment){};

TEST(EkfAlignment, TiltFromGravityHeadingZero) {
  std::mt19937 rng(21);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec4<double> q_true = quat_from_euler_zyx<double>(0.0, u(rng), 2.0 * u(rng));
    const Vec3<double> f =
        rotation_global_to_sensor<double>(q_true) * Vec3<double>(0, 0, kStandardGravity_mps2);
    Ekf ekf;
    ekf.align_from_rest(f.cast<float>());
    DOUBLES_EQUAL(0.0, attitude_error_deg(ekf.x().segment<4>(0).cast<double>(), q_true), 1e-3);
    EkfReference ref;
    ref.align_from_rest(f);
    DOUBLES_EQUAL(0.0, attitude_error_deg(ref.x().segment<4>(0), q_true), 1e-9);
  }
}

TEST(EkfAlignment, StaticRunKeepsAttitudeAndPosition) {
  // At rest, tilted, with zero-velocity fusion: nothing drifts.
  const Vec4<double> q_true = quat_from_euler_zyx<double>(0.0, 0.3, -0.5);
  const Vec3<double> f =
      rotation_global_to_sensor<double>(q_true) * Vec3<double>(0, 0, kStandardGravity_mps2);
  Ekf ekf;
  ekf.align_from_rest(f.cast<float>());
  for (int k = 0; k < 20000; ++k) ekf.step(1e-3f, f.cast<float>(), Vec3<float>::Zero(), true);
  CHECK(attitude_error_deg(ekf.x().segment<4>(0).cast<double>(), q_true) < 0.01);
  CHECK(ekf.x().segment<3>(kPos.offset).norm() < 1e-4f);
}

TEST(EkfVsReference, BodyRestSoftZeroVelocityAgreesEveryStep) {
  // Every rest of the motion fused as a standing body's: the soft v = 0 only (sigma
  // body_rest_velocity_mps), no w = 0, no velocity reset. Float against double, and the status
  // bits say which update it was.
  const auto motion = ten_seconds_of_motion();
  FilterParams params;
  params.measurement.body_rest_velocity_mps = 0.02;
  params.safeguards.velocity_reset_nis = 1.0;  // would fire on a hard rest; never on a body
  Ekf ekf(params);
  EkfReference ref(params);
  double max_att_deg = 0.0, max_vel_mps = 0.0;
  int body_steps = 0;
  for (size_t k = 0; k < motion.size(); ++k) {
    const auto& s = motion[k];
    const double dt = k == 0 ? 0.0 : s.t_s - motion[k - 1].t_s;
    const RestKind rest = s.at_rest ? RestKind::kBody : RestKind::kMoving;
    const unsigned sf = ekf.step(static_cast<float>(dt), s.accel_meas_mps2.cast<float>(),
                                 s.rate_meas_radps.cast<float>(), rest);
    const unsigned sd = ref.step(dt, s.accel_meas_mps2, s.rate_meas_radps, rest);
    CHECK_EQUAL(s.at_rest, (sf & kStatusBodyRest) != 0);
    CHECK_EQUAL(s.at_rest, (sf & kStatusZeroVelocity) != 0);
    CHECK_EQUAL(sf & (kStatusBodyRest | kStatusZeroVelocity | kStatusVelocityReset),
                sd & (kStatusBodyRest | kStatusZeroVelocity | kStatusVelocityReset));
    CHECK_EQUAL(0u, sf & kStatusVelocityReset);
    if (s.at_rest) ++body_steps;
    // w = 0 is not fused: once the gyroscope has set it, the rate variance stays what the
    // gyroscope alone leaves (0.055 deg/s: ~1e-6 rad^2/s^2), far above the 1e-8 rad^2/s^2 that a
    // hard zero-rate update (1e-4 rad/s) would drive it to
    if (s.at_rest && k > 100) CHECK(ekf.P()(kRate.offset, kRate.offset) > 1e-7f);
    max_att_deg = std::max(max_att_deg, attitude_error_deg(ekf.x().segment<4>(0).cast<double>(),
                                                           ref.x().segment<4>(0)));
    max_vel_mps = std::max(
        max_vel_mps,
        (ekf.x().segment<3>(kVel.offset).cast<double>() - ref.x().segment<3>(kVel.offset)).norm());
  }
  const std::string msg =
      std::to_string(body_steps) + " body-rest steps; float vs double: " + "attitude " +
      std::to_string(max_att_deg) + " deg, velocity " + std::to_string(max_vel_mps * 1e3) + " mm/s";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(body_steps > 1000, msg.c_str());
  CHECK_TEXT(max_att_deg < 0.01, msg.c_str());
  CHECK_TEXT(max_vel_mps < 1e-3, msg.c_str());
  // at the end (at rest) the velocity is anchored to about the soft sigma, not to 1e-4 m/s
  const double sigma_v = std::sqrt(static_cast<double>(ekf.P()(kVel.offset, kVel.offset)));
  CHECK_TEXT(sigma_v > 1e-3 && sigma_v < 0.02, ("sigma_v " + std::to_string(sigma_v)).c_str());
}
