// The IMU error model: white noise of the configured sigma, biases and sensitivities (and
// misalignment) in the static means, random errors with the seed's P0 spread, saturation
// flags exactly where the true reading is out of range, quantisation to the LSB, dropped
// samples, timestamp jitter.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "sim_test_support.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>
#include "jumptrack/core/constants.hpp"

using namespace jt::sim;
using namespace jt::sim::test;

namespace {

struct Stats {
  double mean[6] = {0, 0, 0, 0, 0, 0};
  double sd[6] = {0, 0, 0, 0, 0, 0};
};

// Mean and standard deviation of accel x, y, z and rate x, y, z over all samples.
Stats stats(const std::vector<jt::ImuSample>& imu) {
  Stats s;
  const double n = static_cast<double>(imu.size());
  for (const auto& x : imu) {
    for (int i = 0; i < 3; ++i) {
      s.mean[i] += x.accel_sensor_mps2[i] / n;
      s.mean[3 + i] += x.rate_sensor_radps[i] / n;
    }
  }
  for (const auto& x : imu) {
    for (int i = 0; i < 3; ++i) {
      const double da = x.accel_sensor_mps2[i] - s.mean[i];
      const double dw = x.rate_sensor_radps[i] - s.mean[3 + i];
      s.sd[i] += da * da / (n - 1);
      s.sd[3 + i] += dw * dw / (n - 1);
    }
  }
  for (double& v : s.sd) v = std::sqrt(v);
  return s;
}

SimOptions static_run(const std::string& sensor, double seconds) {
  SimOptions o;
  o.motion = "static";
  o.sensor = sensor;
  o.still.duration_s = seconds;
  o.seed = 99;
  return o;
}

jt::SensorErrors given_errors() {
  jt::SensorErrors e;
  const double ba[3] = {0.31, -0.52, 0.74}, sa[3] = {1.021, 0.968, 1.012};
  const double bw[3] = {0.05, -0.07, 0.02}, sw[3] = {1.0, 1.0, 1.0};
  for (int i = 0; i < 3; ++i) {
    e.bias_accel_mps2[i] = ba[i];
    e.scale_accel[i] = sa[i];
    e.bias_rate_radps[i] = bw[i];
    e.scale_rate[i] = sw[i];
  }
  return e;
}

}  // namespace

TEST_GROUP(SimErrorModel){};

TEST(SimErrorModel, Mpu6050WhiteNoiseHasTheSeedSigmas) {
  SimOptions o = static_run("mpu6050", 100.0);  // 100 000 samples at 1 kHz
  // At +-2000 dps one gyro LSB (0.061 dps) exceeds sigma (0.055 dps): use +-250 dps, where the
  // LSB is 0.0076 dps and rounding adds (LSB^2/12)/sigma^2 = 0.2 % to the variance. The accel
  // LSB at +-16 g is 0.0048 m/s^2, 0.1 % of the variance.
  o.imu.gyro_range_dps = 250.0;
  const SimResult r = run_ok(o);
  LONGS_EQUAL(100000, r.imu.size());
  const Stats s = stats(r.imu);
  const double expected[6] = {
      0.045, 0.045, 0.07, 0.055 * jt::kDegToRad, 0.055 * jt::kDegToRad, 0.055 * jt::kDegToRad};
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(expected[i], s.sd[i], 0.05 * expected[i]);
}

TEST(SimErrorModel, Icm42688NoiseFollowsTheDensity) {
  // sigma = density * sqrt(rate / 2): 70 ug/rtHz and 0.0028 dps/rtHz.
  for (double rate_hz : {1000.0, 200.0}) {
    SimOptions o = static_run("icm42688", 100000.0 / rate_hz);
    o.rate_hz = rate_hz;
    o.imu.accel_range_g = 2.0;  // LSB 0.0006 m/s^2 against sigma >= 0.0069
    o.imu.gyro_range_dps = 250.0;
    const SimResult r = run_ok(o);
    LONGS_EQUAL(100000, r.imu.size());
    const Stats s = stats(r.imu);
    const double sa = 70e-6 * jt::kStandardGravity_mps2 * std::sqrt(rate_hz / 2.0);
    const double sw = 0.0028 * jt::kDegToRad * std::sqrt(rate_hz / 2.0);
    for (int i = 0; i < 3; ++i) {
      DOUBLES_EQUAL(sa, s.sd[i], 0.05 * sa);
      DOUBLES_EQUAL(sw, s.sd[3 + i], 0.05 * sw);
    }
  }
}

TEST(SimErrorModel, StaticMeansAreScaleTimesGravityPlusBias) {
  // Axis-aligned poses, the expected specific force written out by hand: the axis pointing up
  // reads +g.
  struct Pose {
    std::array<double, 4> q;
    double f[3];
  };
  const double c = std::sqrt(0.5);
  const Pose poses[] = {
      {{1, 0, 0, 0}, {0, 0, jt::kStandardGravity_mps2}},   // z up
      {{0, 1, 0, 0}, {0, 0, -jt::kStandardGravity_mps2}},  // 180 deg about x: z down
      {{c, c, 0, 0}, {0, jt::kStandardGravity_mps2, 0}},   // +90 deg about x: y up
      {{c, 0, c, 0}, {-jt::kStandardGravity_mps2, 0, 0}},  // +90 deg about y: x down
      {{c, 0, -c, 0}, {jt::kStandardGravity_mps2, 0, 0}},  // -90 deg about y: x up
  };
  for (const Pose& p : poses) {
    SimOptions o = static_run("mpu6050", 20.0);
    o.still.quat = p.q;
    o.imu.errors = given_errors();
    o.imu.gyro_range_dps = 250.0;
    const SimResult r = run_ok(o);
    const Stats s = stats(r.imu);
    const jt::SensorErrors e = given_errors();
    for (int i = 0; i < 3; ++i) {
      // Standard error of the mean: sigma / sqrt(20000) <= 5e-4 m/s^2.
      DOUBLES_EQUAL(e.scale_accel[i] * p.f[i] + e.bias_accel_mps2[i], s.mean[i], 2.5e-3);
      DOUBLES_EQUAL(e.bias_rate_radps[i], s.mean[3 + i],
                    5 * 0.055 * jt::kDegToRad / std::sqrt(20000.0));
    }
  }
}

TEST(SimErrorModel, MisalignmentMixesTheAxesSymmetrically) {
  SimOptions o = static_run("mpu6050", 20.0);
  o.still.quat = {0.9, 0.3, -0.2, 0.25};
  jt::SensorErrors e = given_errors();
  e.misalignment_accel_rad[0] = 0.02;   // yz
  e.misalignment_accel_rad[1] = -0.03;  // zx
  e.misalignment_accel_rad[2] = 0.015;  // xy
  o.imu.errors = e;
  const SimResult r = run_ok(o);
  const Stats s = stats(r.imu);
  const Vec4d q = Vec4d(0.9, 0.3, -0.2, 0.25).normalized();
  const Vec3d f =
      jt::rotation_sensor_to_global(q).transpose() * Vec3d(0, 0, jt::kStandardGravity_mps2);
  Eigen::Matrix3d m;
  m << 1.0, 0.0075, -0.015,  //
      0.0075, 1.0, 0.01,     //
      -0.015, 0.01, 1.0;
  const Vec3d mf = m * f;
  for (int i = 0; i < 3; ++i) {
    DOUBLES_EQUAL(e.scale_accel[i] * mf(i) + e.bias_accel_mps2[i], s.mean[i], 2.5e-3);
  }
  // The mixing is visible: without M the means would differ by more than the tolerance.
  CHECK((mf - f).norm() > 0.05);
}

TEST(SimErrorModel, FreeFallReadsOnlyTheBias) {
  SimOptions o;
  o.motion = "jump";
  o.jump.sway = false;  // flight = above the standing height
  o.jump.wobble = false;
  o.imu.noise_scale = 0.0;
  o.imu.quantize = false;
  const SimResult r = run_ok(o);
  int checked = 0;
  for (std::size_t i = 0; i < r.truth.size(); ++i) {
    if (r.truth[i].pos_global_m[2] <= 1e-6) continue;  // flight only
    ++checked;
    for (int k = 0; k < 3; ++k) {
      DOUBLES_EQUAL(r.errors.bias_accel_mps2[k], r.imu[i].accel_sensor_mps2[k], 1e-5);
    }
  }
  CHECK(checked > 1000);
}

TEST(SimErrorModel, RandomErrorsHaveTheSeedP0Spread) {
  const Result<SensorProfile> p = find_sensor_profile("mpu6050");
  CHECK(p.ok());
  const int n = 4000;
  double sb[3] = {0, 0, 0}, ss[3] = {0, 0, 0}, sw[3] = {0, 0, 0}, sm = 0;
  for (int k = 0; k < n; ++k) {
    SimOptions o;
    o.seed = static_cast<std::uint64_t>(k) + 1000;
    o.imu.misalignment_sigma_rad = 0.01;
    const Result<ImuModelConfig> c = make_imu_config(o, p.value());
    CHECK(c.ok());
    for (int i = 0; i < 3; ++i) {
      sb[i] += c.value().errors.bias_accel_mps2[i] * c.value().errors.bias_accel_mps2[i];
      ss[i] += (c.value().errors.scale_accel[i] - 1) * (c.value().errors.scale_accel[i] - 1);
      sw[i] += c.value().errors.bias_rate_radps[i] * c.value().errors.bias_rate_radps[i];
      sm += c.value().errors.misalignment_accel_rad[i] * c.value().errors.misalignment_accel_rad[i];
      CHECK(c.value().errors.scale_rate[i] == 1.0);
    }
  }
  // sqrt of a mean square of n normals: relative standard error 1/sqrt(2n) = 1.1 %.
  const double bias_sigma[3] = {0.6, 0.6, 0.8};
  for (int i = 0; i < 3; ++i) {
    DOUBLES_EQUAL(bias_sigma[i], std::sqrt(sb[i] / n), 0.06 * bias_sigma[i]);
    DOUBLES_EQUAL(0.03, std::sqrt(ss[i] / n), 0.06 * 0.03);
    DOUBLES_EQUAL(5.0 * jt::kDegToRad, std::sqrt(sw[i] / n), 0.06 * 5.0 * jt::kDegToRad);
  }
  DOUBLES_EQUAL(0.01, std::sqrt(sm / (3 * n)), 0.06 * 0.01);
}

TEST(SimErrorModel, IdealDeviceAndExplicitNoiseOverrides) {
  SimOptions o = static_run("mpu6050", 10.0);
  o.imu.random_errors = false;
  o.imu.accel_noise_sigma_mps2 = std::array<double, 3>{0.2, 0.1, 0.05};
  o.imu.gyro_noise_sigma_radps = std::array<double, 3>{0.0, 0.0, 0.0};
  o.imu.quantize = false;
  const SimResult r = run_ok(o);
  for (int i = 0; i < 3; ++i) {
    CHECK(r.errors.bias_accel_mps2[i] == 0.0 && r.errors.scale_accel[i] == 1.0);
    CHECK(r.errors.bias_rate_radps[i] == 0.0);
  }
  const Stats s = stats(r.imu);
  DOUBLES_EQUAL(0.2, s.sd[0], 0.01);
  DOUBLES_EQUAL(0.1, s.sd[1], 0.005);
  DOUBLES_EQUAL(0.05, s.sd[2], 0.0025);
  DOUBLES_EQUAL(jt::kStandardGravity_mps2, s.mean[2], 0.002);
  for (const auto& x : r.imu) CHECK(x.rate_sensor_radps[0] == 0.0f);
}

TEST_GROUP(SimSampling){};

// sim.interval_mean: each sample is the mean of the specific force and the rate over the
// interval since the previous one (checked against Simpson's rule on 2000 sub-intervals of the
// motion itself, written here independently), not their value at the instant; the truth stays
// the instant's. The right sum of interval means is then the exact integral of the rate.
TEST(SimSampling, IntervalMeansAreTheMeansOverTheInterval) {
  SimOptions o;
  o.motion = "cube";
  o.rate_hz = 100.0;
  o.duration_s = 20.0;
  o.imu.random_errors = false;
  o.imu.noise_scale = 0.0;
  o.imu.quantize = false;
  const SimResult instant = run_ok(o);
  o.interval_mean = true;
  const SimResult mean = run_ok(o);
  LONGS_EQUAL(instant.imu.size(), mean.imu.size());
  const double g = jt::kStandardGravity_mps2;
  double max_err = 0.0, max_diff = 0.0, max_force = 0.0;
  for (std::size_t k = 1; k < mean.imu.size(); k += 7) {
    CHECK(instant.truth[k].time_ns == mean.truth[k].time_ns &&
          instant.truth[k].pos_global_m[2] == mean.truth[k].pos_global_m[2] &&
          instant.truth[k].rate_sensor_radps[0] == mean.truth[k].rate_sensor_radps[0]);
    const double t0 = static_cast<double>(mean.truth[k - 1].time_ns) * 1e-9;
    const double t1 = static_cast<double>(mean.truth[k].time_ns) * 1e-9;
    const int n = 2000;  // even
    Vec3d f = Vec3d::Zero(), w = Vec3d::Zero();
    for (int j = 0; j <= n; ++j) {
      const double c = (j == 0 || j == n) ? 1.0 : (j % 2 == 1 ? 4.0 : 2.0);
      const MotionState s = mean.motion->evaluate(t0 + (t1 - t0) * j / n);
      f += c * (jt::rotation_sensor_to_global(s.quat).transpose() *
                (s.accel_global_mps2 + Vec3d(0, 0, g)));
      w += c * s.rate_sensor_radps;
    }
    f /= 3.0 * n;
    w /= 3.0 * n;
    for (int i = 0; i < 3; ++i) {
      max_err = std::max({max_err, std::abs(mean.imu[k].accel_sensor_mps2[i] - f(i)),
                          std::abs(mean.imu[k].rate_sensor_radps[i] - w(i))});
      max_diff =
          std::max(max_diff, std::abs(static_cast<double>(mean.imu[k].accel_sensor_mps2[i]) -
                                      static_cast<double>(instant.imu[k].accel_sensor_mps2[i])));
      max_force = std::max(max_force, std::abs(f(i)));
    }
  }
  CHECK_TEXT(max_err < 1e-4, ("interval mean off by " + std::to_string(max_err)).c_str());
  // the instants differ by far more than that at 100 Hz (the cube turns by radians per second)
  CHECK_TEXT(max_diff > 0.05, ("instant vs mean only " + std::to_string(max_diff)).c_str());
  CHECK(max_force > 1.0);
}

TEST(SimSampling, SaturationFlagsExactlyWhereTheTrueReadingIsOutOfRange) {
  SimOptions o;
  o.motion = "jump";
  o.imu.accel_range_g = 2.0;    // the landing reads about 6 g on z
  o.imu.gyro_range_dps = 60.0;  // the pitch rates reach about 125 dps on y
  o.imu.noise_scale = 0.0;      // the reading is then the true reading
  o.imu.errors = given_errors();
  const SimResult r = run_ok(o);
  const double lsb_a = 2.0 * jt::kStandardGravity_mps2 / 32768.0,
               lsb_w = 60.0 * jt::kDegToRad / 32768.0;
  DOUBLES_EQUAL(lsb_a, r.accel_lsb_mps2, 1e-18);
  DOUBLES_EQUAL(lsb_w, r.gyro_lsb_radps, 1e-18);
  const jt::SensorErrors e = given_errors();
  int saturated_a = 0, saturated_w = 0;
  for (std::size_t k = 0; k < r.imu.size(); ++k) {
    const auto& t = r.truth[k];
    const Vec3d f = jt::rotation_sensor_to_global(quat(t)).transpose() *
                    (acc(t) + Vec3d(0, 0, jt::kStandardGravity_mps2));
    for (int i = 0; i < 3; ++i) {
      const double true_a = e.scale_accel[i] * f(i) + e.bias_accel_mps2[i];
      const double true_w = e.scale_rate[i] * t.rate_sensor_radps[i] + e.bias_rate_radps[i];
      // Out of range: beyond the codes -32768 .. 32767 after rounding.
      const bool out_a = true_a >= 32767.5 * lsb_a || true_a < -32768.5 * lsb_a;
      const bool out_w = true_w >= 32767.5 * lsb_w || true_w < -32768.5 * lsb_w;
      const bool flag_a = (r.imu[k].flags & (jt::kFlagSaturatedAccelX << i)) != 0;
      const bool flag_w = (r.imu[k].flags & (jt::kFlagSaturatedRateX << i)) != 0;
      CHECK(out_a == flag_a);
      CHECK(out_w == flag_w);
      if (flag_a) {
        ++saturated_a;
        const float clip = static_cast<float>((true_a > 0 ? 32767.0 : -32768.0) * lsb_a);
        CHECK(r.imu[k].accel_sensor_mps2[i] == clip);
      }
      if (flag_w) {
        ++saturated_w;
        const float clip = static_cast<float>((true_w > 0 ? 32767.0 : -32768.0) * lsb_w);
        CHECK(r.imu[k].rate_sensor_radps[i] == clip);
      }
    }
    CHECK((r.imu[k].flags & ~jt::kFlagSaturatedAny) == 0);
  }
  CHECK(saturated_a > 50);  // every landing clips
  CHECK(saturated_w > 50);
}

TEST(SimSampling, ReadingsAreMultiplesOfTheLsb) {
  SimOptions o;
  o.motion = "cube";
  o.sensor = "icm42688";
  o.rate_hz = 250.0;
  const SimResult r = run_ok(o);
  const double lsb_a = 16.0 * jt::kStandardGravity_mps2 / 32768.0,
               lsb_w = 2000.0 * jt::kDegToRad / 32768.0;
  DOUBLES_EQUAL(lsb_a, r.accel_lsb_mps2, 1e-18);
  DOUBLES_EQUAL(lsb_w, r.gyro_lsb_radps, 1e-18);
  for (const auto& x : r.imu) {
    for (int i = 0; i < 3; ++i) {
      // The float nearest an integer number of LSB (float keeps 24 bits: every 16-bit code).
      const double na = std::round(x.accel_sensor_mps2[i] / lsb_a);
      const double nw = std::round(x.rate_sensor_radps[i] / lsb_w);
      CHECK(x.accel_sensor_mps2[i] == static_cast<float>(na * lsb_a));
      CHECK(x.rate_sensor_radps[i] == static_cast<float>(nw * lsb_w));
      CHECK(std::abs(na) <= 32768 && std::abs(nw) <= 32768);
    }
    CHECK(x.flags == 0);
  }
  // Without quantisation the readings are not on the grid.
  o.imu.quantize = false;
  const SimResult raw = run_ok(o);
  int off_grid = 0;
  for (const auto& x : raw.imu) {
    const double na = std::round(x.accel_sensor_mps2[0] / lsb_a);
    if (x.accel_sensor_mps2[0] != static_cast<float>(na * lsb_a)) ++off_grid;
  }
  CHECK(off_grid > static_cast<int>(raw.imu.size()) / 2);
}

TEST(SimSampling, DroppedSamplesAreFlaggedOnTheSampleAfterTheGap) {
  SimOptions o;
  o.motion = "cube";
  o.drop_probability = 0.02;
  const SimResult r = run_ok(o);
  const std::size_t total = static_cast<std::size_t>(std::llround(r.motion->duration_s() * 1000.0));
  LONGS_EQUAL(total, r.imu.size() + r.dropped_samples);
  // Binomial: expected 0.02 total, sd sqrt(0.02 * 0.98 / total).
  const double frac = static_cast<double>(r.dropped_samples) / static_cast<double>(total);
  DOUBLES_EQUAL(0.02, frac, 5.0 * std::sqrt(0.02 * 0.98 / static_cast<double>(total)));
  CHECK(r.truth.front().time_ns == 0);
  CHECK((r.imu.front().flags & jt::kFlagGapBefore) == 0);
  std::size_t gaps = 0, flagged = 0;
  for (std::size_t k = 1; k < r.imu.size(); ++k) {
    const std::int64_t dt = r.truth[k].time_ns - r.truth[k - 1].time_ns;
    const bool gap = dt > 1500000;
    const bool flag = (r.imu[k].flags & jt::kFlagGapBefore) != 0;
    CHECK(gap == flag);
    CHECK(r.imu[k].time_ns == r.truth[k].time_ns);  // no jitter configured
    if (gap) ++gaps;
    if (flag) ++flagged;
  }
  CHECK(gaps > 0);
  LONGS_EQUAL(gaps, flagged);
}

TEST(SimSampling, DropsDoNotChangeTheKeptSamples) {
  SimOptions o;
  o.motion = "jump";
  const SimResult full = run_ok(o);
  o.drop_probability = 0.1;
  const SimResult dropped = run_ok(o);
  std::size_t j = 0;
  for (std::size_t k = 0; k < dropped.imu.size(); ++k) {
    while (full.imu[j].time_ns != dropped.imu[k].time_ns) ++j;
    for (int i = 0; i < 3; ++i) {
      CHECK(full.imu[j].accel_sensor_mps2[i] == dropped.imu[k].accel_sensor_mps2[i]);
      CHECK(full.imu[j].rate_sensor_radps[i] == dropped.imu[k].rate_sensor_radps[i]);
    }
  }
}

TEST(SimSampling, TimestampJitterHasTheConfiguredSigmaAndStaysIncreasing) {
  SimOptions o;
  o.motion = "static";
  o.still.duration_s = 50.0;
  o.timestamp_jitter_s = 20e-6;
  const SimResult r = run_ok(o);
  double s2 = 0.0;
  for (std::size_t k = 0; k < r.imu.size(); ++k) {
    CHECK(r.truth[k].time_ns == static_cast<std::int64_t>(k) * 1000000);  // true instants
    if (k > 0) CHECK(r.imu[k].time_ns > r.imu[k - 1].time_ns);
    const double e = static_cast<double>(r.imu[k].time_ns - r.truth[k].time_ns) * 1e-9;
    s2 += e * e;
  }
  DOUBLES_EQUAL(20e-6, std::sqrt(s2 / static_cast<double>(r.imu.size())), 0.05 * 20e-6);
}

TEST(SimSampling, SampleTimesTemperatureAndBiasHistory) {
  SimOptions o;
  o.motion = "static";
  o.still.duration_s = 2.0;
  o.rate_hz = 400.0;
  o.temperature_c = 31.5;
  o.imu.accel_bias_walk_mps2_per_sqrts = 0.01;
  const SimResult r = run_ok(o);
  LONGS_EQUAL(800, r.imu.size());
  LONGS_EQUAL(800, r.bias_history.size());
  for (std::size_t k = 0; k < r.imu.size(); ++k) {
    CHECK(r.imu[k].time_ns == static_cast<std::int64_t>(k) * 2500000);
    CHECK(r.imu[k].has_temperature);
    DOUBLES_EQUAL(31.5, r.imu[k].temperature_c, 1e-6);
  }
  for (int i = 0; i < 3; ++i) {
    DOUBLES_EQUAL(r.errors.bias_accel_mps2[i], r.bias_history.front().bias_accel_mps2[i], 0.0);
    CHECK(r.bias_history.back().bias_accel_mps2[i] != r.errors.bias_accel_mps2[i]);
    CHECK(r.bias_history.back().bias_rate_radps[i] == r.errors.bias_rate_radps[i]);
  }
  o.imu.accel_bias_walk_mps2_per_sqrts = 0.0;
  CHECK(run_ok(o).bias_history.empty());
}
