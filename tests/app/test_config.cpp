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
  DOUBLES_EQUAL(0.6, c.value().filter.initial.bias_accel_mps2.sigma[0], 0.0);
}

TEST(Config, KeysOverrideDefaults) {
  auto c = parse_config(
      "[filter.measurement_noise]\nfuse_zero_rate = false\nzero_velocity_mps = 0.001\n"
      "[filter.initial]\nbias_accel_mps2 = [0.1, -0.2, 0.3]\nsigma_quat = 0.01\n"
      "[rest_detector]\nwindow_samples = 10\n[sim]\nseed = 42\nmotion = \"jump\"\n",
      "cfg.toml");
  CHECK_TEXT(c.ok(), c.message().c_str());
  const AppConfig& a = c.value();
  CHECK_FALSE(a.filter.measurement.fuse_zero_rate);
  DOUBLES_EQUAL(0.001, a.filter.measurement.zero_velocity_mps, 0.0);
  DOUBLES_EQUAL(-0.2, a.filter.initial.bias_accel_mps2.value[1], 0.0);
  for (double s : a.filter.initial.quat.sigma) DOUBLES_EQUAL(0.01, s, 0.0);
  LONGS_EQUAL(10, a.rest.window_samples);
  LONGS_EQUAL(42, a.sim.seed);
  STRCMP_EQUAL("jump", a.sim.motion.c_str());
}

TEST(Config, UnknownKeyNamesFileLineAndKnownKeys) {
  auto c = parse_config("[filter.process_noise]\n\nrate_walk = 3.0\n", "my.toml");
  CHECK_FALSE(c.ok());
  STRCMP_CONTAINS("my.toml:3", c.message().c_str());
  STRCMP_CONTAINS("unknown key 'filter.process_noise.rate_walk'", c.message().c_str());
  STRCMP_CONTAINS("rate_walk_radps_per_sqrts", c.message().c_str());
}

TEST(Config, WrongTypeSaysWhatIsExpected) {
  auto c = parse_config("[filter.initial]\nscale_accel = [1.0, 1.0]\n", "t.toml");
  CHECK_FALSE(c.ok());
  STRCMP_CONTAINS("t.toml:2", c.message().c_str());
  STRCMP_CONTAINS("expects an array of 3 numbers", c.message().c_str());
  auto d = parse_config("[init]\nalign_from_rest = 1\n", "t.toml");
  CHECK_FALSE(d.ok());
  STRCMP_CONTAINS("expects true or false", d.message().c_str());
}

TEST(Config, InvalidTomlAndMissingFile) {
  auto c = parse_config("[filter\n", "bad.toml");
  CHECK_FALSE(c.ok());
  STRCMP_CONTAINS("bad.toml:1: not valid TOML", c.message().c_str());
  auto m = load_config("/nonexistent/dir/x.toml");
  CHECK_FALSE(m.ok());
  STRCMP_CONTAINS("/nonexistent/dir/x.toml", m.message().c_str());
}

TEST(Config, RoundTripThroughToml) {
  auto c = parse_config(
      "[filter.process_noise]\naccel_walk_mps2_per_sqrts = 12.5\n[sim]\nsensor = \"icm42688\"\n",
      "a");
  CHECK(c.ok());
  const std::string text = to_toml(c.value());
  auto back = parse_config(text, "b");
  CHECK_TEXT(back.ok(), back.message().c_str());
  DOUBLES_EQUAL(12.5, back.value().filter.process.accel_walk_mps2_per_sqrts, 0.0);
  STRCMP_EQUAL("icm42688", back.value().sim.sensor.c_str());
  STRCMP_EQUAL(text.c_str(), to_toml(back.value()).c_str());
}

TEST(Config, ConsistencyOptionsForLongUnaidedMotion) {
  // issue 6: both off by default, parsed, written back, and negative values refused
  AppConfig defaults;
  DOUBLES_EQUAL(0.0, defaults.filter.safeguards.velocity_reset_nis, 0.0);
  DOUBLES_EQUAL(0.0, defaults.filter.process.vel_walk_mps_per_sqrts, 0.0);
  auto c = parse_config(
      "[filter.safeguards]\nvelocity_reset_nis = 100\n[filter.process_noise]\n"
      "vel_walk_mps_per_sqrts = 0.3\n",
      "a.toml");
  CHECK_TEXT(c.ok(), c.ok() ? "" : c.message().c_str());
  DOUBLES_EQUAL(100.0, c.value().filter.safeguards.velocity_reset_nis, 0.0);
  DOUBLES_EQUAL(0.3, c.value().filter.process.vel_walk_mps_per_sqrts, 0.0);
  auto back = parse_config(to_toml(c.value()), "b.toml");
  CHECK_TEXT(back.ok(), back.ok() ? "" : back.message().c_str());
  DOUBLES_EQUAL(100.0, back.value().filter.safeguards.velocity_reset_nis, 0.0);
  DOUBLES_EQUAL(0.3, back.value().filter.process.vel_walk_mps_per_sqrts, 0.0);
  auto neg = parse_config("[filter.safeguards]\nvelocity_reset_nis = -1\n", "n.toml");
  CHECK_FALSE(neg.ok());
  STRCMP_CONTAINS("filter.safeguards.velocity_reset_nis' = -1 is out of range: expects [0, 1e9]",
                  neg.message().c_str());
  auto neg2 = parse_config("[filter.process_noise]\nvel_walk_mps_per_sqrts = -0.1\n", "n.toml");
  CHECK_FALSE(neg2.ok());
  STRCMP_CONTAINS("vel_walk_mps_per_sqrts' = -0.1 is out of range: expects [0, 100]",
                  neg2.message().c_str());
}

TEST(Config, DeviceTableFillsTheHalDeviceConfig) {
  auto c = parse_config(
      "[device]\nchip = \"mpu6050\"\nbus = \"i2c\"\npath = \"/dev/i2c-1\"\ni2c_address = "
      "0x69\nodr_hz = 500\n"
      "accel_range_g = 8\ngyro_range_dps = 1000\nwatermark_samples = 10\n"
      "[device.data_ready]\ngpio_chip = \"gpiochip0\"\nline_offset = 17\nedge = \"falling\"\nbias "
      "= \"pull-down\"\n"
      "timeout_ms = 250\n",
      "dev.toml");
  CHECK_TEXT(c.ok(), c.message().c_str());
  const hal::DeviceConfig& d = c.value().device;
  CHECK_TRUE(c.value().has_device);
  CHECK(d.chip == hal::ChipKind::kMpu6050);
  CHECK(d.bus == hal::BusKind::kI2c);
  STRCMP_EQUAL("/dev/i2c-1", d.path);
  LONGS_EQUAL(0x69, d.i2c_address);
  LONGS_EQUAL(500, d.odr_hz);
  LONGS_EQUAL(8, d.accel_range_g);
  LONGS_EQUAL(1000, d.gyro_range_dps);
  LONGS_EQUAL(10, d.watermark_samples);
  STRCMP_EQUAL("gpiochip0", d.data_ready.gpio_chip);
  LONGS_EQUAL(17, d.data_ready.line_offset);
  CHECK(d.data_ready.edge == hal::EdgeKind::kFalling);
  CHECK(d.data_ready.bias == hal::BiasKind::kPullDown);
  LONGS_EQUAL(250, d.data_ready.timeout_ms);
  // round trip, and no [device] table appears in a configuration that had none
  auto again = parse_config(to_toml(c.value()), "again.toml");
  CHECK_TEXT(again.ok(), again.message().c_str());
  CHECK_TRUE(again.value().has_device);
  STRCMP_EQUAL("gpiochip0", again.value().device.data_ready.gpio_chip);
  CHECK(again.value().device.data_ready.bias == hal::BiasKind::kPullDown);
  auto plain = parse_config("", "plain.toml");
  CHECK_FALSE(plain.value().has_device);
  CHECK_TRUE(to_toml(plain.value()).find("[device") == std::string::npos);
}

TEST(Config, DeviceErrorsNameFileKeyAndExpected) {
  struct Case {
    const char* text;
    const char* want;
  } cases[] = {
      {"[device]\nchip = \"bmi088\"\n",
       "d.toml:2: key 'device.chip' expects one of \"icm42688\", \"mpu6050\""},
      {"[device]\nspi_mode = 4\n",
       "d.toml:2: key 'device.spi_mode' = 4 is out of range: expects [0, 3]"},
      {"[device]\ni2c_address = 300\n",
       "key 'device.i2c_address' = 300 is out of range: expects [8, 119]"},
      {"[device]\naccel_range_g = 6\n",
       "key 'device.accel_range_g' expects 2, 4, 8 or 16, found 6"},
      {"[device]\nchip = \"mpu6050\"\nbus = \"spi\"\n", "the MPU-6050 has no SPI"},
      {"[device.data_ready]\nedge = \"both\"\n",
       "key 'device.data_ready.edge' expects one of \"rising\", \"falling\""},
      {"[device]\nwatermark = 8\n",
       "d.toml:2: unknown key 'device.watermark' (known keys in [device]:"},
      {"[log]\nsynchronous = \"fast\"\n",
       "key 'log.synchronous' expects one of \"off\", \"normal\", \"full\", \"extra\""},
      {"[log]\ncommit_interval_s = 0\n",
       "d.toml:2: key 'log.commit_interval_s' = 0 is out of range: expects (0, 60] s"},
      {"[run]\nrealtime_priority = 120\n",
       "key 'run.realtime_priority' = 120 is out of range: expects [1, 99]"},
  };
  for (const Case& k : cases) {
    auto c = parse_config(k.text, "d.toml");
    CHECK_FALSE_TEXT(c.ok(), k.text);
    CHECK_TEXT(c.message().find(k.want) != std::string::npos,
               (c.message() + " | wanted: " + k.want).c_str());
  }
  std::string long_path = "[device]\npath = \"" + std::string(80, 'x') + "\"\n";
  auto c = parse_config(long_path, "d.toml");
  CHECK_FALSE(c.ok());
  CHECK_TEXT(c.message().find("key 'device.path' expects a string of at most 63 bytes") !=
                 std::string::npos,
             c.message().c_str());
}

TEST(Config, RunLogAndMountingKeys) {
  auto c = parse_config(
      "[log]\ndir = \"/var/lib/jumptrack\"\nsynchronous = \"full\"\ncommit_interval_s = "
      "0.25\nrotate_size_mb = 64\n"
      "min_free_mb = 10\n[run]\nsample_queue_capacity = 4096\nsmoother_headroom_samples = "
      "2000\nrealtime = false\n"
      "[mounting]\nyaw_deg = 90\nreport_body_frame = true\n",
      "run.toml");
  CHECK_TEXT(c.ok(), c.message().c_str());
  const AppConfig& a = c.value();
  STRCMP_EQUAL("/var/lib/jumptrack", a.log.dir.c_str());
  STRCMP_EQUAL("full", a.log.synchronous.c_str());
  DOUBLES_EQUAL(0.25, a.log.commit_interval_s, 0.0);
  DOUBLES_EQUAL(64.0, a.log.rotate_size_mb, 0.0);
  LONGS_EQUAL(4096, a.run.sample_queue_capacity);
  LONGS_EQUAL(2000, a.run.smoother_headroom_samples);
  CHECK_FALSE(a.run.realtime);
  DOUBLES_EQUAL(90.0, a.mounting.yaw_deg, 0.0);
  CHECK_TRUE(a.mounting.report_body_frame);
}

TEST(Config, SetOverridesReplaceTheFilesKeys) {
  const std::string file = "[rest_detector]\nthreshold = 3.0\nwindow_samples = 10\n";
  auto c =
      parse_config(file, "f.toml",
                   {"rest_detector.threshold=1e7", "filter.initial.bias_accel_mps2=[0.1, 0.2, 0.3]",
                    "log.synchronous=\"full\"", "init.align_from_rest=false"});
  CHECK_TEXT(c.ok(), c.message().c_str());
  DOUBLES_EQUAL(1e7, c.value().rest.threshold, 0.0);
  LONGS_EQUAL(10, c.value().rest.window_samples);  // not overridden: the file's value stays
  DOUBLES_EQUAL(0.3, c.value().filter.initial.bias_accel_mps2.value[2], 0.0);
  STRCMP_EQUAL("full", c.value().log.synchronous.c_str());
  CHECK_FALSE(c.value().init.align_from_rest);
  // the last of two overrides of one key wins, as on a command line
  auto d = parse_config(file, "f.toml", {"rest_detector.threshold=5", "rest_detector.threshold=6"});
  CHECK_TEXT(d.ok(), d.message().c_str());
  DOUBLES_EQUAL(6.0, d.value().rest.threshold, 0.0);
}

TEST(Config, SetOverrideErrorsNameTheOverride) {
  auto unknown = parse_config("", "f.toml", {"rest_detector.thresh=1"});
  CHECK_FALSE(unknown.ok());
  STRCMP_CONTAINS("--set rest_detector.thresh=1: unknown key 'rest_detector.thresh'",
                  unknown.message().c_str());
  STRCMP_CONTAINS("threshold", unknown.message().c_str());  // the known keys are listed
  auto no_eq = parse_config("", "f.toml", {"threshold"});
  CHECK_FALSE(no_eq.ok());
  STRCMP_CONTAINS("expects KEY=VALUE", no_eq.message().c_str());
  auto bare = parse_config("", "f.toml", {"log.synchronous=full"});
  CHECK_FALSE(bare.ok());
  STRCMP_CONTAINS("not a TOML value", bare.message().c_str());
  auto type = parse_config("", "f.toml", {"rest_detector.threshold=true"});
  CHECK_FALSE(type.ok());
  STRCMP_CONTAINS("expects a number", type.message().c_str());
  auto range = parse_config("", "f.toml", {"rest_detector.adaptive_factor=-1"});
  CHECK_FALSE(range.ok());
  STRCMP_CONTAINS(
      "--set rest_detector.adaptive_factor=-1: key 'rest_detector.adaptive_factor' = -1 is out "
      "of range: expects [0, 1e6]",
      range.message().c_str());
}
