// The seed's printed Jacobians (ModelVariant::kOriginalDerivation) against central finite
// differences: they must differ exactly where docs/filter.md#corrections-to-the-seed says (items 1,
// 3, 4) and nowhere else, while the corrected ones still match. Then the float Ekf in that variant
// against the double reference, and the seed's item-4 symptom on one update from P0.

#include <cmath>
#include <functional>
#include <random>
#include <string>

#include "jumptrack/core/ekf.hpp"
#include "jumptrack/analysis/ekf_reference.hpp"
#include "jumptrack/core/model.hpp"
#include "jumptrack/core/constants.hpp"

#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

using namespace jt;
using namespace jt::state;
using SV = model::StateVec<double>;

namespace {

constexpr ModelVariant kPrinted = ModelVariant::kOriginalDerivation;

Eigen::MatrixXd numeric_jacobian(const std::function<Eigen::VectorXd(const SV&)>& f, const SV& x) {
  const Eigen::VectorXd f0 = f(x);
  Eigen::MatrixXd J(f0.size(), kSize);
  for (int j = 0; j < kSize; ++j) {
    SV xp = x, xm = x;
    const double h = 1e-6 * std::max(1.0, std::abs(x(j)));
    xp(j) += h;
    xm(j) -= h;
    J.col(j) = (f(xp) - f(xm)) / (2.0 * h);
  }
  return J;
}

SV random_state(std::mt19937& rng, double rate_norm) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  SV x;
  for (int i = 0; i < kSize; ++i) x(i) = u(rng);
  x.segment<4>(kQuat.offset).normalize();
  const Vec3<double> w(u(rng), u(rng), u(rng));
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

bool in_block(int i, int j, Block rows, Block cols) {
  return i >= rows.offset && i < rows.end() && j >= cols.offset && j < cols.end();
}

// Entries where |J - J_fd| > tol must be exactly those `expected_wrong` names; the others match.
void check_error_pattern(const Eigen::MatrixXd& J, const Eigen::MatrixXd& J_fd, double tol,
                         const std::function<bool(int, int)>& expected_wrong, const char* what) {
  int wrong_as_expected = 0, expected = 0;
  for (int i = 0; i < J.rows(); ++i) {
    for (int j = 0; j < J.cols(); ++j) {
      const double err = std::abs(J(i, j) - J_fd(i, j));
      const bool should_differ = expected_wrong(i, j);
      expected += should_differ;
      if (should_differ && err > tol) ++wrong_as_expected;
      if (!should_differ && err > tol) {
        FAIL((std::string(what) + ": entry (" + std::to_string(i) + ", " + std::to_string(j) +
              ") differs from finite differences by " + std::to_string(err) +
              " but docs/filter.md#corrections-to-the-seed lists no error there")
                 .c_str());
      }
    }
  }
  // Structural zeros of the printed form may coincide with the truth at a given state; at random
  // states with rates and accelerations, every entry of the listed blocks is off.
  const std::string msg = std::string(what) + ": " + std::to_string(wrong_as_expected) + " of " +
                          std::to_string(expected) + " listed entries differ";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(wrong_as_expected == expected, msg.c_str());
}

}  // namespace

TEST_GROUP(OriginalDerivation){};

// Items 1 and 3: the printed F differs from finite differences in F12 (q rows, w columns) and in
// the position-acceleration block of F21, nowhere else; the corrected F matches everywhere.
TEST(OriginalDerivation, PrintedTransitionJacobianWrongOnlyInF12AndF21) {
  std::mt19937 rng(21);
  for (int trial = 0; trial < 5; ++trial) {
    const SV x = random_state(rng, 2.0 + 4.0 * trial);
    const double dt = 0.01;
    const Eigen::MatrixXd J_fd = numeric_jacobian(
        [dt](const SV& s) { return Eigen::VectorXd(model::transition<double>(s, dt)); }, x);
    const Eigen::MatrixXd J_printed = model::J_f_x<double>(x, dt, kPrinted);
    const Eigen::MatrixXd J_ours = model::J_f_x<double>(x, dt);
    DOUBLES_EQUAL(0.0, (J_ours - J_fd).cwiseAbs().maxCoeff(), 1e-8);
    check_error_pattern(
        J_printed, J_fd, 1e-8,
        [](int i, int j) {
          return in_block(i, j, kQuat, kRate) ||
                 (in_block(i, j, kPos, kAccel) && i - kPos.offset == j - kAccel.offset);
        },
        "F printed");
    // Item 3: dt^2 instead of dt^2/2, a factor 2 exactly against the corrected F (which matches
    // the finite differences above); against those within their rounding: a step of 1e-6 in
    // a_g moves p by 5e-11, resolved against |p| ~ 1 to a few 1e-6 relative.
    for (int k = 0; k < 3; ++k) {
      const int i = kPos.offset + k, j = kAccel.offset + k;
      DOUBLES_EQUAL(2.0, J_printed(i, j) / J_ours(i, j), 1e-15);
      DOUBLES_EQUAL(2.0, J_printed(i, j) / J_fd(i, j), 1e-5);
    }
  }
}

// Item 1: relative error of the printed F12 ~ 0.29 |w| dt (|w| dt / (2 sqrt 3) to first order).
TEST(OriginalDerivation, PrintedF12RelativeErrorGrowsWithRateTimesDt) {
  std::mt19937 rng(22);
  for (double w : {1.0, 20.0}) {
    const SV x = random_state(rng, w);
    const double dt = 0.01;
    const Eigen::MatrixXd J_fd = numeric_jacobian(
        [dt](const SV& s) { return Eigen::VectorXd(model::transition<double>(s, dt)); }, x);
    const Eigen::MatrixXd fd_f12 = J_fd.block(kQuat.offset, kRate.offset, 4, 3);
    const Eigen::MatrixXd printed =
        model::J_f_x<double>(x, dt, kPrinted).block(kQuat.offset, kRate.offset, 4, 3);
    const double per_wdt = (printed - fd_f12).norm() / fd_f12.norm() / (w * dt);
    const std::string msg =
        "|w| = " + std::to_string(w) +
        " rad/s: printed F12 relative error / (|w| dt) = " + std::to_string(per_wdt);
    UT_PRINT(msg.c_str());
    CHECK_TEXT(per_wdt > 0.27 && per_wdt < 0.31, msg.c_str());
  }
  // the printed form keeps our w -> 0 limit (item 2 is not part of the comparison): (dt/2) Xi(q)
  const Vec4<double> q = Vec4<double>(0.3, -0.5, 0.7, 0.1).normalized();
  const auto p = model::propagate_quat<double>(q, Vec3<double>::Zero(), 0.01, kPrinted);
  DOUBLES_EQUAL(0.0, (p.J_q_w - 0.005 * quat_xi(q)).norm(), 1e-15);
  CHECK(
      model::propagate_quat<double>(q, Vec3<double>(1e-9, 0, 0), 0.01, kPrinted).J_q_w.allFinite());
}

// Item 4: the printed H11 and H13 use (alpha, beta, gamma) with gravity on every axis; they
// differ in the q and s_a columns only (a_g and b_a columns are right), and equal the exact
// derivatives of the printed expression s o R_q(q) (a_g - g (1, 1, 1)) (our +g sign, item 6).
TEST(OriginalDerivation, PrintedAccelerometerJacobianWrongOnlyInH11AndH13) {
  std::mt19937 rng(23);
  for (int trial = 0; trial < 5; ++trial) {
    const SV x = random_state(rng, 1.0);
    const Eigen::MatrixXd J_fd = numeric_jacobian(
        [](const SV& s) {
          return Eigen::VectorXd(model::h_accel<double>(s, kStandardGravity_mps2));
        },
        x);
    DOUBLES_EQUAL(
        0.0, (model::J_haccel_x<double>(x, kStandardGravity_mps2) - J_fd).cwiseAbs().maxCoeff(),
        1e-7);
    const Eigen::MatrixXd J_printed = model::J_haccel_x<double>(x, kStandardGravity_mps2, kPrinted);
    check_error_pattern(
        J_printed, J_fd, 1e-7,
        [](int i, int j) {
          return j < kQuat.end() || (j >= kScaleAccel.offset && j - kScaleAccel.offset == i);
        },
        "H1 printed");
    // independent expectation: finite differences of the printed (alpha, beta, gamma) expression
    const Vec3<double> a = x.segment<3>(kAccel.offset);
    const Vec3<double> s = x.segment<3>(kScaleAccel.offset);
    const Vec3<double> u_printed = a - kStandardGravity_mps2 * Vec3<double>::Ones();
    const Eigen::MatrixXd J_expr = numeric_jacobian(
        [&](const SV& y) {
          return Eigen::VectorXd(s.cwiseProduct(
              rotation_global_to_sensor<double>(y.segment<4>(kQuat.offset)) * u_printed));
        },
        x);
    DOUBLES_EQUAL(0.0, (J_printed.leftCols<4>() - J_expr.leftCols<4>()).cwiseAbs().maxCoeff(),
                  1e-7);
    const Vec3<double> diag_h13 =
        rotation_global_to_sensor<double>(x.segment<4>(kQuat.offset)) * u_printed;
    for (int i = 0; i < 3; ++i)
      DOUBLES_EQUAL(diag_h13(i), J_printed(i, kScaleAccel.offset + i), 1e-12);
  }
  // at rest, +z up: the truth is dh/ds = (0, 0, +g); the printed form has -g on every axis, so
  // it moves the unobservable s_x, s_y and moves s_z with the wrong sign
  const Eigen::MatrixXd H =
      model::J_haccel_x<double>(identity_state(), kStandardGravity_mps2, kPrinted);
  for (int i = 0; i < 3; ++i)
    DOUBLES_EQUAL(-kStandardGravity_mps2, H(i, kScaleAccel.offset + i), 1e-12);
}

// Item 4 in the float filter: one update from the seed's P0 at rest, +z up, with a true
// s_z = 1.02 and b_a = (0.3, -0.2, 0): the corrected filter raises s_z and leaves s_x, s_y alone;
// the printed one moves s_x, s_y and lowers s_z.
TEST(OriginalDerivation, OneUpdateFromP0MovesScalesAsTheCorrectionsSay) {
  const Vec3<float> reading(0.3f, -0.2f, static_cast<float>(1.02 * kStandardGravity_mps2));
  FilterParams p;
  Ekf ours(p);
  p.variant = kPrinted;
  Ekf printed(p);
  ours.fuse_imu(reading, Vec3<float>::Zero());
  printed.fuse_imu(reading, Vec3<float>::Zero());
  const Vec3<float> ds_ours = ours.x().segment<3>(kScaleAccel.offset) - Vec3<float>::Ones();
  const Vec3<float> ds_printed = printed.x().segment<3>(kScaleAccel.offset) - Vec3<float>::Ones();
  const std::string msg = "s_a - 1 after one update: corrected (" + std::to_string(ds_ours(0)) +
                          ", " + std::to_string(ds_ours(1)) + ", " + std::to_string(ds_ours(2)) +
                          "), printed (" + std::to_string(ds_printed(0)) + ", " +
                          std::to_string(ds_printed(1)) + ", " + std::to_string(ds_printed(2)) +
                          ")";
  UT_PRINT(msg.c_str());
  DOUBLES_EQUAL(0.0, ds_ours(0), 0.0);
  DOUBLES_EQUAL(0.0, ds_ours(1), 0.0);
  CHECK_TEXT(ds_ours(2) > 0.0f, msg.c_str());
  CHECK_TEXT(std::abs(ds_printed(0)) > 1e-4f && std::abs(ds_printed(1)) > 1e-4f, msg.c_str());
  CHECK_TEXT(ds_printed(2) < 0.0f, msg.c_str());
}

// The float filter implements the variant as the dense reference does (predict and update).
TEST(OriginalDerivation, FloatFilterMatchesReferenceInPrintedVariant) {
  std::mt19937 rng(24);
  std::normal_distribution<double> nd;
  Eigen::MatrixXd A(kSize, kSize);
  for (int i = 0; i < kSize; ++i)
    for (int j = 0; j < kSize; ++j) A(i, j) = 0.1 * nd(rng);
  const Eigen::MatrixXd P = A * A.transpose() + 0.01 * Eigen::MatrixXd::Identity(kSize, kSize);
  Eigen::VectorXd x(kSize);
  for (int i = 0; i < kSize; ++i) x(i) = nd(rng);
  x.segment<4>(0).normalize();
  x.segment<3>(kRate.offset) *= 5.0;
  for (int i = 0; i < 3; ++i) x(kScaleAccel.offset + i) = 1.0 + 0.02 * nd(rng);
  FilterParams params;
  params.variant = kPrinted;
  Ekf ekf(params);
  EkfReference ref(params);
  EkfReference ref_corrected;  // control: the variant must change the result
  ekf.set_state(x.cast<float>(), P.cast<float>());
  ref.set_state(x, P);
  ref_corrected.set_state(x, P);
  ekf.predict(0.01f);
  ref.predict(0.01);
  ref_corrected.predict(0.01);
  const double float_error = (ekf.P().cast<double>() - ref.P()).cwiseAbs().maxCoeff();
  DOUBLES_EQUAL(0.0, float_error, 1e-5 * ref.P().cwiseAbs().maxCoeff());
  // control: the variant changes P by far more than float and double differ
  const double variant_change = (ref_corrected.P() - ref.P()).cwiseAbs().maxCoeff();
  UT_PRINT(("predict: printed vs corrected max |dP| " + std::to_string(variant_change) +
            ", float vs double " + std::to_string(float_error))
               .c_str());
  CHECK(variant_change > 10.0 * float_error);
  // from the predicted state, one accelerometer + gyroscope update
  ekf.set_state(ref.x().cast<float>(), ref.P().cast<float>());
  ref_corrected.set_state(ref.x(), ref.P());
  const Eigen::VectorXd x_pred = ref.x();
  ekf.fuse_imu(Vec3<float>(0.3f, -0.2f, 9.9f), Vec3<float>(0.1f, 0.2f, -0.3f));
  ref.fuse_imu(Vec3<double>(0.3, -0.2, 9.9), Vec3<double>(0.1, 0.2, -0.3));
  ref_corrected.fuse_imu(Vec3<double>(0.3, -0.2, 9.9), Vec3<double>(0.1, 0.2, -0.3));
  const Eigen::VectorXd dx_f = ekf.x().cast<double>() - x_pred;
  const Eigen::VectorXd dx_d = ref.x() - x_pred;
  CHECK(dx_d.norm() > 1e-3);
  DOUBLES_EQUAL(0.0, (dx_f - dx_d).norm() / dx_d.norm(), 1e-3);
  CHECK((ref_corrected.x() - ref.x()).norm() > 1e-2 * dx_d.norm());
  DOUBLES_EQUAL(0.0, (ekf.P().cast<double>() - ref.P()).cwiseAbs().maxCoeff(),
                1e-4 * ref.P().cwiseAbs().maxCoeff());
}

TEST(OriginalDerivation, NoHeapAllocationInPrintedVariant) {
  FilterParams params;
  params.variant = kPrinted;
  Ekf ekf(params);
  for (int k = 0; k < 10; ++k) ekf.step(1e-3f, Vec3<float>(0, 0, 9.8f), Vec3<float>(0, 0, 0), true);
  GlobalMemoryAccountant accountant;
  accountant.start();
  Eigen::internal::set_is_malloc_allowed(false);
  for (int k = 0; k < 1000; ++k)
    ekf.step(1e-3f, Vec3<float>(0.2f, 0.1f, 9.8f), Vec3<float>(0.3f, -0.2f, 0.1f), k % 2 == 0);
  Eigen::internal::set_is_malloc_allowed(true);
  accountant.stop();
  STRCMP_CONTAINS("has not noticed any allocations", accountant.report().asCharString());
  CHECK(ekf.x().allFinite());
}
