// eval: zero error when the estimate is the truth, exactly a known offset otherwise.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/params.hpp"
#include "jumptrack/core/state.hpp"
#include "jumptrack/core/constants.hpp"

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
    const Vec4<double> q =
        quat_multiply(tilt, Vec4<double>(s.quat[0], s.quat[1], s.quat[2], s.quat[3]));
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
    const Vec4<double> q =
        quat_multiply(yaw, Vec4<double>(s.quat[0], s.quat[1], s.quat[2], s.quat[3]));
    for (int i = 0; i < 4; ++i) e.state[kQuat.offset + i] = q(i);
    const Vec3<double> p =
        R * Vec3<double>(s.pos_global_m[0], s.pos_global_m[1], s.pos_global_m[2]);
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
  STRCMP_CONTAINS("no ground truth", r.message().c_str());
  auto e = evaluate(make_truth(10), {}, std::nullopt, Alignment::kFirst);
  CHECK_FALSE(e.ok());
  STRCMP_CONTAINS("jumptrack filter", e.message().c_str());
}

TEST(Eval, NaNTruthFieldsAreNotMeasured) {
  // An imported recording: position only (PyShoe), orientation and velocity NaN.
  auto truth = make_truth(400);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (auto& s : truth) {
    for (double& q : s.quat) q = nan;
    for (double& v : s.vel_global_mps) v = nan;
  }
  std::vector<rec::EstimateRow> est;
  for (const auto& s : make_truth(400)) {
    rec::EstimateRow e = estimate_of(s);
    e.state[kPos.offset + 2] += 0.02;  // 2 cm up, everywhere
    est.push_back(e);
  }
  // a position-only truth: the position offset is aligned at the first sample, heading is not
  truth[0].pos_global_m[0] = nan;  // and a NaN gap: alignment moves to the next finite sample
  auto r = evaluate(truth, est, std::nullopt, Alignment::kFirst);
  CHECK(r.ok());
  LONGS_EQUAL(400, r.value().matched);
  LONGS_EQUAL(0, r.value().orientation_samples);
  LONGS_EQUAL(399, r.value().position_samples);
  LONGS_EQUAL(0, r.value().velocity_samples);
  CHECK_FALSE(r.value().heading_aligned);
  CHECK(std::isnan(r.value().orientation_rms_deg));
  CHECK(std::isnan(r.value().velocity_max_mps));
  DOUBLES_EQUAL(0.0, r.value().position_max_m, 1e-12);
  const std::string json = eval_to_json(r.value());
  STRCMP_CONTAINS("\"orientation_rms_deg\": null", json.c_str());
  STRCMP_CONTAINS("\"velocity_rms_mps\": null", json.c_str());
  STRCMP_CONTAINS("\"position_samples\": 399", json.c_str());
  const std::string table = eval_to_table(r.value());
  STRCMP_CONTAINS("orientation error (deg)            n/a         n/a", table.c_str());
  // --align none: the 2 cm offset is measured where the truth has a position
  auto n = evaluate(truth, est, std::nullopt, Alignment::kNone);
  DOUBLES_EQUAL(0.02, n.value().position_rms_m, 1e-12);
}

TEST(Eval, RestAgreementCountsEachSample) {
  // truth rests at samples 0-99, 200-299 (make_truth); the estimate flags 50-249 as rest
  const auto truth = make_truth(300);
  std::vector<rec::EstimateRow> est;
  for (int k = 0; k < 300; ++k) {
    rec::EstimateRow e = estimate_of(truth[static_cast<size_t>(k)]);
    e.zero_velocity = k >= 50 && k < 250;
    est.push_back(e);
  }
  auto r = evaluate(truth, est, std::nullopt, Alignment::kFirst);
  const RestAgreement& a = r.value().rest_agreement;
  LONGS_EQUAL(300, a.samples);
  LONGS_EQUAL(100, a.true_positive);   // 50-99, 200-249
  LONGS_EQUAL(100, a.false_positive);  // 100-199
  LONGS_EQUAL(100, a.false_negative);  // 0-49, 250-299
  LONGS_EQUAL(0, a.true_negative);
  DOUBLES_EQUAL(0.5, a.precision, 1e-15);
  DOUBLES_EQUAL(0.5, a.recall, 1e-15);
  DOUBLES_EQUAL(0.5, a.f1, 1e-15);
  DOUBLES_EQUAL(1.0 / 3.0, a.agreement, 1e-15);
  // Where truth.at_rest means nothing there is no agreement, no rests and no movements.
  auto none = evaluate(truth, est, std::nullopt, EvalOptions{Alignment::kFirst, false});
  LONGS_EQUAL(0, none.value().rest_agreement.samples);
  CHECK(none.value().rests.empty());
  CHECK(none.value().movements.empty());
  STRCMP_CONTAINS("\"rest_agreement\": null", eval_to_json(none.value()).c_str());
}

TEST(Eval, TruthFieldsMetaDecidesWhetherAtRestMeansSomething) {
  CHECK(truth_fields_include_at_rest(std::nullopt));  // the simulator writes no truth_fields
  CHECK(truth_fields_include_at_rest(std::string("pos, at_rest")));
  CHECK(truth_fields_include_at_rest(std::string("quat, pos, at_rest")));
  CHECK_FALSE(truth_fields_include_at_rest(std::string("pos")));
  CHECK_FALSE(truth_fields_include_at_rest(std::string("none (no truth rows)")));
}
