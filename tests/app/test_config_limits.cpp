// Issue 14 items 3: every configuration value checked when read (the range table of
// docs/configuration.md), sizes and nesting bounded, and the calibration file's bounds.
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/app/config.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

/// The result of one --set over the defaults.
Result<AppConfig> with_set(const std::string& kv) { return parse_config("", "f.toml", {kv}); }

/// Checks that --set KEY=VALUE is refused as a usage error naming the key, the value and
/// the accepted range.
void check_refused(const std::string& key, const std::string& value, const std::string& shown,
                   const std::string& range) {
  auto c = with_set(key + "=" + value);
  CHECK_FALSE_TEXT(c.ok(), (key + "=" + value + " was accepted").c_str());
  CHECK_TEXT(c.code == ErrorCode::kUsage, (key + "=" + value + ": not kUsage").c_str());
  const std::string m = c.message();
  CHECK_TEXT(contains(m, "key '" + key + "'"), m.c_str());
  CHECK_TEXT(contains(m, "= " + shown + " is out of range"), m.c_str());
  CHECK_TEXT(contains(m, "expects " + range), m.c_str());
}

}  // namespace

TEST_GROUP(ConfigLimits){};

TEST(ConfigLimits, GravityNanRefused) {
  check_refused("filter.gravity_mps2", "nan", "nan", "[9.7, 9.9]");
  check_refused("filter.gravity_mps2", "inf", "inf", "[9.7, 9.9]");
  CHECK(with_set("filter.gravity_mps2=9.81").ok());
}

TEST(ConfigLimits, ZeroVelocityLeverIsALengthFromZeroToOneMetre) {
  const std::string key = "filter.measurement_noise.zero_velocity_lever_m";
  for (const char* v : {"-0.01", "nan", "inf", "2"}) check_refused(key, v, v, "[0, 1]");
  for (const char* v : {"0", "0.05", "1"}) CHECK_TEXT(with_set(key + "=" + v).ok(), v);
}

TEST(ConfigLimits, EveryNoiseKeyRefusesZeroNegativeNanInfAndHuge) {
  const std::vector<std::string> noise = {
      "filter.process_noise.rate_walk_radps_per_sqrts",
      "filter.process_noise.accel_walk_mps2_per_sqrts",
      "filter.process_noise.bias_accel_walk_mps2_per_sqrts",
      "filter.process_noise.bias_rate_walk_radps_per_sqrts",
      "filter.process_noise.scale_accel_walk_per_sqrts",
      "filter.measurement_noise.accel_xy_mps2",
      "filter.measurement_noise.accel_z_mps2",
      "filter.measurement_noise.rate_radps",
      "filter.measurement_noise.zero_velocity_mps",
      "filter.measurement_noise.zero_rate_radps",
  };
  for (const auto& key : noise) {
    for (const auto& [value, shown] :
         std::vector<std::pair<std::string, std::string>>{{"0", "0"},
                                                          {"-1", "-1"},
                                                          {"nan", "nan"},
                                                          {"inf", "inf"},
                                                          {"-inf", "-inf"},
                                                          {"1e300", "1e+300"}}) {
      auto c = with_set(key + "=" + value);
      CHECK_FALSE_TEXT(c.ok(), (key + "=" + value + " was accepted").c_str());
      CHECK_TEXT(contains(c.message(), "= " + shown + " is out of range: expects (0, "),
                 c.message().c_str());
    }
    // the default itself is inside its range
    CHECK_TEXT(parse_config("", "d.toml").ok(), key.c_str());
  }
  // "0 = off" noise keys accept 0 and still refuse -1 and NaN
  CHECK(with_set("filter.process_noise.vel_walk_mps_per_sqrts=0").ok());
  check_refused("filter.process_noise.vel_walk_mps_per_sqrts", "-1", "-1", "[0, 100]");
  check_refused("filter.process_noise.vel_walk_mps_per_sqrts", "nan", "nan", "[0, 100]");
}

TEST(ConfigLimits, RestThresholdZeroAndNegativeRefused) {
  check_refused("rest_detector.threshold", "0", "0", "(0, 1e12]");
  check_refused("rest_detector.threshold", "-5", "-5", "(0, 1e12]");
  CHECK(with_set("rest_detector.threshold=2e8").ok());  // pyshoe's sweep goes this far
}

TEST(ConfigLimits, InitDurationNegativeRefused) {
  check_refused("init.duration_s", "-1", "-1", "[0, 60]");
  CHECK(with_set("init.duration_s=0").ok());
  CHECK(with_set("init.duration_s=60").ok());
  check_refused("init.duration_s", "60.5", "60.5", "[0, 60]");
}

TEST(ConfigLimits, MaxDtNanRefused) {
  check_refused("filter.safeguards.max_dt_s", "nan", "nan", "(0, 60]");
  check_refused("filter.safeguards.max_dt_s", "0", "0", "(0, 60]");
}

TEST(ConfigLimits, IntegersThatDoNotFitAreRefusedNotWrapped) {
  // 4294967306 = 2^32 + 10 and 4294967298 = 2^32 + 2 wrapped to 10 and 2 as int
  check_refused("rest_detector.window_samples", "4294967306", "4294967306", "[1, 256]");
  check_refused("smoother.capacity_samples", "4294967298", "4294967298", "[2, 120000]");
  check_refused("device.spi_mode", "260", "260", "[0, 3]");  // a uint8_t would wrap to 4
  auto ok = with_set("rest_detector.window_samples=256");
  CHECK(ok.ok());
  LONGS_EQUAL(256, ok.value().rest.window_samples);
}

TEST(ConfigLimits, CapacityBoundedBeforeAllocating) {
  check_refused("smoother.capacity_samples", "10000000", "10000000", "[2, 120000]");
  check_refused("run.smoother_headroom_samples", "10000000", "10000000", "[0, 60000]");
  auto ok = with_set("smoother.capacity_samples=120000");
  CHECK(ok.ok());
  LONGS_EQUAL(120000, ok.value().smoother.capacity_samples);
}

TEST(ConfigLimits, TripleEntriesChecked) {
  auto c = with_set("filter.initial.scale_accel=[1, nan, 1]");
  CHECK_FALSE(c.ok());
  STRCMP_CONTAINS("entry 2 = nan is out of range: expects [0.5, 2]", c.message().c_str());
  auto s = with_set("filter.initial.sigma_bias_accel_mps2=[0.1, 0.1, -0.1]");
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("entry 3 = -0.1", s.message().c_str());
}

TEST(ConfigLimits, DeepDottedKeyRefusedWithoutRecursion) {
  std::string key;
  for (int i = 0; i < 30000; ++i) key += "a.";
  key += "b";
  auto set = with_set(key + "=1");
  CHECK_FALSE(set.ok());
  CHECK(set.code == ErrorCode::kUsage);
  STRCMP_CONTAINS("nests deeper than 4 levels", set.message().c_str());
  CHECK(set.message().size() < 400);  // the key is shown shortened
  auto file = parse_config(key + " = 1\n", "deep.toml");
  CHECK_FALSE(file.ok());
  STRCMP_CONTAINS("deep.toml:1: more than 64 '.' on one line", file.message().c_str());
  // five parts, within the dot budget of a line: refused by the walker's depth bound
  auto five = parse_config("a.b.c.d.e = 1\n", "five.toml");
  CHECK_FALSE(five.ok());
  STRCMP_CONTAINS("five.toml:1: key 'a.b.c.d.' nests deeper than 4 levels", five.message().c_str());
  // dots inside strings and comments do not count
  std::string dots(200, '.');
  auto str =
      parse_config("[sim]\nmotion = \"" + dots.substr(0, 60) + "\" # " + dots + "\n", "s.toml");
  CHECK_TEXT(str.ok(), str.message().c_str());
}

TEST(ConfigLimits, FileSizeAndStringLengthBounded) {
  std::string big = "[filter.initial]\nbias_accel_mps2 = [";
  while (big.size() <= kMaxConfigFileBytes) big += "0.0, ";
  big += "0.0]\n";
  auto c = parse_config(big, "big.toml");
  CHECK_FALSE(c.ok());
  CHECK(c.code == ErrorCode::kUsage);
  STRCMP_CONTAINS("big.toml: configuration is", c.message().c_str());
  STRCMP_CONTAINS("more than the 1048576 accepted", c.message().c_str());
  auto s = parse_config("[log]\npath = \"" + std::string(5000, 'x') + "\"\n", "s.toml");
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS(
      "s.toml:2: key 'log.path' = a string of 5000 bytes is out of range: expects at "
      "most 4096 bytes",
      s.message().c_str());
}

TEST(ConfigLimits, EveryKeyHasARangeAndTheDocsListIt) {
  std::set<std::string> ranged;
  for (const auto& r : config_key_ranges()) {
    CHECK_TEXT(ranged.insert(r.key).second, ("two range entries for " + r.key).c_str());
    CHECK_TEXT(!r.why.empty(), r.key.c_str());
  }
  // every key of the defaults (to_toml writes them all, with a [device] table)
  AppConfig defaults;
  defaults.has_device = true;
  std::istringstream toml(to_toml(defaults));
  std::string line, section;
  int keys = 0;
  while (std::getline(toml, line)) {
    if (line.empty()) continue;
    if (line.front() == '[') {
      section = line.substr(1, line.size() - 2);
      continue;
    }
    const std::string key = section + "." + line.substr(0, line.find(" = "));
    ++keys;
    CHECK_TEXT(ranged.count(key) == 1, ("no range entry for " + key).c_str());
  }
  LONGS_EQUAL(static_cast<long>(config_keys().size()), keys);
  LONGS_EQUAL(static_cast<long>(config_keys().size()), static_cast<long>(ranged.size()));
  // docs/configuration.md's range table: one row per key with the same range text
  std::ifstream in(std::string(JT_SOURCE_DIR) + "/docs/configuration.md");
  CHECK_TEXT(in.good(), "docs/configuration.md not readable");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string docs = ss.str();
  for (const auto& r : config_key_ranges()) {
    const std::size_t at = docs.find("| `" + r.key + "` |");
    CHECK_TEXT(at != std::string::npos,
               ("docs/configuration.md: no range row for " + r.key).c_str());
    const std::string row = docs.substr(at, docs.find('\n', at) - at);
    CHECK_TEXT(contains(row, "| " + r.range + " |"),
               ("docs/configuration.md: row of " + r.key + " does not show " + r.range).c_str());
  }
}

TEST(ConfigLimits, EveryRangeAcceptsTheDefault) {
  // The defaults read back through the checks: to_toml -> parse_config.
  AppConfig defaults;
  defaults.has_device = true;
  auto c = parse_config(to_toml(defaults), "defaults.toml");
  CHECK_TEXT(c.ok(), c.message().c_str());
}

TEST_GROUP(CalibrationLimits){};

namespace {
std::string valid_calibration() {
  CalibrationRecord r;
  r.poses = 7;
  r.residual_rms_mps2 = 4e-4;
  r.gravity_mps2 = 9.81;
  r.sensor_id = "MPU-6050";
  r.date_utc = "2025-03-01T12:00:00Z";
  r.source = "cube.db";
  return calibration_to_toml(r);
}
std::string replace(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}
}  // namespace

TEST(CalibrationLimits, ValidFileReads) {
  auto c = parse_calibration(valid_calibration(), "cal.toml");
  CHECK_TEXT(c.ok(), c.message().c_str());
}

TEST(CalibrationLimits, NonFiniteAndUnphysicalValuesRefused) {
  const std::string good = valid_calibration();
  CHECK(contains(good, "bias_mps2 = [0.0, 0.0, 0.0]"));
  for (const auto& [bad, message] : std::vector<std::pair<std::string, std::string>>{
           {"bias_mps2 = [nan, 0.0, 0.0]", "entry 1 = nan is out of range: expects [-20.0, 20.0]"},
           {"bias_mps2 = [0.0, 1e300, 0.0]", "entry 2 = 1e+300 is out of range"},
           {"bias_mps2 = [0.0, 0.0, 25.0]", "entry 3 = 25.0 is out of range"}}) {
    auto c = parse_calibration(replace(good, "bias_mps2 = [0.0, 0.0, 0.0]", bad), "cal.toml");
    CHECK_FALSE_TEXT(c.ok(), bad.c_str());
    CHECK(c.code == ErrorCode::kBadInput);
    STRCMP_CONTAINS(message.c_str(), c.message().c_str());
  }
  auto scale = parse_calibration(
      replace(good, "scale = [1.0, 1.0, 1.0]", "scale = [1.0, 3.0, 1.0]"), "cal.toml");
  CHECK_FALSE(scale.ok());
  STRCMP_CONTAINS("entry 2 = 3.0 is out of range: expects [0.5, 2.0]", scale.message().c_str());
  auto huge = parse_calibration(good + "# " + std::string(70 * 1024, 'x') + "\n", "big.toml");
  CHECK_FALSE(huge.ok());
  STRCMP_CONTAINS("larger than 65536 bytes", huge.message().c_str());
  auto id = parse_calibration(
      replace(good, "sensor_id = \"MPU-6050\"", "sensor_id = \"" + std::string(300, 'x') + "\""),
      "cal.toml");
  CHECK_FALSE(id.ok());
  STRCMP_CONTAINS("is a string of 300 bytes", id.message().c_str());
}
