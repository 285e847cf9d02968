// calibration.toml: round trip of every key, and the errors of bad files (key, expected, found).
#include <string>

#include "jumptrack/app/calibration_file.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

CalibrationRecord sample_record() {
  CalibrationRecord r;
  for (int i = 0; i < 3; ++i) {
    r.errors.bias_accel_mps2[i] = 0.1 * (i + 1) - 0.25;
    r.errors.scale_accel[i] = 1.0 + 0.01 * (i - 1);
    r.errors.misalignment_accel_rad[i] = 1e-3 * (i + 1);
    r.errors.bias_rate_radps[i] = -0.01 * i;
    r.sigma.bias_accel_mps2[i] = 1e-3 * (i + 1);
    r.sigma.scale_accel[i] = 1e-4;
    r.sigma.misalignment_accel_rad[i] = 2e-4;
    r.sigma.bias_rate_radps[i] = 7e-6;
  }
  r.not_estimated = {"scale_rate_x", "scale_rate_y", "scale_rate_z"};
  r.poses = 7;
  r.residual_rms_mps2 = 4.4e-4;
  r.gravity_mps2 = 9.81744;
  r.sensor_id = "MPU-6050 \"lab\"";
  r.date_utc = "2025-03-01T12:00:00Z";
  r.has_temperature = true;
  r.temperature_c = 31.5;
  r.source = "cube.db";
  return r;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

// The sample file with one line replaced (or appended when `from` is empty).
std::string edited(const std::string& from, const std::string& to) {
  std::string t = calibration_to_toml(sample_record());
  if (from.empty()) return t + to;
  const auto at = t.find(from);
  CHECK_TEXT(at != std::string::npos, from.c_str());
  return t.replace(at, from.size(), to);
}

}  // namespace

TEST_GROUP(CalibrationFile){};

TEST(CalibrationFile, RoundTripKeepsEveryValue) {
  const CalibrationRecord a = sample_record();
  auto b = parse_calibration(calibration_to_toml(a), "cal.toml");
  CHECK_TEXT(b.ok(), b.message().c_str());
  const CalibrationRecord& r = b.value();
  for (int i = 0; i < 3; ++i) {
    DOUBLES_EQUAL(a.errors.bias_accel_mps2[i], r.errors.bias_accel_mps2[i], 1e-12);
    DOUBLES_EQUAL(a.errors.scale_accel[i], r.errors.scale_accel[i], 1e-12);
    DOUBLES_EQUAL(a.errors.misalignment_accel_rad[i], r.errors.misalignment_accel_rad[i], 1e-12);
    DOUBLES_EQUAL(a.errors.bias_rate_radps[i], r.errors.bias_rate_radps[i], 1e-12);
    DOUBLES_EQUAL(a.errors.scale_rate[i], r.errors.scale_rate[i], 0.0);
    DOUBLES_EQUAL(a.sigma.bias_accel_mps2[i], r.sigma.bias_accel_mps2[i], 1e-15);
    DOUBLES_EQUAL(a.sigma.scale_accel[i], r.sigma.scale_accel[i], 1e-15);
    DOUBLES_EQUAL(a.sigma.misalignment_accel_rad[i], r.sigma.misalignment_accel_rad[i], 1e-15);
    DOUBLES_EQUAL(a.sigma.bias_rate_radps[i], r.sigma.bias_rate_radps[i], 1e-15);
  }
  LONGS_EQUAL(7, r.poses);
  DOUBLES_EQUAL(4.4e-4, r.residual_rms_mps2, 1e-15);
  DOUBLES_EQUAL(9.81744, r.gravity_mps2, 1e-12);
  STRCMP_EQUAL(a.sensor_id.c_str(), r.sensor_id.c_str());
  STRCMP_EQUAL("2025-03-01T12:00:00Z", r.date_utc.c_str());
  STRCMP_EQUAL("cube.db", r.source.c_str());
  CHECK(r.has_temperature);
  DOUBLES_EQUAL(31.5, r.temperature_c, 1e-12);
  LONGS_EQUAL(3, static_cast<long>(r.not_estimated.size()));
  CHECK(!r.estimated("scale_rate_y"));
  CHECK(r.estimated("bias_accel_x_mps2"));
}

TEST(CalibrationFile, TemperatureIsOptional) {
  CalibrationRecord a = sample_record();
  a.has_temperature = false;
  auto b = parse_calibration(calibration_to_toml(a), "cal.toml");
  CHECK_TEXT(b.ok(), b.message().c_str());
  CHECK(!b.value().has_temperature);
}

TEST(CalibrationFile, UnknownKeyNamesFileLineAndKnownKeys) {
  auto r = parse_calibration(edited("[gyro]\n", "[gyro]\nbias_dps = [0, 0, 0]\n"), "cal.toml");
  CHECK(!r.ok());
  CHECK_TEXT(contains(r.message(), "cal.toml:") &&
                 contains(r.message(), "unknown key 'gyro.bias_dps'") &&
                 contains(r.message(), "bias_radps"),
             r.message().c_str());
  auto s = parse_calibration(edited("", "[extra]\nx = 1\n"), "cal.toml");
  CHECK(!s.ok());
  CHECK_TEXT(contains(s.message(), "unknown key 'extra'") &&
                 contains(s.message(), "[calibration], [accel], [gyro]"),
             s.message().c_str());
}

TEST(CalibrationFile, BadValuesSayExpectedAndFound) {
  auto r = parse_calibration(edited("poses = 7", "poses = \"seven\""), "cal.toml");
  CHECK(!r.ok());
  CHECK_TEXT(contains(r.message(), "key 'calibration.poses' expects an integer, found a string"),
             r.message().c_str());
  auto s = parse_calibration(edited("scale = [1.0, 1.0, 1.0]", "scale = [1.0, 1.0]"), "cal.toml");
  CHECK(!s.ok());
  CHECK_TEXT(
      contains(s.message(), "key 'gyro.scale' expects an array of 3 numbers, found an array of 2"),
      s.message().c_str());
  auto t = parse_calibration(edited("scale = [0.99", "scale = [-0.99"), "cal.toml");
  CHECK(!t.ok());
  CHECK_TEXT(contains(t.message(),
                      "key 'accel.scale' entry 1 = -0.99 is out of range: expects [0.5, 2.0]"),
             t.message().c_str());
  auto u = parse_calibration(edited("2025-03-01T12:00:00Z", "yesterday"), "cal.toml");
  CHECK(!u.ok());
  CHECK_TEXT(contains(u.message(), "ISO 8601"), u.message().c_str());
  auto v = parse_calibration(edited("sigma_bias_radps = [7e-06", "sigma_bias_radps = [-7e-06"),
                             "cal.toml");
  CHECK(!v.ok());
  CHECK_TEXT(contains(v.message(), "entry 1 = -7e-06 is out of range: expects [0.0, 10.0]"),
             v.message().c_str());
  auto w = parse_calibration(edited("\"scale_rate_x\"", "\"scale_rate_q\""), "cal.toml");
  CHECK(!w.ok());
  CHECK_TEXT(contains(w.message(), "unknown parameter name \"scale_rate_q\""), w.message().c_str());
}

TEST(CalibrationFile, MissingKeyAndBrokenTomlAreErrors) {
  auto r = parse_calibration(edited("residual_rms_mps2 = 0.00044\n", ""), "cal.toml");
  CHECK(!r.ok());
  CHECK_TEXT(contains(r.message(), "missing key 'calibration.residual_rms_mps2'"),
             r.message().c_str());
  auto s = parse_calibration("[accel\nbias = ", "cal.toml");
  CHECK(!s.ok());
  CHECK_TEXT(contains(s.message(), "cal.toml:1: not valid TOML"), s.message().c_str());
  auto t = load_calibration("/nonexistent/cal.toml");
  CHECK(!t.ok());
  CHECK_TEXT(contains(t.message(), "no such file"), t.message().c_str());
}
