// Configuration: defaults, overrides, round trip, and the clear errors of bad input.
#include <string>

#include "jumptrack/app/config.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

TEST_GROUP(Config){};

TEST(Config, EmptyFileGivesDefaults) {
  auto c = parse_config("", "empty.toml");
  CHECK(c.ok());
  DOUBLES_EQUAL(FilterParams().process.rate_walk_radps_per_sqrts,
                c.value().filter.process.rate_walk_radps_per_sqrts, 0.0);
  DOUBLES_EQUAL(0.6, c.value().filter.initial.sigma0[state::kBiasAccel.offset], 0.0);
}

TEST(Config, KeysOverrideDefaults) {
  auto c = parse_config(
      "[filter.measurement_noise]\nfuse_zero_rate = false\nzero_velocity_mps = 0.001\n"
      "[filter.initial]\nbias_accel_mps2 = [0.1, -0.2, 0.3]\nsigma_quat = 0.01\n"
      "[rest_detector]\nwindow_samples = 10\n[sim]\nseed = 42\nmotion = \"jump\"\n",
      "cfg.toml");
  CHECK_TEXT(c.ok(), c.error().c_str());
  const AppConfig& a = c.value();
  CHECK_FALSE(a.filter.measurement.fuse_zero_rate);
  DOUBLES_EQUAL(0.001, a.filter.measurement.zero_velocity_mps, 0.0);
  DOUBLES_EQUAL(-0.2, a.filter.initial.x0[state::kBiasAccel.offset + 1], 0.0);
  for (int i = 0; i < 4; ++i) DOUBLES_EQUAL(0.01, a.filter.initial.sigma0[i], 0.0);
  LONGS_EQUAL(10, a.rest.window_samples);
  LONGS_EQUAL(42, a.sim.seed);
  STRCMP_EQUAL("jump", a.sim.motion.c_str());
}

TEST(Config, UnknownKeyNamesFileLineAndKnownKeys) {
  auto c = parse_config("[filter.process_noise]\n\nrate_walk = 3.0\n", "my.toml");
  CHECK_FALSE(c.ok());
  STRCMP_CONTAINS("my.toml:3", c.error().c_str());
  STRCMP_CONTAINS("unknown key 'filter.process_noise.rate_walk'", c.error().c_str());
  STRCMP_CONTAINS("rate_walk_radps_per_sqrts", c.error().c_str());
}

TEST(Config, WrongTypeSaysWhatIsExpected) {
  auto c = parse_config("[filter.initial]\nscale_accel = [1.0, 1.0]\n", "t.toml");
  CHECK_FALSE(c.ok());
  STRCMP_CONTAINS("t.toml:2", c.error().c_str());
  STRCMP_CONTAINS("expects an array of 3 numbers", c.error().c_str());
  auto d = parse_config("[init]\nalign_from_rest = 1\n", "t.toml");
  CHECK_FALSE(d.ok());
  STRCMP_CONTAINS("expects true or false", d.error().c_str());
}

TEST(Config, InvalidTomlAndMissingFile) {
  auto c = parse_config("[filter\n", "bad.toml");
  CHECK_FALSE(c.ok());
  STRCMP_CONTAINS("bad.toml:1: not valid TOML", c.error().c_str());
  auto m = load_config("/nonexistent/dir/x.toml");
  CHECK_FALSE(m.ok());
  STRCMP_CONTAINS("/nonexistent/dir/x.toml", m.error().c_str());
}

TEST(Config, RoundTripThroughToml) {
  auto c = parse_config("[filter.process_noise]\naccel_walk_mps2_per_sqrts = 12.5\n[sim]\nsensor = \"icm42688\"\n", "a");
  CHECK(c.ok());
  const std::string text = to_toml(c.value());
  auto back = parse_config(text, "b");
  CHECK_TEXT(back.ok(), back.error().c_str());
  DOUBLES_EQUAL(12.5, back.value().filter.process.accel_walk_mps2_per_sqrts, 0.0);
  STRCMP_EQUAL("icm42688", back.value().sim.sensor.c_str());
  STRCMP_EQUAL(text.c_str(), to_toml(back.value()).c_str());
}
