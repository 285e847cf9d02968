// Slower statistical checks (CTest label "long"): whiteness of the noise, the bias random
// walk's variance growth, the density model across output rates.
#include <cmath>

#include "sim_test_support.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>
#include "jumptrack/core/constants.hpp"

using namespace jt::sim;
using namespace jt::sim::test;

TEST_GROUP(SimStatisticsLong){};

TEST(SimStatisticsLong, NoiseIsWhite) {
  SimOptions o;
  o.motion = "static";
  o.still.duration_s = 1000.0;  // 1e6 samples
  o.imu.quantize = false;
  const SimResult r = run_ok(o);
  const double n = static_cast<double>(r.imu.size());
  for (int axis = 0; axis < 3; ++axis) {
    double mean = 0.0;
    for (const auto& x : r.imu) mean += x.accel_sensor_mps2[axis] / n;
    double c0 = 0.0, c1 = 0.0, c10 = 0.0;
    for (std::size_t k = 0; k < r.imu.size(); ++k) {
      const double d = r.imu[k].accel_sensor_mps2[axis] - mean;
      c0 += d * d;
      if (k >= 1) c1 += d * (r.imu[k - 1].accel_sensor_mps2[axis] - mean);
      if (k >= 10) c10 += d * (r.imu[k - 10].accel_sensor_mps2[axis] - mean);
    }
    // Autocorrelation of white noise: 0 with standard error 1/sqrt(n) = 1e-3.
    DOUBLES_EQUAL(0.0, c1 / c0, 5e-3);
    DOUBLES_EQUAL(0.0, c10 / c0, 5e-3);
  }
}

TEST(SimStatisticsLong, BiasRandomWalkVarianceGrowsLinearly) {
  const double walk_a = 0.02, walk_w = 0.002;  // per sqrt(s)
  const int runs_n = 500;
  double va = 0.0, vw = 0.0, span = 0.0;
  for (int k = 0; k < runs_n; ++k) {
    SimOptions o;
    o.motion = "static";
    o.still.duration_s = 10.0;
    o.rate_hz = 100.0;
    o.seed = 5000 + static_cast<std::uint64_t>(k);
    o.imu.accel_bias_walk_mps2_per_sqrts = walk_a;
    o.imu.gyro_bias_walk_radps_per_sqrts = walk_w;
    const SimResult r = run_ok(o);
    span = static_cast<double>(r.truth.back().time_ns - r.truth.front().time_ns) * 1e-9;
    const double da = r.bias_history.back().bias_accel_mps2[0] - r.errors.bias_accel_mps2[0];
    const double dw = r.bias_history.back().bias_rate_radps[2] - r.errors.bias_rate_radps[2];
    va += da * da / runs_n;
    vw += dw * dw / runs_n;
  }
  // Var(b(T) - b(0)) = walk^2 T; relative standard error sqrt(2 / 500) = 6 %.
  DOUBLES_EQUAL(walk_a * walk_a * span, va, 0.25 * walk_a * walk_a * span);
  DOUBLES_EQUAL(walk_w * walk_w * span, vw, 0.25 * walk_w * walk_w * span);
}

TEST(SimStatisticsLong, DensityModelAcrossRates) {
  for (double rate_hz : {100.0, 400.0, 2000.0, 8000.0}) {
    SimOptions o;
    o.motion = "static";
    o.sensor = "icm42688";
    o.rate_hz = rate_hz;
    o.still.duration_s = 200000.0 / rate_hz;
    o.imu.quantize = false;
    const SimResult r = run_ok(o);
    const double n = static_cast<double>(r.imu.size());
    double mean = 0.0, var = 0.0;
    for (const auto& x : r.imu) mean += x.rate_sensor_radps[1] / n;
    for (const auto& x : r.imu) {
      const double d = x.rate_sensor_radps[1] - mean;
      var += d * d / (n - 1);
    }
    const double expected = 0.0028 * jt::kDegToRad * std::sqrt(rate_hz / 2.0);
    DOUBLES_EQUAL(expected, std::sqrt(var), 0.02 * expected);
  }
}
