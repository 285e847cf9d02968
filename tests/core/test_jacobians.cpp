// Every analytic Jacobian of the model against central finite differences in double, and one
// test per item of docs/filter.md#corrections-to-the-seed that is a property of the model itself.

#include <cmath>
#include <functional>
#include <random>

#include <Eigen/Eigenvalues>

#include "jumptrack/core/model.hpp"
#include "jumptrack/core/constants.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::state;
using SV = model::StateVec<double>;

namespace {

Eigen::MatrixXd numeric_jacobian(const std::function<Eigen::VectorXd(const SV&)>& f, const SV& x,
                                 double step = 1e-6) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), kSize);
  for (int j = 0; j < kSize; ++j) {
    SV xp = x, xm = x;
    const double h = step * std::max(1.0, std::abs(x(j)));
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

double max_abs_diff(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff();
}

SV random_state(std::mt19937& rng, double rate_norm) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SV x;
  for (int i = 0; i < kSize; ++i) x(i) = u(rng);
  x.segment<4>(kQuat.offset).normalize();
  Vec3<double> w(u(rng), u(rng), u(rng));
  x.segment<3>(kRate.offset) = rate_norm * w.normalized();
  for (int i = 0; i < 3; ++i) x(kScaleAccel.offset + i) = 1.0 + 0.05 * u(rng);
  x.segment<3>(kAccel.offset) *= 5.0;
  return x;
}

SV identity_state() {
  SV x = SV::Zero();
  x(kQuat.offset) = 1.0;
  x.segment<3>(kScaleAccel.offset).setOnes();
  return x;
}

void check_transition_jacobian(const SV& x, double dt, double tol,
                               const ProcessNoise& noise = ProcessNoise()) {
  const Eigen::MatrixXd J = model::J_f_x<double>(x, dt, ModelVariant::kCorrected, noise);
  const Eigen::MatrixXd Jn = numeric_jacobian(
      [dt, &noise](const SV& s) {
        return Eigen::VectorXd(model::transition<double>(s, dt, noise));
      },
      x);
  const double err = max_abs_diff(J, Jn);
  if (err > tol) {
    FAIL(("J_f_x differs from finite differences by " + std::to_string(err) + " at |w| = " +
          std::to_string(x.segment<3>(kRate.offset).norm()) + ", dt = " + std::to_string(dt))
             .c_str());
  }
}

void check_accel_jacobian(const SV& x, double tol) {
  const Eigen::MatrixXd J = model::J_haccel_x<double>(x, kStandardGravity_mps2);
  const Eigen::MatrixXd Jn = numeric_jacobian(
      [](const SV& s) { return Eigen::VectorXd(model::h_accel<double>(s, kStandardGravity_mps2)); },
      x);
  DOUBLES_EQUAL(0.0, max_abs_diff(J, Jn), tol);
}

}  // namespace

TEST_GROUP(Jacobians){};

TEST(Jacobians, TransitionAtIdentityAndZeroRate) {
  SV x = identity_state();
  for (double dt : {1e-3, 1e-2, 0.1}) check_transition_jacobian(x, dt, 1e-8);
}

TEST(Jacobians, TransitionAtTinyRates) {
  std::mt19937 rng(1);
  for (double w : {0.0, 1e-8, 1e-4}) {
    for (int trial = 0; trial < 5; ++trial) {
      SV x = random_state(rng, w);
      for (double dt : {1e-3, 1e-2}) check_transition_jacobian(x, dt, 1e-8);
    }
  }
}

TEST(Jacobians, TransitionAtLargeRate) {
  std::mt19937 rng(2);
  for (int trial = 0; trial < 5; ++trial) {
    SV x = random_state(rng, 20.0);
    for (double dt : {1e-3, 1e-2, 0.1}) check_transition_jacobian(x, dt, 1e-7);
  }
}

TEST(Jacobians, TransitionAtRandomStates) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    SV x = random_state(rng, 3.0 * (trial + 1) / 20.0);
    check_transition_jacobian(x, 0.01, 1e-8);
  }
}

TEST(Jacobians, TransitionWithMeanRevertingAcceleration) {
  // accel_time_constant_s > 0: a_g decays by exp(-dt / tau) per step.
  std::mt19937 rng(4);
  ProcessNoise n;
  n.accel_time_constant_s = 0.3;
  for (int trial = 0; trial < 5; ++trial) {
    SV x = random_state(rng, 2.0);
    for (double dt : {1e-3, 1e-2, 0.1}) {
      const double decay = model::accel_decay<double>(n, dt);
      DOUBLES_EQUAL(std::exp(-dt / 0.3), decay, 1e-15);
      check_transition_jacobian(x, dt, 1e-8, n);
      const SV xn = model::transition<double>(x, dt, n);
      for (int i = 0; i < 3; ++i)
        DOUBLES_EQUAL(decay * x(kAccel.offset + i), xn(kAccel.offset + i), 1e-15);
    }
  }
  DOUBLES_EQUAL(1.0, model::accel_decay<double>(ProcessNoise(), 0.01),
                0.0);  // default: random walk
}

TEST(Jacobians, VelocityNoiseIsTheExactDiscretisationOfWhiteNoiseOnV) {
  // vel_walk_mps_per_sqrts: a white noise of density q on v, integrated into p. Its part of Q
  // (Q with the option minus Q without) is exact only if two half steps, propagated through
  // v, p's own transition [1 0; dt 1], give one full step; and it must be the limit of a
  // discrete random walk on v over many substeps (brute force, written independently).
  std::mt19937 rng(5);
  const SV x = random_state(rng, 1.0);
  ProcessNoise off, on;
  on.vel_walk_mps_per_sqrts = 0.7;
  const double q = 0.49;
  auto block = [&](double dt) {
    const model::StateMat<double> d =
        model::process_noise<double>(x, dt, on) - model::process_noise<double>(x, dt, off);
    Eigen::Matrix2d b;
    b << d(kVel.offset, kVel.offset), d(kVel.offset, kPos.offset), d(kPos.offset, kVel.offset),
        d(kPos.offset, kPos.offset);
    // only v and p change, each axis alike and uncoupled
    Eigen::MatrixXd rest = d;
    for (int i = 0; i < 3; ++i)
      for (int a : {kVel.offset, kPos.offset})
        for (int b2 : {kVel.offset, kPos.offset}) rest(a + i, b2 + i) = 0.0;
    DOUBLES_EQUAL(0.0, rest.cwiseAbs().maxCoeff(), 1e-15);
    return b;
  };
  for (double dt : {1e-3, 0.0035, 0.1, 1.0}) {
    const Eigen::Matrix2d full = block(dt), half = block(dt / 2);
    Eigen::Matrix2d phi;
    phi << 1, 0, dt / 2, 1;
    const Eigen::Matrix2d composed = phi * half * phi.transpose() + half;
    CHECK_TEXT((composed - full).cwiseAbs().maxCoeff() <= 1e-12 * full.cwiseAbs().maxCoeff(),
               "composition");
    // brute force: N steps of v += w (var q h), p += h v (the new v: p then carries the walk)
    const int N = 20000;
    const double h = dt / N;
    Eigen::Matrix2d P = Eigen::Matrix2d::Zero();
    Eigen::Matrix2d step;
    step << 1, 0, h, 1;
    for (int k = 0; k < N; ++k) {
      P(0, 0) += q * h;
      P = step * P * step.transpose();
    }
    CHECK_TEXT((P - full).cwiseAbs().maxCoeff() <= 1e-3 * full.cwiseAbs().maxCoeff(),
               "random-walk limit");
  }
  DOUBLES_EQUAL(0.0,
                (model::process_noise<double>(x, 0.01, off) -
                 model::process_noise<double>(x, 0.01, ProcessNoise()))
                    .cwiseAbs()
                    .maxCoeff(),
                0.0);
}

TEST(Jacobians, NoiseOverStepIsTheExactDiscretisationOfWhiteJerk) {
  // noise_over_step: the jerk noise acts over the step, so Q's [a, v, p] block is exact only if
  // two half steps through the chain's own transition (a -> v -> p) give one full step, and it
  // is the limit of many substeps (brute force). The seed's Q (an impulse at the step's start)
  // fails the composition: that is the right sum the option removes.
  std::mt19937 rng(9);
  const SV x = random_state(rng, 1.0);
  ProcessNoise seed, over;
  over.noise_over_step = true;
  const double q = seed.accel_walk_mps2_per_sqrts * seed.accel_walk_mps2_per_sqrts;
  auto chain = [&](double dt, const ProcessNoise& n) {
    const model::StateMat<double> Q = model::process_noise<double>(x, dt, n);
    const int offs[3] = {kAccel.offset, kVel.offset, kPos.offset};
    Eigen::Matrix3d b;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) b(i, j) = Q(offs[i] + 1, offs[j] + 1);  // the y axis
    return b;
  };
  auto phi = [](double h) {
    Eigen::Matrix3d f;
    f << 1, 0, 0, h, 1, 0, h * h / 2, h, 1;
    return f;
  };
  for (double dt : {1e-3, 0.01, 0.1}) {
    const Eigen::Matrix3d full = chain(dt, over), half = chain(dt / 2, over);
    const Eigen::Matrix3d composed = phi(dt / 2) * half * phi(dt / 2).transpose() + half;
    CHECK_TEXT((composed - full).cwiseAbs().maxCoeff() <= 1e-12 * full.cwiseAbs().maxCoeff(),
               "composition");
    const Eigen::Matrix3d seed_full = chain(dt, seed), seed_half = chain(dt / 2, seed);
    const Eigen::Matrix3d seed_composed =
        phi(dt / 2) * seed_half * phi(dt / 2).transpose() + seed_half;
    CHECK_TEXT((seed_composed - seed_full).cwiseAbs().maxCoeff() > 0.1 * seed_full(1, 1),
               "the seed's impulse does not compose");
    // brute force: N substeps of a += w (var q h), then v += h a, p += h v + h^2/2 a
    const int N = 20000;
    const double h = dt / N;
    Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
    for (int k = 0; k < N; ++k) {
      P(0, 0) += q * h;
      P = phi(h) * P * phi(h).transpose();
    }
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        CHECK_TEXT(std::abs(P(i, j) - full(i, j)) <= 1e-3 * std::abs(full(i, j)),
                   "white-jerk limit");
  }
  // the attitude: the q-w cross term halves, the q-q block is a third (w_s's noise over the
  // step, integrated once and twice), every other block is the seed's
  const double dt = 0.01;
  const model::StateMat<double> Qs = model::process_noise<double>(x, dt, seed);
  const model::StateMat<double> Qo = model::process_noise<double>(x, dt, over);
  DOUBLES_EQUAL(0.0,
                (Qo.block<4, 3>(kQuat.offset, kRate.offset) -
                 0.5 * Qs.block<4, 3>(kQuat.offset, kRate.offset))
                    .norm(),
                1e-15);
  DOUBLES_EQUAL(
      0.0,
      (Qo.block<4, 4>(kQuat.offset, kQuat.offset) - Qs.block<4, 4>(kQuat.offset, kQuat.offset) / 3)
          .norm(),
      1e-18);
  model::StateMat<double> d = Qo - Qs;
  d.block<4, 4>(kQuat.offset, kQuat.offset).setZero();
  d.block<4, 3>(kQuat.offset, kRate.offset).setZero();
  d.block<3, 4>(kRate.offset, kQuat.offset).setZero();
  for (int a : {kAccel.offset, kVel.offset, kPos.offset})
    for (int b : {kAccel.offset, kVel.offset, kPos.offset}) d.block<3, 3>(a, b).setZero();
  DOUBLES_EQUAL(0.0, d.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Jacobians, TransitionSeriesBranchMatchesClosedForm) {
  // The series of (t cos t - sin t) / t^3 used below t = 0.5 equals the closed form there
  // (in double the closed form is still accurate at these t).
  for (double t : {0.1, 0.3, 0.4999999}) {
    DOUBLES_EQUAL((t * std::cos(t) - std::sin(t)) / (t * t * t), model::dsinc_kernel<double>(t),
                  1e-11);
  }
}

TEST(Jacobians, AccelerometerAtIdentityAndRandomStates) {
  check_accel_jacobian(identity_state(), 1e-7);
  std::mt19937 rng(4);
  for (int trial = 0; trial < 20; ++trial) check_accel_jacobian(random_state(rng, 1.0), 1e-7);
  // with a non-unit q: R_q is quadratic in q, the Jacobian must follow
  // (docs/filter.md#correction-7)
  SV x = random_state(rng, 1.0);
  x.segment<4>(kQuat.offset) *= 1.3;
  check_accel_jacobian(x, 1e-6);
}

TEST(Jacobians, GyroscopeAndZeroVelocity) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 5; ++trial) {
    const SV x = random_state(rng, 2.0);
    const Eigen::MatrixXd Jr =
        numeric_jacobian([](const SV& s) { return Eigen::VectorXd(model::h_rate<double>(s)); }, x);
    DOUBLES_EQUAL(0.0, max_abs_diff(model::J_hrate_x<double>(), Jr), 1e-9);
    const Eigen::MatrixXd Jz = numeric_jacobian(
        [](const SV& s) { return Eigen::VectorXd(model::h_zero_velocity<double>(s)); }, x);
    DOUBLES_EQUAL(0.0, max_abs_diff(model::J_hzv_x<double>(), Jz), 1e-9);
  }
}

TEST(Jacobians, FloatPropagationMatchesDoubleNearZeroRate) {
  // the closed form cancels in float near |w| = 0 (docs/filter.md#correction-2): the series keeps
  // F12 exact
  std::mt19937 rng(6);
  for (double w : {0.0, 1e-8, 1e-4, 1e-2, 1.0, 20.0}) {
    const SV x = random_state(rng, w);
    const Vec4<double> q = x.segment<4>(kQuat.offset);
    const Vec3<double> wv = x.segment<3>(kRate.offset);
    const auto d = model::propagate_quat<double>(q, wv, 1e-3);
    const auto f = model::propagate_quat<float>(q.cast<float>(), wv.cast<float>(), 1e-3f);
    CHECK(f.J_q_w.allFinite() && f.J_q_q.allFinite() && f.q_next.allFinite());
    DOUBLES_EQUAL(0.0, (f.J_q_w.cast<double>() - d.J_q_w).cwiseAbs().maxCoeff(), 1e-9);
    DOUBLES_EQUAL(0.0, (f.q_next.cast<double>() - d.q_next).cwiseAbs().maxCoeff(), 1e-6);
  }
}

// ---- one test per correction of docs/filter.md#corrections-to-the-seed (model properties; filter
// behaviour is in test_ekf.cpp) ----

TEST_GROUP(SeedCorrections){};

// Item 1: the printed F12 = sin(|w|dt/2)/|w| Xi(q) is off by ~0.29 |w| dt; ours is exact.
TEST(SeedCorrections, Correction1_F12IncludesDerivativeOfTrigFactors) {
  std::mt19937 rng(11);
  const SV x = random_state(rng, 20.0);
  const double dt = 0.01;
  const Vec4<double> q = x.segment<4>(kQuat.offset);
  const Vec3<double> w = x.segment<3>(kRate.offset);
  const double n = w.norm();
  const Mat43<double> printed = std::sin(n * dt / 2) / n * quat_xi(q);
  const Eigen::MatrixXd Jn = numeric_jacobian(
      [dt](const SV& s) { return Eigen::VectorXd(model::transition<double>(s, dt)); }, x);
  const Eigen::MatrixXd numeric_f12 = Jn.block(kQuat.offset, kRate.offset, 4, 3);
  const double rel_printed = (printed - numeric_f12).norm() / numeric_f12.norm();
  const double rel_ours =
      (model::propagate_quat<double>(q, w, dt).J_q_w - numeric_f12).norm() / numeric_f12.norm();
  CHECK(rel_printed > 0.02);  // ~6 % at 20 rad/s and 100 Hz (docs/filter.md#correction-1)
  CHECK(rel_ours < 1e-7);
}

// Item 2: no division by |w|: f1 -> q, F11 -> I, F12 -> (dt/2) Xi(q) at w = 0.
TEST(SeedCorrections, Correction2_LimitsAtZeroRate) {
  const Vec4<double> q = Vec4<double>(0.3, -0.5, 0.7, 0.1).normalized();
  const auto p = model::propagate_quat<double>(q, Vec3<double>::Zero(), 0.01);
  DOUBLES_EQUAL(0.0, (p.q_next - q).norm(), 1e-15);
  DOUBLES_EQUAL(0.0, (p.J_q_q - Mat4<double>::Identity()).norm(), 1e-15);
  DOUBLES_EQUAL(0.0, (p.J_q_w - 0.005 * quat_xi(q)).norm(), 1e-15);
}

// Item 3: position rows of F21 hold dt^2/2 (not dt^2) in the acceleration columns.
TEST(SeedCorrections, Correction3_F21HalfDtSquared) {
  const double dt = 0.02;
  const auto F = model::J_f_x<double>(identity_state(), dt);
  for (int i = 0; i < 3; ++i)
    DOUBLES_EQUAL(0.5 * dt * dt, F(kPos.offset + i, kAccel.offset + i), 1e-15);
}

// Item 4: H13 = diag(R_q(q)(g_vec + a_g)), gravity only on z; one update from P0 at rest
// on z-up must not move s_x, s_y (unobservable), and must move s_z the right way.
TEST(SeedCorrections, Correction4_H13UsesGravityOnZOnly) {
  SV x = identity_state();
  x.segment<3>(kAccel.offset) = Vec3<double>(0.4, -0.2, 0.3);
  const auto H = model::J_haccel_x<double>(x, kStandardGravity_mps2);
  const Vec3<double> expected = rotation_global_to_sensor<double>(x.segment<4>(kQuat.offset)) *
                                Vec3<double>(0.4, -0.2, 0.3 + kStandardGravity_mps2);
  for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(expected(i), H(i, kScaleAccel.offset + i), 1e-12);
  // at rest, identity attitude: the s_x, s_y columns are zero
  const auto H0 = model::J_haccel_x<double>(identity_state(), kStandardGravity_mps2);
  DOUBLES_EQUAL(0.0, H0(0, kScaleAccel.offset), 1e-15);
  DOUBLES_EQUAL(0.0, H0(1, kScaleAccel.offset + 1), 1e-15);
  CHECK(H0(2, kScaleAccel.offset + 2) > 9.0);  // reading grows with s_z: positive sign
}

// Item 5: R has 12 rows: 3 accelerometer, 3 gyroscope, 6 pseudo-measurement.
TEST(SeedCorrections, Correction5_MeasurementStackHasTwelveRows) {
  const SV x = identity_state();
  const int rows =
      static_cast<int>(model::h_accel<double>(x, kStandardGravity_mps2).size() +
                       model::h_rate<double>(x).size() + model::h_zero_velocity<double>(x).size());
  LONGS_EQUAL(12, rows);
  const MeasurementNoise n;
  DOUBLES_EQUAL(0.045, n.accel_xy_mps2, 0);
  DOUBLES_EQUAL(0.07, n.accel_z_mps2, 0);
  DOUBLES_EQUAL(0.055 * kDegToRad, n.rate_radps, 1e-18);
}

// Item 6: an axis pointing up reads +g, for every axis.
TEST(SeedCorrections, Correction6_UpAxisReadsPlusG) {
  SV x = identity_state();
  DOUBLES_EQUAL(kStandardGravity_mps2, model::h_accel<double>(x, kStandardGravity_mps2)(2), 1e-12);
  // turn the sensor so that +x points up: rotate -90 deg about y (sensor x -> global z)
  x.segment<4>(kQuat.offset) = quat_from_rotvec<double>(Vec3<double>(0, -kPi / 2, 0));
  const Vec3<double> h = model::h_accel<double>(x, kStandardGravity_mps2);
  DOUBLES_EQUAL(kStandardGravity_mps2, h(0), 1e-12);
  DOUBLES_EQUAL(0.0, h(2), 1e-12);
}

// Item 7: h1(lambda q, s/lambda^2) = h1(q, s): a free |q| trades with s_a.
TEST(SeedCorrections, Correction7_QuaternionNormTradesWithScale) {
  std::mt19937 rng(7);
  SV x = random_state(rng, 0.0);
  SV y = x;
  const double lambda = 1.2;
  y.segment<4>(kQuat.offset) *= lambda;
  y.segment<3>(kScaleAccel.offset) /= lambda * lambda;
  DOUBLES_EQUAL(0.0,
                (model::h_accel<double>(x, kStandardGravity_mps2) -
                 model::h_accel<double>(y, kStandardGravity_mps2))
                    .norm(),
                1e-12);
}

// Item 8: Q carries the q-w cross term (dt/2) sigma_w^2 Xi(q) and stays PSD of rank 3 on [q, w].
TEST(SeedCorrections, Correction8_ProcessNoiseCrossTerm) {
  std::mt19937 rng(8);
  const SV x = random_state(rng, 1.0);
  const double dt = 0.01;
  ProcessNoise n;
  const auto Q = model::process_noise<double>(x, dt, n);
  const double s2 = n.rate_walk_radps_per_sqrts * n.rate_walk_radps_per_sqrts * dt;
  const Mat43<double> expected = 0.5 * dt * s2 * quat_xi<double>(x.segment<4>(kQuat.offset));
  DOUBLES_EQUAL(0.0, (Q.block<4, 3>(kQuat.offset, kRate.offset) - expected).norm(), 1e-15);
  Eigen::Matrix<double, 7, 7> Qqw;
  Qqw << Q.block<4, 4>(0, 0), Q.block<4, 3>(0, kRate.offset), Q.block<3, 4>(kRate.offset, 0),
      Q.block<3, 3>(kRate.offset, kRate.offset);
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 7, 7>> es(Qqw);
  CHECK(es.eigenvalues().minCoeff() > -1e-15 * es.eigenvalues().maxCoeff());
  int rank = 0;
  for (int i = 0; i < 7; ++i) rank += es.eigenvalues()(i) > 1e-9 * es.eigenvalues().maxCoeff();
  LONGS_EQUAL(3, rank);
  // switched off, the block is zero
  n.quat_rate_cross_term = false;
  const double cross_off =
      model::process_noise<double>(x, dt, n).block<4, 3>(0, kRate.offset).norm();
  DOUBLES_EQUAL(0.0, cross_off, 0.0);
  // Q_a = sigma_a^2 G G^T: seed's block with dt^4/4 on the position diagonal
  DOUBLES_EQUAL(
      n.accel_walk_mps2_per_sqrts * n.accel_walk_mps2_per_sqrts * dt * dt * dt * dt * dt / 4,
      Q(kPos.offset, kPos.offset), 1e-18);
}
