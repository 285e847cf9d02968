// The dataset metrics (dataset_metrics.hpp) against values computed by hand on small synthetic
// trajectories, and one end-to-end run per shared dataset (import, filter with
// configs/<dataset>.toml, evaluate), skipped when the shared data are absent (shared_data.hpp).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "jumptrack/app/config.hpp"
#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/datasets/import.hpp"
#include "jumptrack/core/constants.hpp"
#include "shared_data.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

Q4d yaw_quat(double yaw_rad) { return {std::cos(yaw_rad / 2), 0, 0, std::sin(yaw_rad / 2)}; }
Q4d tilt_x_quat(double rad) { return {std::cos(rad / 2), std::sin(rad / 2), 0, 0}; }

}  // namespace

TEST_GROUP(DatasetMetrics){};

TEST(DatasetMetrics, PyshoeArmseOfAConstantOffsetIsItsRmsOverXAndY) {
  // Truth walks +x; the estimate is the mirror image (y -> -y undoes it) of truth + (0.03, 0.04)
  // after the first sample, so the first positions differ only by the start.
  std::vector<P3> truth, est;
  for (int k = 0; k < 100; ++k) {
    const double x = 0.02 * k;  // reaches 0.8 m at k = 40
    truth.push_back({x + 5.0, 1.0, 0.2});
    const double ex = x + (k > 0 ? 0.03 : 0.0), ey = k > 0 ? 0.04 : 0.0;
    est.push_back({ex, -ey, 0.0});  // right-handed: y mirrored
  }
  const PyshoeArmse r = pyshoe_armse_2d(est, truth);
  LONGS_EQUAL(100, r.samples);
  // first sample >= 0.8 m from the start: k = 39 gives 0.78 + 0.03 = 0.81 (hypot with 0.04: 0.811)
  LONGS_EQUAL(39, r.align_index);
  // the rotation turns the estimate's (0.81, 0.04) onto the truth's (0.78, 0)
  DOUBLES_EQUAL(-std::atan2(0.04, 0.81), r.rotation_rad, 1e-12);
  // hand-computed: rotate each sample's (x + 0.03, 0.04) by that angle, error vs (x, 0)
  double sum = 0;
  for (int k = 1; k < 100; ++k) {
    const double x = 0.02 * k, c = std::cos(r.rotation_rad), s = std::sin(r.rotation_rad);
    const double ex = c * (x + 0.03) - s * 0.04 - x, ey = s * (x + 0.03) + c * 0.04;
    sum += std::sqrt((ex * ex + ey * ey) / 2);
  }
  DOUBLES_EQUAL(sum / 100, r.armse_m, 1e-12);
}

TEST(DatasetMetrics, PyshoeRotationRuleRemovesAHeadingOffsetExactly) {
  // The estimate is the truth rotated by 30 deg about z (and mirrored): ARMSE 0 after the rule.
  std::vector<P3> truth, est;
  const double a = 30.0 * kPi / 180.0;
  for (int k = 0; k < 200; ++k) {
    const double x = 0.01 * k, y = 0.3 * std::sin(0.05 * k);
    truth.push_back({x, y, 0.1});
    est.push_back(
        {std::cos(a) * x - std::sin(a) * y + 2.0, -(std::sin(a) * x + std::cos(a) * y) + 3.0, 0.0});
  }
  const PyshoeArmse r = pyshoe_armse_2d(est, truth);
  DOUBLES_EQUAL(0.0, r.armse_m, 1e-12);
  DOUBLES_EQUAL(-a, r.rotation_rad, 1e-12);
  // Without the mirror the same estimate is a reflection, which no rotation removes.
  const PyshoeArmse m = pyshoe_armse_2d(est, truth, false);
  CHECK(m.armse_m > 0.1);
}

TEST(DatasetMetrics, PyshoeFallsBackToSample300WhenTheEstimateStaysNear) {
  std::vector<P3> truth, est;
  for (int k = 0; k < 400; ++k) {
    truth.push_back({0.001 * k, 0, 0});
    est.push_back({0, 0.001 * k, 0});  // mirrored: -y; never 0.8 m away
  }
  const PyshoeArmse r = pyshoe_armse_2d(est, truth);
  LONGS_EQUAL(300, r.align_index);
  DOUBLES_EQUAL(kPi / 2, r.rotation_rad, 1e-12);  // (0, -0.3) onto (0.3, 0): +90 deg
  DOUBLES_EQUAL(0.0, r.armse_m, 1e-12);
}

TEST(DatasetMetrics, LoopClosureIsTheEndToStartDistance) {
  const LoopClosure r = loop_closure({{1, 2, 3}, {9, 9, 9}, {1 + 0.03, 2 - 0.04, 3 + 0.12}});
  DOUBLES_EQUAL(0.13, r.displacement_m, 1e-12);
  DOUBLES_EQUAL(0.05, r.horizontal_m, 1e-12);
  DOUBLES_EQUAL(0.12, r.vertical_m, 1e-12);
}

TEST(DatasetMetrics, BroadAnglesOfKnownErrorQuaternions) {
  // pure heading error of 10 deg: heading 10, inclination 0, total 10
  const Q4d h = broad_error_quat(yaw_quat(0.3 + 10 * kPi / 180), yaw_quat(0.3));
  DOUBLES_EQUAL(10.0, broad_heading_rad(h) * 180 / kPi, 1e-9);
  DOUBLES_EQUAL(0.0, broad_inclination_rad(h), 1e-7);
  DOUBLES_EQUAL(10.0, broad_total_rad(h) * 180 / kPi, 1e-9);
  // pure tilt error of 4 deg in the global frame: inclination 4, heading 0
  const Q4d q_opt = yaw_quat(1.0);
  Q4d q_est{};
  {
    const Q4d t = tilt_x_quat(4 * kPi / 180);  // q_est = t (x) q_opt
    q_est = {t[0] * q_opt[0] - t[3] * q_opt[3], t[1] * q_opt[0] + t[2] * q_opt[3],
             -t[1] * q_opt[3] + t[2] * q_opt[0], t[0] * q_opt[3] + t[3] * q_opt[0]};
  }
  const Q4d e = broad_error_quat(q_est, q_opt);
  DOUBLES_EQUAL(4.0, broad_inclination_rad(e) * 180 / kPi, 1e-9);
  DOUBLES_EQUAL(0.0, broad_heading_rad(e), 1e-12);
}

TEST(DatasetMetrics, BroadInclinationOnlyDuringMovementAndHeadingAlignedFromTheFirstRest) {
  // 100 rest samples, 100 moving with a 3 deg tilt error, 50 rest, NaN optical data in between;
  // the estimate's heading is off by 20 deg throughout and its position frame turned with it.
  std::vector<BroadSample> v;
  const double off = 20 * kPi / 180;
  for (int k = 0; k < 250; ++k) {
    BroadSample s;
    s.time_s = 0.01 * k;
    s.moving = k >= 100 && k < 200;
    const Q4d q_opt = yaw_quat(0.5);
    const double tilt = s.moving ? 3 * kPi / 180 : 0.0;
    const Q4d t = tilt_x_quat(tilt), z = yaw_quat(off);
    // q_est = z (x) t (x) q_opt: tilt error in the optical global frame, then the heading offset
    const Q4d tq{t[0] * q_opt[0] - t[3] * q_opt[3], t[1] * q_opt[0] + t[2] * q_opt[3],
                 -t[1] * q_opt[3] + t[2] * q_opt[0], t[0] * q_opt[3] + t[3] * q_opt[0]};
    s.q_est = {z[0] * tq[0] - z[3] * tq[3], z[0] * tq[1] - z[3] * tq[2],
               z[0] * tq[2] + z[3] * tq[1], z[0] * tq[3] + z[3] * tq[0]};
    s.q_opt = q_opt;
    const P3 p_opt{1.0 + (k >= 200 ? 0.5 : 0.0), 2.0, 0.3};
    s.p_opt = p_opt;
    // estimate: positions relative to (10, 10, 10) in a frame turned by off; 0.1 m more x at the
    // 2nd rest
    const double px = p_opt[0] - 1.0 + (k >= 200 ? 0.1 : 0.0), py = p_opt[1] - 2.0;
    s.p_est = {10 + std::cos(off) * px - std::sin(off) * py,
               10 + std::sin(off) * px + std::cos(off) * py, 10};
    if (k == 150) s.q_opt = {kNaNd, kNaNd, kNaNd, kNaNd};  // OMC dropout: not counted
    v.push_back(s);
  }
  const BroadErrors r = broad_errors(v);
  LONGS_EQUAL(99, r.movement_samples);
  DOUBLES_EQUAL(3.0, r.inclination_rmse_deg, 1e-9);
  DOUBLES_EQUAL(20.0, r.heading_offset_deg, 1e-9);
  DOUBLES_EQUAL(0.0, r.heading_rmse_deg, 1e-7);
  DOUBLES_EQUAL(3.0, r.total_rmse_deg, 1e-7);  // after the alignment only the tilt remains
  LONGS_EQUAL(2, r.rests.size());
  DOUBLES_EQUAL(0.0, r.rests[0].position_error_m, 1e-12);
  DOUBLES_EQUAL(0.1, r.rests[1].position_error_m, 1e-12);
  DOUBLES_EQUAL(2.0, r.rests[1].start_s, 1e-12);
}

TEST(DatasetMetrics, PublishedNumbersFromTheReadmes) {
  DOUBLES_EQUAL(0.107, published_pyshoe("2017-11-27-11-13-41")->value, 0);
  CHECK_FALSE(published_pyshoe("2099-01-01-00-00-00").has_value());
  DOUBLES_EQUAL(0.082, published_xio("short_walk")->value, 0);
  DOUBLES_EQUAL(
      1.56, published_broad_inclination("09_undisturbed_fast_rotation_with_breaks_B")->value, 0);
  DOUBLES_EQUAL(
      1.61, published_broad_inclination("14_undisturbed_slow_translation_with_breaks_B")->value, 0);
}

TEST(DatasetMetrics, NoReportForTheSimulator) {
  auto r = dataset_report({{"source", "sim"}}, {}, {rec::EstimateRow()}, std::nullopt);
  CHECK(r.ok());
  CHECK_FALSE(r.value().has_value());
}

// ---- End to end on the shared recordings -----------------------------------------------------

namespace {

/// Imports, filters with configs/<config>.toml (smoother on), evaluates and returns the dataset
/// report, as `jumptrack import`, `filter` and `eval` do;
/// nullopt (with a message) when the shared data are absent.
std::optional<DatasetReport> run_shared(rec::ImportFormat format,
                                        const std::vector<std::string>& rel_inputs,
                                        const std::string& config,
                                        const std::function<void(AppConfig&)>& tweak = nullptr,
                                        bool rest_from_truth = false) {
  const std::string data = jt::test::shared_data_dir();
  std::vector<std::string> inputs;
  for (const auto& r : rel_inputs) {
    if (!jt::test::need_shared_data(data + "/" + r)) return std::nullopt;
    inputs.push_back(data + "/" + r);
  }
  // The flow of `jumptrack import`, `filter --config configs/<config>.toml [--rest-from-truth]`
  // and `eval`: the use cases themselves, on files in a scratch folder.
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("jt_dataset_tests_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string imported = (dir / "imported.db").string(),
                    filtered = (dir / "filtered.db").string();
  ImportRequest import;
  import.format = rec::import_format_name(format);
  import.inputs = inputs;
  import.out = imported;
  import.overwrite = true;
  auto summary = import_recording(import);
  CHECK_TEXT(summary.ok(), summary.ok() ? "" : summary.message().c_str());
  auto cfg = load_config(std::string(JT_SOURCE_DIR) + "/configs/" + config + ".toml");
  CHECK_TEXT(cfg.ok(), cfg.ok() ? "" : cfg.message().c_str());
  FilterRequest filter;
  filter.in = imported;
  filter.out = filtered;
  filter.config = cfg.value();
  if (tweak) tweak(filter.config);
  filter.overwrite = true;
  filter.rest_from_truth = rest_from_truth;  // the dataset's own zero-velocity labels
  auto filtered_report = filter_recording(filter);
  CHECK_TEXT(filtered_report.ok(), filtered_report.ok() ? "" : filtered_report.message().c_str());
  EvalRequest eval;
  eval.in = filtered;
  auto report = evaluate_recording(eval);
  std::filesystem::remove_all(dir);
  CHECK_TEXT(report.ok(), report.ok() ? "" : report.message().c_str());
  CHECK(report.value().dataset.has_value());
  return report.value().dataset;
}

}  // namespace

TEST_GROUP(DatasetEndToEnd){};

TEST(DatasetEndToEnd, PyshoeWalkingTrialArmse) {
  auto r = run_shared(rec::ImportFormat::kPyshoe, {"pyshoe_vicon_foot/2017-12-15-18-00-13.csv"},
                      "pyshoe");
  if (!r) return;
  const DatasetMetric& m = r->metrics.at(0);
  STRCMP_EQUAL("armse_2d_m", m.key.c_str());
  CHECK(std::isfinite(m.filtered) && std::isfinite(m.smoothed));
  // regression guard: current value 0.033 m smoothed (published err_shoe_m 0.029)
  CHECK_TEXT(m.smoothed < 0.08, std::to_string(m.smoothed).c_str());
  DOUBLES_EQUAL(0.029, m.published, 0);
}

TEST(DatasetEndToEnd, PyshoeRunningTrialNeedsTheAdaptiveDetector) {
  // The running trial's stances have a SHOE statistic ~100x a walker's: with one fixed threshold
  // (1e7) it reached 4.2 m; the adaptive threshold of configs/pyshoe.toml finds them.
  auto r = run_shared(rec::ImportFormat::kPyshoe, {"pyshoe_vicon_foot/2017-11-27-11-13-41.csv"},
                      "pyshoe");
  if (!r) return;
  const DatasetMetric& m = r->metrics.at(0);
  // regression guard: current value 0.065 m smoothed (published err_shoe_m 0.107)
  CHECK_TEXT(std::isfinite(m.smoothed) && m.smoothed < 0.2, std::to_string(m.smoothed).c_str());
}

TEST(DatasetEndToEnd, XioShortWalkLoopClosure) {
  auto r = run_shared(rec::ImportFormat::kXio, {"xio_gait_tracking_ngimu/short_walk.csv"}, "xio");
  if (!r) return;
  const DatasetMetric& m = r->metrics.at(0);
  STRCMP_EQUAL("final_displacement_m", m.key.c_str());
  // regression guard: current value 0.066 m on x86-64, 0.065 m on aarch64 (x-io's own method:
  // 0.082 m, README); 0.049-0.092 m over the noise values of DatasetCounterfactuals (below).
  CHECK_TEXT(std::isfinite(m.smoothed) && m.smoothed < 0.12, std::to_string(m.smoothed).c_str());
}

TEST(DatasetEndToEnd, BroadSmoothedInclinationWithinOneDegree) {
  // Issue 6's BROAD target: smoothed inclination RMSE during movement <= 1.0 deg, one
  // configuration for both trials. It needs the calibrated-sensor P0 of configs/broad.toml (the
  // seed's P0 makes the divergence guard reject segments: DatasetCounterfactuals below). Current
  // values: 09 0.84 deg (0 of 4 rejected), 14 0.25 deg (0 of 5), filtered 0.88 / 0.37 deg.
  for (const char* trial : {"broad_omc/09_undisturbed_fast_rotation_with_breaks_B",
                            "broad_omc/14_undisturbed_slow_translation_with_breaks_B"}) {
    auto r = run_shared(rec::ImportFormat::kBroad, {trial}, "broad");
    if (!r) return;
    const DatasetMetric& m = r->metrics.at(0);
    STRCMP_EQUAL("inclination_rmse_deg", m.key.c_str());
    const std::string msg = std::string(trial) + ": filtered " + std::to_string(m.filtered) +
                            " deg, smoothed " + std::to_string(m.smoothed) + " deg, " +
                            std::to_string(r->rejected_segments) + " of " +
                            std::to_string(r->segments) + " segments rejected, " +
                            std::to_string(r->rests.size()) + " rests";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(std::isfinite(m.smoothed) && m.smoothed <= 1.0, msg.c_str());
    CHECK_TEXT(r->segments >= 4 && r->rejected_segments == 0,
               msg.c_str());                           // 4 movements, each smoothed
    CHECK_TEXT(m.smoothed < m.filtered, msg.c_str());  // the smoother does act
    if (std::string(trial).find("/14_") != std::string::npos) {
      // regression guard: current value 0.37 deg filtered (BROAD Mahony TAGP 1.61 deg)
      CHECK_TEXT(std::isfinite(m.filtered) && m.filtered < 1.2, msg.c_str());
      LONGS_EQUAL(5, r->rests.size());
    }
  }
}

// ---- What the shipped configurations' choices do: the same recordings with one choice undone.
// Claims about the physics of those choices, so the host pass runs them (label "long"): the
// sanitizers would run the code paths of the runs above again, and the board's arithmetic is
// PlatformAgreement's (issue 18, CI time: this was 100 s of the qemu pass and 70 s of asan's).
TEST_GROUP(DatasetCounterfactuals){};

TEST(DatasetCounterfactuals, XioShortWalkDoesNotHingeOnRounding) {
  // Before exact duplicate rows were skipped, a 0.25 % change of one noise value moved the
  // short walk's closure from 0.12 m to 2.3 m (aarch64's FMA alone: 2.1 m).
  auto r = run_shared(rec::ImportFormat::kXio, {"xio_gait_tracking_ngimu/short_walk.csv"}, "xio");
  if (!r) return;
  const DatasetMetric& m = r->metrics.at(0);
  for (const double factor : {0.9975, 1.0025}) {
    auto perturbed =
        run_shared(rec::ImportFormat::kXio, {"xio_gait_tracking_ngimu/short_walk.csv"}, "xio",
                   [factor](AppConfig& c) { c.filter.measurement.accel_xy_mps2 *= factor; });
    const double moved_m = std::abs(perturbed->metrics.at(0).smoothed - m.smoothed);
    CHECK_TEXT(moved_m < 0.05, (std::to_string(m.smoothed) + " -> " +
                                std::to_string(perturbed->metrics.at(0).smoothed))
                                   .c_str());
  }
}

namespace {
/// The seed's sensor-error P0 (an uncalibrated MPU-6050's) in place of configs/broad.toml's.
void seed_sensor_error_p0(AppConfig& c) {
  const InitialState seed;
  InitialState& init = c.filter.initial;
  for (int i = 0; i < 3; ++i) {  // the sensor errors' sigma only
    init.bias_accel_mps2.sigma[i] = seed.bias_accel_mps2.sigma[i];
    init.bias_rate_radps.sigma[i] = seed.bias_rate_radps.sigma[i];
    init.scale_accel.sigma[i] = seed.scale_accel.sigma[i];
  }
}

/// configs/broad.toml as before issue 17: without the motion aiding and with the seed's b_w walk.
void broad_before_issue_17(AppConfig& c) {
  c.filter.motion = MotionAiding();
  c.filter.process.bias_rate_walk_radps_per_sqrts = ProcessNoise().bias_rate_walk_radps_per_sqrts;
}
}  // namespace

TEST(DatasetCounterfactuals, BroadTrial09MeanRevertingAccelerationKeepsTilt) {
  // Long fast rotations with the seed's sensor-error P0: with its random-walk a_g (density 30,
  // no time constant) the accelerometer stops observing tilt during motion; the mean-reverting
  // a_g keeps it: 1.00 deg against 1.33 deg (BROAD Mahony TAGP 1.56 deg). With the calibrated
  // P0 of configs/broad.toml the difference almost vanishes (0.949 against 0.952 deg,
  // docs/accuracy.md): the walk of s_a and b_a was most of what the option compensated.
  // Without the motion aiding, which keeps tilt observable by itself (0.87 against 0.88 deg).
  const char* trial = "broad_omc/09_undisturbed_fast_rotation_with_breaks_B";
  auto unaided = [](AppConfig& c) {
    seed_sensor_error_p0(c);
    broad_before_issue_17(c);
  };
  auto r = run_shared(rec::ImportFormat::kBroad, {trial}, "broad", unaided);
  if (!r) return;
  auto walk = run_shared(rec::ImportFormat::kBroad, {trial}, "broad", [&](AppConfig& c) {
    unaided(c);
    c.filter.process.accel_walk_mps2_per_sqrts = 30.0;
    c.filter.process.accel_time_constant_s = 0.0;
  });
  const double mean_reverting = r->metrics.at(0).filtered,
               random_walk = walk->metrics.at(0).filtered;
  const std::string msg =
      std::to_string(mean_reverting) + " deg vs " + std::to_string(random_walk) + " deg";
  CHECK_TEXT(mean_reverting < r->metrics.at(0).published, msg.c_str());
  CHECK_TEXT(mean_reverting < 0.85 * random_walk, msg.c_str());
}

TEST(DatasetCounterfactuals, BroadWithTheSeedsP0TheGuardRejectsSegments) {
  // Why configs/broad.toml has the calibrated-sensor P0 (DatasetEndToEnd's target above): with
  // the seed's, and without issue 17's motion aiding, the filter walks s_a to 1.2-1.5 during the
  // first rest, the forward run turns inconsistent and the divergence guard rejects segments
  // (09: 4 of 5, smoothed = filtered = 1.004 deg). With the motion aiding, none of 09's is
  // rejected even under the seed's P0.
  for (const char* trial : {"broad_omc/09_undisturbed_fast_rotation_with_breaks_B",
                            "broad_omc/14_undisturbed_slow_translation_with_breaks_B"}) {
    auto seed = run_shared(rec::ImportFormat::kBroad, {trial}, "broad", [](AppConfig& c) {
      broad_before_issue_17(c);
      seed_sensor_error_p0(c);
    });
    if (!seed) return;
    const std::string msg = std::string(trial) + ": with the seed's P0 " +
                            std::to_string(seed->rejected_segments) + " of " +
                            std::to_string(seed->segments) + " rejected";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(seed->rejected_segments >= 2, msg.c_str());
  }
}

// ---- issue 16's PyShoe targets over the 21 shared trials (42 runs, ~15 s) --------------------
// The cross-validated numbers are tools/loocv_pyshoe.py's (tests/cli/loocv_test.sh, long); these
// hold the shipped configuration's in-sample numbers.

namespace {
// ../shared/data/pyshoe_vicon_foot/README.md "Trials here": the 21 shared trials.
const char* const kPyshoeTrials[] = {
    "2017-11-22-11-22-03", "2017-11-22-11-22-46", "2017-11-22-11-23-25", "2017-11-22-11-27-30",
    "2017-11-22-11-30-14", "2017-11-22-11-36-45", "2017-11-22-11-39-47", "2017-11-22-11-49-29",
    "2017-11-27-11-12-18", "2017-11-27-11-12-44", "2017-11-27-11-13-41", "2017-11-27-11-18-11",
    "2017-12-15-17-59-50", "2017-12-15-18-00-13", "2017-12-15-18-01-18", "2017-12-15-18-01-51",
    "2018-02-09-11-16-53", "2018-02-09-11-18-04", "2018-02-09-11-19-39", "2018-02-09-11-29-43",
    "2018-02-22-10-09-36"};

struct PyshoeMeans {
  double ours = 0.0, published = 0.0;
  int at_or_below = 0, above_twice = 0;  ///< trials with ours <= published, ours > 2 x published
};

/// Means of the smoothed 2-D ARMSE and of PyShoe's err_shoe_m; nullopt when the data are absent.
std::optional<PyshoeMeans> pyshoe_means(bool rest_from_truth) {
  PyshoeMeans m;
  for (const char* trial : kPyshoeTrials) {
    auto r =
        run_shared(rec::ImportFormat::kPyshoe, {std::string("pyshoe_vicon_foot/") + trial + ".csv"},
                   "pyshoe", nullptr, rest_from_truth);
    if (!r) return std::nullopt;
    const DatasetMetric& d = r->metrics.at(0);
    CHECK_TEXT(std::isfinite(d.published), trial);  // every shared trial has its err_shoe_m
    m.ours += d.smoothed;
    m.published += d.published;
    m.at_or_below += d.smoothed <= d.published ? 1 : 0;
    m.above_twice += d.smoothed > 2.0 * d.published ? 1 : 0;
  }
  const double n = static_cast<double>(std::size(kPyshoeTrials));
  m.ours /= n;
  m.published /= n;
  return m;
}

std::string text(const PyshoeMeans& m) {
  return std::to_string(m.ours) + " m vs published " + std::to_string(m.published) + " m, " +
         std::to_string(m.at_or_below) + "/21 at or below, " + std::to_string(m.above_twice) +
         " above 2x";
}
}  // namespace

// ---- issue 16: the board and the laptop agree (not long: the aarch64 pass runs it under qemu) --
TEST_GROUP(PlatformAgreement){};

TEST(PlatformAgreement, PyshoeMeanIsTheHostsWithinTwoPercent) {
  // The 21 trials' mean with configs/pyshoe.toml and our detector as x86-64 computes it
  // (DatasetTargets.PyshoeWithOurDetector prints it): aarch64's FMA contraction and NEON kernels
  // round differently, and the mean must not depend on that. Measured under qemu-aarch64:
  // 0.059089 m against 0.05897 (0.20 % off) before the gyroscope's clip; with it (sigma 1 rad/s
  // then) 0.052318 m against 0.052188 (0.25 %); with 1.4, 0.053866 m against 0.05378 (0.16 %).
  // x-io's short walk: XioShortWalkIsTheHostsWithinTenMillimetres (below).
  constexpr double kHostMean_m = 0.05378;
#if defined(__SANITIZE_ADDRESS__)
  // The 21 trials take minutes under ASan, and the sanitizers' build is x86-64's arithmetic.
  UT_PRINT("not run under the sanitizers (x86-64 arithmetic, minutes there)");
  return;
#endif
#if defined(__aarch64__) || defined(__arm__)
  constexpr double kTolerance = 0.02;  // issue 16's bound for the board
#else
  constexpr double kTolerance = 0.001;  // the constant is this platform's own value
#endif
  auto m = pyshoe_means(false);
  if (!m) return;
  UT_PRINT(text(*m).c_str());
  CHECK_TEXT(std::abs(m->ours - kHostMean_m) <= kTolerance * kHostMean_m, text(*m).c_str());
}

TEST(PlatformAgreement, XioShortWalkIsTheHostsWithinTenMillimetres) {
  // Issue 16's target for the board: x-io's short walk <= 82 mm (x-io's own result) on both and
  // within 10 mm of each other. Measured: 66.1 mm on x86-64, 64.6 mm under qemu-aarch64. Met with
  // configs/xio.toml as shipped, but not robustly: a 0.025 % change of one sigma moves either by
  // up to 44 mm, because this walk's forward filter amplifies rounding at the conditioning cap
  // (docs/accuracy.md#x-io-on-the-board). This holds the shipped configuration's agreement.
  constexpr double kHost_m = 0.0661;
  auto r = run_shared(rec::ImportFormat::kXio, {"xio_gait_tracking_ngimu/short_walk.csv"}, "xio");
  if (!r) return;
  const double got_m = r->metrics.at(0).smoothed;
  const std::string msg = std::to_string(got_m) + " m (host " + std::to_string(kHost_m) + " m)";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(got_m <= 0.082, msg.c_str());
#if defined(__aarch64__) || defined(__arm__)
  CHECK_TEXT(std::abs(got_m - kHost_m) <= 0.010, msg.c_str());
#else
  CHECK_TEXT(std::abs(got_m - kHost_m) <= 0.0005, msg.c_str());  // this platform's own value
#endif
}

TEST_GROUP(DatasetTargets){};

// ---- issue 17's BROAD targets over the 6 shared trials (7 runs, ~10 s; long: 4 min under qemu)

namespace {
// best_common_deg of broad_omc/published_6d.csv: the better of Madgwick and Mahony in 6D at
// BROAD's one common setting, recomputed with BROAD's code (its README).
std::map<std::string, double> broad_peers_6d() {
  std::map<std::string, double> peers;
  std::ifstream in(jt::test::shared_data_dir() + "/broad_omc/published_6d.csv");
  std::string line, header;
  std::getline(in, header);
  int col = -1, i = 0;
  std::stringstream hs(header);
  for (std::string f; std::getline(hs, f, ','); ++i)
    if (f == "best_common_deg") col = i;
  CHECK_TEXT(col > 0, "published_6d.csv: no best_common_deg column");
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::stringstream ls(line);
    for (std::string f; std::getline(ls, f, ',');) fields.push_back(f);
    if (static_cast<int>(fields.size()) > col) peers[fields[0]] = std::stod(fields[col]);
  }
  return peers;
}
}  // namespace

TEST(DatasetTargets, BroadEveryTrialAtOrBelowThe6dPeers) {
  // Issue 17: every shared trial's smoothed inclination RMSE during movement at or below the
  // better of Madgwick / Mahony 6D at one common setting, filtered at most 1.5x it, no segment
  // rejected on 02, 09, 14; one configuration (configs/broad.toml). Without [filter.motion] the
  // tapping and vibration trials are 10.3 and 8.2 deg (docs/accuracy.md).
  const std::string data = jt::test::shared_data_dir();
  if (!jt::test::need_shared_data(data + "/broad_omc/published_6d.csv")) return;
  const auto peers = broad_peers_6d();
  for (const char* trial :
       {"02_undisturbed_slow_rotation_B", "09_undisturbed_fast_rotation_with_breaks_B",
        "14_undisturbed_slow_translation_with_breaks_B", "24_disturbed_tapping_A",
        "27_disturbed_phone_vibration_B", "30_disturbed_stationary_magnet_C"}) {
    auto r = run_shared(rec::ImportFormat::kBroad, {std::string("broad_omc/") + trial}, "broad");
    if (!r) return;
    const DatasetMetric& m = r->metrics.at(0);
    STRCMP_EQUAL("inclination_rmse_deg", m.key.c_str());
    const double peer = peers.at(trial);
    const std::string msg = std::string(trial) + ": filtered " + std::to_string(m.filtered) +
                            " deg, smoothed " + std::to_string(m.smoothed) + " deg (peers " +
                            std::to_string(peer) + "), " + std::to_string(r->rejected_segments) +
                            " of " + std::to_string(r->segments) + " segments rejected";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(std::isfinite(m.smoothed) && m.smoothed <= peer, msg.c_str());
    CHECK_TEXT(m.filtered <= 1.5 * peer, msg.c_str());
    if (trial[0] == '0' || trial[0] == '1') CHECK_TEXT(r->rejected_segments == 0, msg.c_str());
  }
  // The aiding is what does it: without it the tapping trial is far off.
  auto off = run_shared(rec::ImportFormat::kBroad, {"broad_omc/24_disturbed_tapping_A"}, "broad",
                        [](AppConfig& c) { c.filter.motion = MotionAiding(); });
  const double off_deg = off->metrics.at(0).smoothed;
  CHECK_TEXT(off_deg > 5.0 * peers.at("24_disturbed_tapping_A"), std::to_string(off_deg).c_str());
}

TEST(DatasetTargets, PyshoeWithTheDatasetLabels) {
  // The filter-only comparison: PyShoe's own labels (zv_shoe_opt) as the rest detector.
  // Targets (issue 16) mean <= 0.055 m and >= 15 of 21 at or below PyShoe, both met with the
  // shipped configuration: 0.0523 m, 15/21 (0.0525 m and 15/21 before the gyroscope's clip,
  // 0.0606 m and 10/21 while the IMU rows were inflated by the conditioning cap and the ZUPT was
  // hard; cross-validated: tests/cli/loocv_test.sh).
  auto m = pyshoe_means(true);
  if (!m) return;
  UT_PRINT(text(*m).c_str());
  DOUBLES_EQUAL(0.058, m->published, 0.0005);  // the README's mean for the 21
  CHECK_TEXT(m->ours <= 0.0528, text(*m).c_str());
  CHECK_TEXT(m->at_or_below >= 15, text(*m).c_str());
}

TEST(DatasetTargets, PyshoeWithOurDetector) {
  // configs/pyshoe.toml in-sample (its threshold, cap, intensity floor, IMU and ZUPT sigmas are
  // chosen on these 21 trials; the clip and its sigma come from the readings): 0.0538 m (0.0590 m
  // before the gyroscope's clip, 0.0599 m before the intensity floor, 0.0669 m before the sigmas,
  // 0.1089 m before issue 16), 10/21 at or below PyShoe. Targets (issue 16): the cross-validated
  // mean <= 0.058 m, met (tests/cli/loocv_test.sh: 0.0574 m), and no trial above 2x PyShoe, not
  // met (1: 2018-02-09-11-16-53, whose labels call all of its 61 s rest). Held at today's level.
  auto m = pyshoe_means(false);
  if (!m) return;
  UT_PRINT(text(*m).c_str());
  CHECK_TEXT(m->ours < 0.0543, text(*m).c_str());
  CHECK_TEXT(m->above_twice <= 1, text(*m).c_str());
  CHECK_TEXT(m->at_or_below >= 10, text(*m).c_str());
}
