// The simulate() API: errors for bad names and values, durations, and determinism (the same
// seed gives bit-identical output, another seed different output, a Simulation read while it
// runs the same output as simulate()).
#include <cmath>
#include <cstring>
#include <thread>
#include <vector>

#include "sim_test_support.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>
#include "jumptrack/core/constants.hpp"

using namespace jt::sim;
using namespace jt::sim::test;

namespace {

bool same_imu(const jt::ImuSample& a, const jt::ImuSample& b) {
  return a.time_ns == b.time_ns && a.flags == b.flags && a.has_temperature == b.has_temperature &&
         std::memcmp(a.accel_sensor_mps2, b.accel_sensor_mps2, sizeof a.accel_sensor_mps2) == 0 &&
         std::memcmp(a.rate_sensor_radps, b.rate_sensor_radps, sizeof a.rate_sensor_radps) == 0 &&
         std::memcmp(&a.temperature_c, &b.temperature_c, sizeof a.temperature_c) == 0;
}

bool same_truth(const jt::TruthSample& a, const jt::TruthSample& b) {
  return a.time_ns == b.time_ns && a.at_rest == b.at_rest &&
         std::memcmp(a.quat, b.quat, sizeof a.quat) == 0 &&
         std::memcmp(a.pos_global_m, b.pos_global_m, sizeof a.pos_global_m) == 0 &&
         std::memcmp(a.vel_global_mps, b.vel_global_mps, sizeof a.vel_global_mps) == 0 &&
         std::memcmp(a.accel_global_mps2, b.accel_global_mps2, sizeof a.accel_global_mps2) == 0 &&
         std::memcmp(a.rate_sensor_radps, b.rate_sensor_radps, sizeof a.rate_sensor_radps) == 0;
}

bool same_errors(const jt::SensorErrors& a, const jt::SensorErrors& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

SimOptions busy_options(std::uint64_t seed) {
  SimOptions o;
  o.motion = "cube";
  o.seed = seed;
  o.rate_hz = 250.0;
  o.timestamp_jitter_s = 5e-6;
  o.drop_probability = 0.01;
  o.imu.misalignment_sigma_rad = 0.005;
  o.imu.accel_bias_walk_mps2_per_sqrts = 1e-3;
  o.imu.gyro_bias_walk_radps_per_sqrts = 1e-4;
  return o;
}

}  // namespace

TEST_GROUP(SimApi){};

TEST(SimApi, UnknownMotionNamesTheValueAndTheChoices) {
  SimOptions o;
  o.motion = "cubee";
  const Result<SimResult> r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("\"cubee\"", r.message().c_str());
  STRCMP_CONTAINS("cube, jump, static", r.message().c_str());
  CHECK(r.value().imu.empty());
}

TEST(SimApi, UnknownSensorNamesTheValueAndTheChoices) {
  SimOptions o;
  o.sensor = "bmi270";
  const Result<SimResult> r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("\"bmi270\"", r.message().c_str());
  STRCMP_CONTAINS("mpu6050", r.message().c_str());
  STRCMP_CONTAINS("icm42688", r.message().c_str());
}

TEST(SimApi, BadNumbersAreRejected) {
  SimOptions o;
  o.rate_hz = 0.0;
  Result<SimResult> r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("rate_hz", r.message().c_str());
  o = SimOptions{};
  o.drop_probability = 1.0;
  r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("drop_probability", r.message().c_str());
  o = SimOptions{};
  o.still.quat = {0, 0, 0, 0};
  o.motion = "static";
  r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("static.quat", r.message().c_str());
  o = SimOptions{};
  o.imu.noise_scale = -1.0;
  r = simulate(o);
  CHECK(!r.ok());
  STRCMP_CONTAINS("noise_scale", r.message().c_str());
}

TEST(SimApi, DurationDefaultsToTheMotionAndCanBeChanged) {
  SimOptions o;
  o.motion = "cube";
  o.rate_hz = 100.0;
  const SimResult natural = run_ok(o);
  LONGS_EQUAL(std::llround(natural.motion->duration_s() * 100.0), natural.imu.size());
  LONGS_EQUAL(natural.imu.size(), natural.truth.size());
  o.duration_s = 5.0;
  LONGS_EQUAL(500, run_ok(o).imu.size());
  o.duration_s = natural.motion->duration_s() + 20.0;  // holds still after the end
  const SimResult longer = run_ok(o);
  const auto& end = natural.truth.back();
  const auto& last = longer.truth.back();
  CHECK(last.at_rest);
  CHECK((pos(last) - pos(end)).norm() < 1e-12);
  CHECK(jt::quat_angle_between(quat(last), quat(end)) < 1e-12);
  // The motion object gives the truth at any time, equal to the sampled truth.
  const MotionState s = longer.motion->evaluate(12.34);
  const auto& t = longer.truth[1234];
  CHECK(t.time_ns == 12340000000LL);
  CHECK((s.pos_global_m - pos(t)).norm() == 0.0);
  CHECK((s.quat - quat(t)).norm() == 0.0);
}

TEST(SimApi, ProfilesAndTheEffectiveConfiguration) {
  SimOptions o;
  o.motion = "static";
  o.still.duration_s = 1.0;
  o.sensor = "icm42688";
  o.rate_hz = 500.0;
  const SimResult r = run_ok(o);
  STRCMP_EQUAL("ICM-42688-P", r.profile.model.c_str());
  DOUBLES_EQUAL(70e-6 * jt::kStandardGravity_mps2 * std::sqrt(250.0),
                r.imu_config.accel_noise_sigma_mps2[0], 1e-15);
  DOUBLES_EQUAL(16.0 * jt::kStandardGravity_mps2, r.imu_config.accel_full_scale_mps2, 1e-12);
  DOUBLES_EQUAL(2000.0 * jt::kDegToRad, r.imu_config.gyro_full_scale_radps, 1e-12);
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, r.gravity_mps2, 0.0);
  o.sensor = "mpu6050";
  const SimResult m = run_ok(o);
  DOUBLES_EQUAL(0.07, m.imu_config.accel_noise_sigma_mps2[2], 0.0);  // per sample at any rate
  DOUBLES_EQUAL(0.055 * jt::kDegToRad, m.imu_config.gyro_noise_sigma_radps[1], 1e-18);
  CHECK(std::string(m.profile.source).find("seed") != std::string::npos);
}

TEST(SimApi, LocalGravityIsUsedEverywhere) {
  SimOptions o;
  o.motion = "static";
  o.still.duration_s = 5.0;
  o.gravity_mps2 = 9.81;
  o.imu.random_errors = false;
  const SimResult r = run_ok(o);
  double mean_z = 0.0;
  for (const auto& x : r.imu) mean_z += x.accel_sensor_mps2[2] / static_cast<double>(r.imu.size());
  DOUBLES_EQUAL(9.81, mean_z, 5e-3);
  o.motion = "jump";
  const SimResult j = run_ok(o);
  DOUBLES_EQUAL(std::sqrt(2.0 * 9.81 * 0.3), j.jumps[0].takeoff_velocity_mps, 1e-12);
}

TEST_GROUP(SimDeterminism){};

TEST(SimDeterminism, SameSeedGivesBitIdenticalOutput) {
  const SimResult a = run_ok(busy_options(123));
  const SimResult b = run_ok(busy_options(123));
  LONGS_EQUAL(a.imu.size(), b.imu.size());
  CHECK(same_errors(a.errors, b.errors));
  for (std::size_t k = 0; k < a.imu.size(); ++k) {
    CHECK(same_imu(a.imu[k], b.imu[k]));
    CHECK(same_truth(a.truth[k], b.truth[k]));
  }
  LONGS_EQUAL(a.bias_history.size(), b.bias_history.size());
  CHECK(std::memcmp(a.bias_history.data(), b.bias_history.data(),
                    a.bias_history.size() * sizeof(BiasSample)) == 0);
}

TEST(SimDeterminism, ASimulationReadWhileItRunsGivesWhatSimulateGives) {
  // EmulatedChipSource reads the samples while a thread of its own makes them.
  const SimOptions o = busy_options(123);
  const SimResult a = run_ok(o);
  auto created = Simulation::create(o);
  CHECK_TEXT(created.ok(), created.message().c_str());
  Simulation& sim = *created.value();
  const jt::ImuSample* imu = sim.imu();
  std::vector<jt::ImuSample> seen;
  seen.reserve(a.imu.size());
  std::thread maker([&sim] { sim.run(); });
  for (bool finished = false; !finished;) {
    finished = sim.done();  // before ready(): run() publishes the count, then done
    const std::size_t ready = sim.ready();
    for (std::size_t k = seen.size(); k < ready; ++k) seen.push_back(imu[k]);
  }
  maker.join();
  CHECK(imu == sim.imu());  // never reallocated
  LONGS_EQUAL(a.imu.size(), seen.size());
  LONGS_EQUAL(a.dropped_samples, sim.result().dropped_samples);
  CHECK(a.dropped_samples > 0);
  for (std::size_t k = 0; k < a.imu.size(); ++k) {
    CHECK(same_imu(a.imu[k], seen[k]));
    CHECK(same_truth(a.truth[k], sim.truth()[k]));
  }
}

TEST(SimDeterminism, ACancelledSimulationStopsAndSaysDone) {
  auto created = Simulation::create(busy_options(123));
  CHECK_TEXT(created.ok(), created.message().c_str());
  Simulation& sim = *created.value();
  CHECK_FALSE(sim.done());
  sim.cancel();
  sim.run();
  CHECK_TRUE(sim.done());
  LONGS_EQUAL(0, sim.ready());
  CHECK_TRUE(sim.result().imu.empty());
}

TEST(SimDeterminism, AnotherSeedGivesOtherErrorsAndNoise) {
  const SimResult a = run_ok(busy_options(123));
  const SimResult b = run_ok(busy_options(124));
  CHECK(!same_errors(a.errors, b.errors));
  for (int i = 0; i < 3; ++i) CHECK(a.errors.bias_accel_mps2[i] != b.errors.bias_accel_mps2[i]);
  std::size_t differ = 0;
  const std::size_t n = std::min(a.imu.size(), b.imu.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (!same_imu(a.imu[k], b.imu[k])) ++differ;
  }
  CHECK(differ > n * 9 / 10);
  // The motion itself does not depend on the seed.
  const MotionState sa = a.motion->evaluate(10.0), sb = b.motion->evaluate(10.0);
  CHECK((sa.pos_global_m - sb.pos_global_m).norm() == 0.0);
}
