// eval: zero error when the estimate is the truth, exactly a known offset otherwise.
#include <cmath>
#include <vector>

#include "jumptrack/app/eval.hpp"
#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/params.hpp"
#include "jumptrack/core/state.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;
using namespace jt::state;

namespace {

std::vector<TruthSample> make_truth(int n) {
  std::vector<TruthSample> t(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) {
    TruthSample& s = t[static_cast<size_t>(k)];
    s.time_ns = static_cast<std::int64_t>(k) * 1000000;
    const double a = 0.001 * k;
    const Vec4<double> q = quat_from_euler_zyx<double>(a, 0.5 * a, -0.3 * a);
    for (int i = 0; i < 4; ++i) s.quat[i] = q(i);
    s.pos_global_m[0] = std::sin(a);
    s.pos_global_m[1] = a;
    s.vel_global_mps[0] = std::cos(a);
    s.at_rest = (k / 100) % 2 == 0;
  }
  return t;
}

rec::EstimateRow estimate_of(const TruthSample& s) {
  rec::EstimateRow e;
  e.time_ns = s.time_ns;
  for (int i = 0; i < 4; ++i) e.state[kQuat.offset + i] = s.quat[i];
  for (int i = 0; i < 3; ++i) {
    e.state[kPos.offset + i] = s.pos_global_m[i];
    e.state[kVel.offset + i] = s.vel_global_mps[i];
    e.state[kScaleAccel.offset + i] = 1.0;
  }
  return e;
}

}  // namespace

TEST_GROUP(Eval){};

TEST(Eval, EstimateEqualToTruthGivesZero) {
  const auto truth = make_truth(1000);
  std::vector<rec::EstimateRow> est;
  for (const auto& s : truth) est.push_back(estimate_of(s));
  SensorErrors errors;
  auto r = evaluate(truth, est, errors, Alignment::kFirst);
  CHECK(r.ok());
  LONGS_EQUAL(1000, r.value().matched);
  DOUBLES_EQUAL(0.0, r.value().orientation_max_deg, 1e-5);
  DOUBLES_EQUAL(0.0, r.value().position_max_m, 1e-12);
  DOUBLES_EQUAL(0.0, r.value().velocity_max_mps, 1e-12);
  LONGS_EQUAL(5, r.value().rests.size());
  LONGS_EQUAL(4, r.value().movements.size());  // between the 5 rests
  for (const auto& m : r.value().movements) DOUBLES_EQUAL(0.0, m.error_m, 1e-12);
  for (const auto& s : r.value().sensor_errors) DOUBLES_EQUAL(0.0, s.error, 0.0);
}

TEST(Eval, KnownOffsetsReportedExactly) {
  const auto truth = make_truth(1000);
  std::vector<rec::EstimateRow> est;
  // 2 degrees about global x, 5 cm up, 0.1 m/s east, and a bias error of 0.02 m/s^2
  const Vec4<double> tilt = quat_from_rotvec<double>(Vec3<double>(2.0 * kDegToRad, 0, 0));
  for (const auto& s : truth) {
    rec::EstimateRow e = estimate_of(s);
    const Vec4<double> q = quat_multiply(tilt, Vec4<double>(s.quat[0], s.quat[1], s.quat[2], s.quat[3]));
    for (int i = 0; i < 4; ++i) e.state[kQuat.offset + i] = q(i);
    e.state[kPos.offset + 2] += 0.05;
    e.state[kVel.offset] += 0.1;
    e.state[kBiasAccel.offset] = 0.02;
    est.push_back(e);
  }
  auto r = evaluate(truth, est, SensorErrors(), Alignment::kNone);
  CHECK(r.ok());
  DOUBLES_EQUAL(2.0, r.value().orientation_rms_deg, 1e-6);
  DOUBLES_EQUAL(2.0, r.value().inclination_max_deg, 1e-6);  // a pure tilt is all inclination
  DOUBLES_EQUAL(0.05, r.value().position_rms_m, 1e-12);
  DOUBLES_EQUAL(0.05, r.value().position_final_m, 1e-12);
  DOUBLES_EQUAL(0.1, r.value().velocity_max_mps, 1e-12);
  for (const auto& rest : r.value().rests) DOUBLES_EQUAL(0.05, rest.position_error_m, 1e-12);
  // a constant height offset does not change a height above the preceding rest
  for (const auto& m : r.value().movements) DOUBLES_EQUAL(0.0, m.error_m, 1e-12);
  DOUBLES_EQUAL(0.02, r.value().sensor_errors[0].error, 1e-15);
  // with alignment at the first sample the constant position offset disappears
  auto a = evaluate(truth, est, SensorErrors(), Alignment::kFirst);
  DOUBLES_EQUAL(0.0, a.value().position_max_m, 1e-9);
}

TEST(Eval, HeadingOffsetRemovedByAlignment) {
  const auto truth = make_truth(500);
  std::vector<rec::EstimateRow> est;
  const Vec4<double> yaw = quat_from_rotvec<double>(Vec3<double>(0, 0, 0.7));
  const Mat3<double> R = rotation_sensor_to_global(yaw);
  for (const auto& s : truth) {
    rec::EstimateRow e = estimate_of(s);
    const Vec4<double> q = quat_multiply(yaw, Vec4<double>(s.quat[0], s.quat[1], s.quat[2], s.quat[3]));
    for (int i = 0; i < 4; ++i) e.state[kQuat.offset + i] = q(i);
    const Vec3<double> p = R * Vec3<double>(s.pos_global_m[0], s.pos_global_m[1], s.pos_global_m[2]);
    for (int i = 0; i < 3; ++i) e.state[kPos.offset + i] = p(i) + 3.0;
    est.push_back(e);
  }
  auto r = evaluate(truth, est, std::nullopt, Alignment::kFirst);
  CHECK(r.ok());
  DOUBLES_EQUAL(0.0, r.value().orientation_max_deg, 1e-5);
  DOUBLES_EQUAL(0.0, r.value().position_max_m, 1e-9);
  CHECK(r.value().sensor_errors.empty());
}

TEST(Eval, ClearErrorsWithoutTruthOrEstimates) {
  auto r = evaluate({}, {rec::EstimateRow()}, std::nullopt, Alignment::kFirst);
  CHECK_FALSE(r.ok());
  STRCMP_CONTAINS("no ground truth", r.error().c_str());
  auto e = evaluate(make_truth(10), {}, std::nullopt, Alignment::kFirst);
  CHECK_FALSE(e.ok());
  STRCMP_CONTAINS("jumptrack filter", e.error().c_str());
}
