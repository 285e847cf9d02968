// Calibration from static poses (issue 5). Expectations: the simulator's SensorErrors (ground
// truth) for simulated poses; the published factory calibration for the real imu_tk Xsens data;
// the named face for the NCSU six-face clips.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "jumptrack/core/calibration.hpp"
#include "jumptrack/host_sim/pose_sequence.hpp"
#include "jumptrack/host_sim/simulator.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::calib;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Targets of issue 5.
constexpr double kMaxBiasAccel_mps2 = 0.01;
constexpr double kMaxBiasRate_radps = 0.02 * kDeg;
constexpr double kMaxScale = 0.002;
constexpr double kMaxSigmas = 4.0;

sim::SimResult cube(std::uint64_t seed) {
  sim::SimOptions o;
  o.motion = "cube";
  o.seed = seed;
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok, s.message.c_str());
  return s.value;
}

double truth_of(const SensorErrors& e, int p) {
  if (p <= kBiasAccelZ) return e.bias_accel_mps2[p - kBiasAccelX];
  if (p <= kScaleAccelZ) return e.scale_accel[p - kScaleAccelX];
  if (p <= kMisalignXY) return e.misalignment_accel_rad[p - kMisalignYZ];
  return e.bias_rate_radps[p - kBiasRateX];
}

double limit_of(int p) {
  if (p <= kBiasAccelZ) return kMaxBiasAccel_mps2;
  if (p <= kScaleAccelZ) return kMaxScale;
  if (p <= kMisalignXY) return 0.5e-3;  // 0.5 mrad: ours, not the issue's
  return kMaxBiasRate_radps;
}

// Every estimated parameter within its target and within kMaxSigmas of its reported sigma.
void check_against_truth(const CalibrationResult& r, const SensorErrors& truth, const std::string& what) {
  for (int p = 0; p < kParamCount; ++p) {
    if (!r.estimated[static_cast<std::size_t>(p)]) continue;
    const double est = truth_of(r.errors, p), tru = truth_of(truth, p);
    const double err = est - tru, sigma = r.sigma[static_cast<std::size_t>(p)];
    char line[240];
    std::snprintf(line, sizeof line, "%s %-26s est %+.6f truth %+.6f err %+.2e sigma %.2e (%.1f sigma)", what.c_str(),
                  param_name(p), est, tru, err, sigma, std::abs(err) / sigma);
    UT_PRINT(line);
    CHECK_TEXT(std::abs(err) <= limit_of(p), line);
    CHECK_TEXT(sigma > 0.0 && std::abs(err) <= kMaxSigmas * sigma, line);
  }
}

}  // namespace

TEST_GROUP(Calibration){};

TEST(Calibration, RecoversSimulatorErrorsOnCube) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const sim::SimResult s = cube(seed);
    CalibrationOptions o;
    auto r = calibrate(s.imu, o);
    CHECK_TEXT(r.ok, r.message.c_str());
    // Seven rests: +z, then the six tips (+y, -x, -z, -y, +x, +z up): every face once.
    LONGS_EQUAL(7, r.value.poses);
    LONGS_EQUAL(6, static_cast<long>(r.value.observability.faces_seen.size()));
    CHECK(r.value.observability.faces_missing.empty());
    UT_PRINT(("residual RMS " + std::to_string(r.value.residual_rms_mps2) + " m/s^2").c_str());
    CHECK(r.value.residual_rms_mps2 < 0.005);
    check_against_truth(r.value, s.errors, "seed " + std::to_string(seed));
    CHECK(!r.value.estimated[kMisalignYZ]);
    CHECK(r.value.has_temperature);
    DOUBLES_EQUAL(25.0, r.value.temperature_c, 1e-6);
  }
}
