// Issue 5, "the seed's result and ours, side by side" (docs/seed-vs-calibrated.md): on `sim cube`
// with the default MPU-6050 profile (biases and sensitivities drawn from the seed's P0), three
// runs against the simulator's truth:
//   (a) the original derivation as printed (apply_original_derivation: printed F12, F21, H11/H13,
//       the seed's x0/P0, no calibration),
//   (b) our corrected model, uncalibrated (the defaults),
//   (c) our model calibrated from the recording's own static poses (`filter --calibrate`).
// Each run is the use cases of `jumptrack sim`, `filter` and `eval` (use_cases.hpp) on files.
// (a) must end with wrong sensitivities or biases, (c) must meet the targets; (b) is
// reported whichever way it goes.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/core/model.hpp"
#include "jumptrack/core/constants.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

struct Outcome {
  double bias_accel_error_mps2 = 0;  ///< worst axis, final filtered state
  double bias_rate_error_dps = 0;
  double scale_error = 0;          ///< worst axis, as a fraction (0.002 = 0.2 %)
  double orientation_rms_deg = 0;  ///< smoothed trajectory (filtered where smoothing was rejected)
  double position_rms_m = 0;
  std::size_t rejected_segments = 0, segments = 0;
};

/// `jumptrack filter` of `recording` as `request` sets it up (config, --original-derivation,
/// --calibrate), then `jumptrack eval`: the use cases (use_cases.hpp).
Outcome filter_and_evaluate(const std::string& recording, FilterRequest request) {
  request.in = recording;
  request.out = recording + ".filtered.db";
  request.overwrite = true;
  auto filtered = filter_recording(request);
  CHECK_TEXT(filtered.ok(), filtered.ok() ? "" : filtered.message().c_str());
  EvalRequest eval;
  eval.in = request.out;
  auto evaluated = evaluate_recording(eval);
  std::remove(request.out.c_str());
  CHECK_TEXT(evaluated.ok(), evaluated.ok() ? "" : evaluated.message().c_str());
  CHECK(evaluated.value().smoothed.has_value());
  Outcome r;
  for (const auto& e : evaluated.value().filtered.sensor_errors) {
    const double err = std::abs(e.error);
    if (e.name.rfind("bias_accel", 0) == 0)
      r.bias_accel_error_mps2 = std::max(r.bias_accel_error_mps2, err);
    if (e.name.rfind("bias_rate", 0) == 0)
      r.bias_rate_error_dps = std::max(r.bias_rate_error_dps, err / kDegToRad);
    if (e.name.rfind("scale_accel", 0) == 0) r.scale_error = std::max(r.scale_error, err);
  }
  r.orientation_rms_deg = evaluated.value().smoothed->orientation_rms_deg;
  r.position_rms_m = evaluated.value().smoothed->position_rms_m;
  r.rejected_segments = filtered.value().summary.rejected_segments;
  r.segments = filtered.value().summary.segments;
  return r;
}

std::string describe(const char* name, std::uint64_t seed, const Outcome& r) {
  char b[300];
  std::snprintf(
      b, sizeof b,
      "seed %llu %-26s worst b_a error %.4f m/s^2, b_w error %.4f deg/s, s_a error %.3f %%; "
      "smoothed orientation RMS %.3f deg, position RMS %.4f m; %zu of %zu segments rejected",
      static_cast<unsigned long long>(seed), name, r.bias_accel_error_mps2, r.bias_rate_error_dps,
      100.0 * r.scale_error, r.orientation_rms_deg, r.position_rms_m, r.rejected_segments,
      r.segments);
  return b;
}

}  // namespace

TEST_GROUP(SeedVsCalibrated){};

TEST(SeedVsCalibrated, OriginalDerivationFailsCalibratedConverges) {
  for (std::uint64_t seed : {1u, 2u}) {
    // `jumptrack sim cube --seed N` (MPU-6050: b_a, b_w, s_a drawn from the seed's P0)
    SimRequest sim;
    sim.config.sim.motion = "cube";
    sim.config.sim.seed = seed;
    sim.out = (std::filesystem::temp_directory_path() /
               ("jt_seed_vs_calibrated_" + std::to_string(::getpid()) + ".db"))
                  .string();
    sim.overwrite = true;
    auto simulated = simulate_recording(sim);
    CHECK_TEXT(simulated.ok(), simulated.ok() ? "" : simulated.message().c_str());

    // (a) the original derivation: filter --original-derivation
    FilterRequest original;
    original.original_derivation = true;
    const Outcome a = filter_and_evaluate(sim.out, original);
    UT_PRINT(describe("(a) original derivation:", seed, a).c_str());

    // (b) ours, uncalibrated: reported, not asserted
    const Outcome b = filter_and_evaluate(sim.out, FilterRequest());
    UT_PRINT(describe("(b) corrected, uncalib.:", seed, b).c_str());

    // (c) ours, calibrated from the recording: filter --calibrate
    FilterRequest calibrated;
    calibrated.calibrate = true;
    const Outcome c = filter_and_evaluate(sim.out, calibrated);
    std::remove(sim.out.c_str());
    UT_PRINT(describe("(c) corrected, calibrated:", seed, c).c_str());

    // (a) ends with sensor errors far outside what the calibrated run reaches: a sensitivity
    // wrong by more than 10x the 0.2 % target or an accelerometer bias by more than 10x 0.01 m/s^2
    const std::string msg_a = describe("(a)", seed, a);
    CHECK_TEXT(a.scale_error > 0.02 || a.bias_accel_error_mps2 > 0.1, msg_a.c_str());

    // (c) meets issue 5's targets
    const std::string msg_c = describe("(c)", seed, c);
    CHECK_TEXT(c.bias_accel_error_mps2 <= 0.01, msg_c.c_str());
    CHECK_TEXT(c.bias_rate_error_dps <= 0.02, msg_c.c_str());
    CHECK_TEXT(c.scale_error <= 0.002, msg_c.c_str());
    CHECK_TEXT(c.orientation_rms_deg <= 0.3, msg_c.c_str());
    CHECK_TEXT(c.position_rms_m <= 0.01, msg_c.c_str());
    LONGS_EQUAL(0, c.rejected_segments);
  }
}

// apply_original_derivation sets exactly the seed's setup: printed Jacobians, x0/P0 of the
// seed (equal to the InitialState defaults), and no initialisation from the first rest.
TEST(SeedVsCalibrated, OriginalDerivationConfiguration) {
  AppConfig c;
  c.filter.initial.bias_accel_mps2.value[0] = 0.5;  // a calibration applied before is undone
  apply_original_derivation(c);
  CHECK(c.filter.variant == ModelVariant::kOriginalDerivation);
  CHECK_FALSE(c.init.align_from_rest);
  CHECK_FALSE(c.init.gyro_bias_from_first_rest);
  model::StateVec<double> seed_x0, x0;
  model::StateMat<double> seed_P0, P0;
  model::initial_state<double>(InitialState(), seed_x0, seed_P0);
  model::initial_state<double>(c.filter.initial, x0, P0);
  CHECK(x0 == seed_x0);
  CHECK(P0 == seed_P0);
  DOUBLES_EQUAL(0.8, c.filter.initial.bias_accel_mps2.sigma[2], 0.0);  // the seed's gamma
  DOUBLES_EQUAL(0.03, c.filter.initial.scale_accel.sigma[0], 0.0);     // kappa
  CHECK(AppConfig().filter.variant == ModelVariant::kCorrected);
}
