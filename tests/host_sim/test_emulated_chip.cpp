// sim --through-chip: EmulatedChipSource (simulation -> register-level emulator -> real driver
// and chip source) matches the direct simulation within quantisation. Bounds, per axis and
// sample, at the default +-16 g / +-2000 dps:
//   chip LSB: accel 1/2048 g = 4.788e-3 m/s^2 for both chips (docs/hal.md#register-facts); gyro
//   1/16.384 dps (ICM-42688-P) or 1/16.4 dps (MPU-6050) = 1.0653e-3 / 1.0642e-3 rad/s; simulator
//   LSB (docs/simulator.md): full scale / 2^15 = 1/2048 g and 1/16.384 dps.
// Through-chip vs the unrounded feed: <= 0.5 chip LSB. Through-chip vs the direct (rounded)
// simulation: <= 0.5 chip LSB + 0.5 simulator LSB. Times must be identical and nothing lost.
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/host_sim/emulated_chip_source.hpp"
#include "jumptrack/core/constants.hpp"
#include "sim_test_support.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::sim;

namespace {

struct Through {
  std::vector<jt::ImuSample> samples;
  std::vector<jt::hal::SourceEvent> events;
  std::uint64_t lost = 0;
  SimResult feed;
};

Through run_through(const SimOptions& sim, jt::hal::ChipKind chip) {
  EmulatedChipOptions o;
  o.sim = sim;
  o.device.chip = chip;
  o.device.odr_hz = static_cast<std::uint32_t>(sim.rate_hz);
  auto created = EmulatedChipSource::create(o);
  CHECK_TEXT(created.ok(), created.message().c_str());
  EmulatedChipSource& src = *created.value();
  CHECK_TRUE(src.start().ok());
  Through t;
  jt::ImuSample batch[128];
  for (int guard = 0; guard < 1000000; ++guard) {
    jt::hal::SourceRead got;
    CHECK_TRUE(src.read(batch, 128, 0, got).ok());
    t.samples.insert(t.samples.end(), batch, batch + got.samples);
    for (jt::hal::SourceEvent e; src.poll_event(e);) t.events.push_back(e);
    if (got.end_of_data) break;
  }
  t.lost = src.lost_samples();
  t.feed = src.simulation();
  return t;
}

void check_matches(jt::hal::ChipKind chip, const char* motion, double chip_gyro_lsb_per_dps) {
  SimOptions o;
  o.motion = motion;
  o.seed = 11;
  o.sensor = chip == jt::hal::ChipKind::kIcm42688 ? "icm42688" : "mpu6050";
  const SimResult direct = test::run_ok(o);
  const Through t = run_through(o, chip);

  LONGS_EQUAL(direct.imu.size(), t.samples.size());
  LONGS_EQUAL(0, t.lost);
  LONGS_EQUAL(1, t.events.size());
  CHECK_TRUE(t.events[0].kind == jt::hal::SourceEventKind::kEndOfData);

  const double chip_accel_lsb = jt::kStandardGravity_mps2 / 2048.0;
  const double chip_gyro_lsb = jt::kDegToRad / chip_gyro_lsb_per_dps;
  const double sim_accel_lsb = direct.accel_lsb_mps2;
  const double sim_gyro_lsb = direct.gyro_lsb_radps;
  DOUBLES_EQUAL(jt::kStandardGravity_mps2 / 2048.0, sim_accel_lsb, 1e-12);
  DOUBLES_EQUAL(jt::kDegToRad / 16.384, sim_gyro_lsb, 1e-12);
  const double eps = 1e-5;  // float storage of ImuSample (|a| < 3 g, |w| < 10 rad/s)
  double worst_accel = 0.0, worst_gyro = 0.0;
  for (std::size_t i = 0; i < t.samples.size(); ++i) {
    const jt::ImuSample& c = t.samples[i];
    const jt::ImuSample& d = direct.imu[i];
    const jt::ImuSample& f = t.feed.imu[i];
    LONGS_EQUAL(direct.truth[i].time_ns, c.time_ns);
    LONGS_EQUAL(0, c.flags & jt::kFlagGapBefore);
    for (int k = 0; k < 3; ++k) {
      const double da =
          std::fabs(static_cast<double>(c.accel_sensor_mps2[k]) - d.accel_sensor_mps2[k]);
      const double dw =
          std::fabs(static_cast<double>(c.rate_sensor_radps[k]) - d.rate_sensor_radps[k]);
      worst_accel = std::fmax(worst_accel, da);
      worst_gyro = std::fmax(worst_gyro, dw);
      CHECK(da <= 0.5 * chip_accel_lsb + 0.5 * sim_accel_lsb + eps);
      CHECK(dw <= 0.5 * chip_gyro_lsb + 0.5 * sim_gyro_lsb + eps);
      CHECK(std::fabs(static_cast<double>(c.accel_sensor_mps2[k]) - f.accel_sensor_mps2[k]) <=
            0.5 * chip_accel_lsb + eps);
      CHECK(std::fabs(static_cast<double>(c.rate_sensor_radps[k]) - f.rate_sensor_radps[k]) <=
            0.5 * chip_gyro_lsb + eps);
    }
  }
  // Not trivially equal either: the chip really quantised (the feed is unrounded).
  CHECK(worst_accel > 0.1 * chip_accel_lsb);
  CHECK(worst_gyro > 0.1 * chip_gyro_lsb);
}
}  // namespace

TEST_GROUP(SimThroughChip){};

TEST(SimThroughChip, Icm42688CubeMatchesTheDirectSimulationWithinQuantisation) {
  check_matches(jt::hal::ChipKind::kIcm42688, "cube", 16.384);
}

TEST(SimThroughChip, Mpu6050JumpMatchesTheDirectSimulationWithinQuantisation) {
  check_matches(jt::hal::ChipKind::kMpu6050, "jump", 16.4);
}

TEST(SimThroughChip, FaultsInjectedIntoTheEmulatedChipAreReported) {
  SimOptions o;
  o.motion = "static";
  o.still.duration_s = 2.0;
  EmulatedChipOptions eo;
  eo.sim = o;
  eo.device.chip = jt::hal::ChipKind::kIcm42688;
  auto created = EmulatedChipSource::create(eo);
  CHECK_TEXT(created.ok(), created.message().c_str());
  EmulatedChipSource& src = *created.value();
  CHECK_TRUE(src.start().ok());
  jt::ImuSample batch[128];
  jt::hal::SourceRead got;
  CHECK_TRUE(src.read(batch, 128, 0, got).ok());
  LONGS_EQUAL(8, got.samples);
  src.faults().set_int_stuck(true);
  CHECK_TRUE(src.read(batch, 128, 50, got).ok());
  LONGS_EQUAL(0, got.samples);
  jt::hal::SourceEvent e;
  CHECK_TRUE(src.poll_event(e));
  CHECK_TRUE(e.kind == jt::hal::SourceEventKind::kDataReadyTimeout);
}

TEST(SimThroughChip, UnsupportedChipOrRateIsAnError) {
  EmulatedChipOptions eo;
  eo.device.chip = jt::hal::ChipKind::kMpu9250;
  auto r = EmulatedChipSource::create(eo);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL("emulated chip 'mpu9250' is not available: use icm42688 or mpu6050",
               r.message().c_str());
  eo.device.chip = jt::hal::ChipKind::kIcm42688;
  eo.device.odr_hz = 333;
  r = EmulatedChipSource::create(eo);
  CHECK_FALSE(r.ok());
  STRCMP_EQUAL(
      "ICM-42688-P on /dev/spidev0.0 is not supported: odr_hz must be 100, 200, 500, 1000 or 2000",
      r.message().c_str());
}
