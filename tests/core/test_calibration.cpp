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

#include "jumptrack/analysis/calibration.hpp"
#include "jumptrack/host_sim/pose_sequence.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/core/constants.hpp"
#include "shared_data.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::calib;

namespace {

// Targets of issue 5.
constexpr double kMaxBiasAccel_mps2 = 0.01;
constexpr double kMaxBiasRate_radps = 0.02 * kDegToRad;
constexpr double kMaxScale = 0.002;
constexpr double kMaxSigmas = 4.0;

sim::SimResult cube(std::uint64_t seed) {
  sim::SimOptions o;
  o.motion = "cube";
  o.seed = seed;
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok(), s.message().c_str());
  return s.value();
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
void check_against_truth(const CalibrationResult& r, const SensorErrors& truth,
                         const std::string& what) {
  for (int p = 0; p < kParamCount; ++p) {
    if (!r.estimated[static_cast<std::size_t>(p)]) continue;
    const double est = truth_of(r.errors, p), tru = truth_of(truth, p);
    const double err = est - tru, sigma = r.sigma[static_cast<std::size_t>(p)];
    char line[240];
    std::snprintf(line, sizeof line,
                  "%s %-26s est %+.6f truth %+.6f err %+.2e sigma %.2e (%.1f sigma)", what.c_str(),
                  param_name(p), est, tru, err, sigma, std::abs(err) / sigma);
    UT_PRINT(line);
    CHECK_TEXT(std::abs(err) <= limit_of(p), line);
    CHECK_TEXT(sigma > 0.0 && std::abs(err) <= kMaxSigmas * sigma, line);
  }
}

// A simulated person: +z up for 3 s, then each target up direction in turn (1.5 s turn, hold_s
// still). Returns the samples; `errors` receives the truth.
std::vector<jt::ImuSample> hold_poses(const std::vector<Eigen::Vector3d>& ups, std::uint64_t seed,
                                      double misalignment_sigma_rad, SensorErrors& errors,
                                      double hold_s = 3.0) {
  sim::PoseSequenceOptions o;
  o.seed = seed;
  o.imu.misalignment_sigma_rad = misalignment_sigma_rad;
  auto src = sim::PoseSequenceSource::create(o);
  CHECK_TEXT(src.ok(), src.message().c_str());
  std::vector<jt::ImuSample> imu;
  auto run = [&](double s) {
    const long n = std::lround(s * 1000.0);
    for (long k = 0; k < n; ++k) imu.push_back(src.value()->next());
  };
  run(3.0);
  for (const auto& up : ups) {
    src.value()->turn_to(up);
    run(1.5 + hold_s);
  }
  errors = src.value()->errors();
  return imu;
}

std::vector<Eigen::Vector3d> six_faces_without(int axis, int sign) {
  std::vector<Eigen::Vector3d> ups;
  for (const Face& f : all_faces()) {
    if (f.axis == axis && f.sign == sign) continue;
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    u(f.axis) = f.sign;
    ups.push_back(u);
  }
  return ups;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

}  // namespace

TEST_GROUP(Calibration){};

TEST(Calibration, RecoversSimulatorErrorsOnCube) {
  for (std::uint64_t seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    const sim::SimResult s = cube(seed);
    CalibrationOptions o;
    auto r = calibrate(s.imu, o);
    CHECK_TEXT(r.ok(), r.message().c_str());
    // Seven rests: +z, then the six tips (+y, -x, -z, -y, +x, +z up): every face once.
    LONGS_EQUAL(7, r.value().poses);
    LONGS_EQUAL(6, static_cast<long>(r.value().observability.faces_seen.size()));
    CHECK(r.value().observability.faces_missing.empty());
    UT_PRINT(("residual RMS " + std::to_string(r.value().residual_rms_mps2) + " m/s^2").c_str());
    CHECK(r.value().residual_rms_mps2 < 0.005);
    check_against_truth(r.value(), s.errors, "seed " + std::to_string(seed));
    CHECK(!r.value().estimated[kMisalignYZ]);
    CHECK(r.value().has_temperature);
    DOUBLES_EQUAL(25.0, r.value().temperature_c, 1e-6);
  }
}

TEST(Calibration, MissingFaceFailsNamingTheFace) {
  SensorErrors truth;
  const auto imu = hold_poses(six_faces_without(1, -1), 7, 0.0, truth);
  auto r = calibrate(imu, CalibrationOptions());
  CHECK(!r.ok());
  UT_PRINT(r.message().c_str());
  CHECK_TEXT(
      contains(
          r.message(),
          "no pose with -y up (+y face down); turn the sensor so that its +y face points down"),
      r.message().c_str());
  CHECK_TEXT(contains(r.message(), "_accel_y"), r.message().c_str());
  CHECK_TEXT(!contains(r.message(), "_accel_x") && !contains(r.message(), "_accel_z"),
             r.message().c_str());
}

TEST(Calibration, ObservableOnlyFitsTheRestAndReportsTheMissing) {
  SensorErrors truth;
  const auto imu = hold_poses(six_faces_without(1, -1), 7, 0.0, truth);
  CalibrationOptions o;
  o.observable_only = true;
  auto r = calibrate(imu, o);
  CHECK_TEXT(r.ok(), r.message().c_str());
  // One of b_y, s_y cannot be told apart from the other with +y only: exactly one is held.
  LONGS_EQUAL(1, static_cast<long>(r.value().observability.unobservable.size()));
  const int held = r.value().observability.unobservable[0];
  CHECK(held == kBiasAccelY || held == kScaleAccelY);
  CHECK(!r.value().estimated[static_cast<std::size_t>(held)]);
  DOUBLES_EQUAL(0.0, r.value().sigma[static_cast<std::size_t>(held)], 0.0);
  DOUBLES_EQUAL(held == kScaleAccelY ? 1.0 : 0.0, truth_of(r.value().errors, held), 0.0);
  // The x and z parameters and the gyro bias are as good as with all faces.
  CalibrationResult xz = r.value();
  for (int p : {kBiasAccelY, kScaleAccelY}) xz.estimated[static_cast<std::size_t>(p)] = false;
  check_against_truth(xz, truth, "observable-only");
}

TEST(Calibration, MisalignmentNeedsTiltedPoses) {
  SensorErrors truth;
  const auto faces = hold_poses(six_faces_without(-1, 0), 8, 0.005, truth);
  CalibrationOptions o;
  o.fit_misalignment = true;
  auto r = calibrate(faces, o);
  CHECK(!r.ok());
  UT_PRINT(r.message().c_str());
  CHECK_TEXT(contains(r.message(), "misalignment_accel_yz_rad") &&
                 contains(r.message(), "tilt the sensor by about 45 deg"),
             r.message().c_str());
}

TEST(Calibration, RecoversMisalignmentFromTwelveEdgePoses) {
  std::vector<Eigen::Vector3d> ups = six_faces_without(-1, 0);
  for (int a = 0; a < 3; ++a)  // the 12 edges: halfway between two faces
    for (int sa : {1, -1})
      for (int sb : {1, -1}) {
        Eigen::Vector3d u = Eigen::Vector3d::Zero();
        u(a) = sa;
        u((a + 1) % 3) = sb;
        ups.push_back(u);
      }
  SensorErrors truth;
  const auto imu = hold_poses(ups, 9, 0.005, truth);
  CalibrationOptions o;
  o.fit_misalignment = true;
  auto r = calibrate(imu, o);
  CHECK_TEXT(r.ok(), r.message().c_str());
  LONGS_EQUAL(19, r.value().poses);
  check_against_truth(r.value(), truth, "18 poses + start");
  // Without the misalignment in the model the same poses leave a residual well above the noise.
  auto plain = calibrate(imu, CalibrationOptions());
  CHECK_TEXT(plain.ok(), plain.message().c_str());
  const std::string msg = "residual with misalignment " +
                          std::to_string(r.value().residual_rms_mps2) + ", without " +
                          std::to_string(plain.value().residual_rms_mps2);
  UT_PRINT(msg.c_str());
  CHECK_TEXT(plain.value().residual_rms_mps2 > 5.0 * r.value().residual_rms_mps2, msg.c_str());
}

TEST(Calibration, NoStaticIntervalIsAClearError) {
  SensorErrors truth;
  auto imu = hold_poses({}, 1, 0.0, truth, 0.0);
  imu.resize(500);  // 0.5 s: shorter than the minimum rest
  auto r = calibrate(imu, CalibrationOptions());
  CHECK(!r.ok());
  CHECK_TEXT(contains(r.message(), "no static interval of at least 1 s"), r.message().c_str());
}

// ---- Real recordings (../shared/data). A small CSV reader local to this test; the importers
// are another issue's work.
namespace {

std::string data_dir() { return jt::test::shared_data_dir(); }

// Rows of numbers after a header line (when `header`); empty when the file cannot be read.
std::vector<std::vector<double>> read_csv(const std::string& path, bool header, char sep) {
  std::vector<std::vector<double>> rows;
  std::ifstream in(path);
  std::string line;
  if (header) std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::string cell;
    std::istringstream ls(line);
    while (std::getline(ls, cell, sep)) row.push_back(std::strtod(cell.c_str(), nullptr));
    if (!row.empty()) rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_GROUP(CalibrationRealData){};

// imu_tk Xsens MTi, raw counts. Converted with a nominal of our own (mid-scale 32768 as zero, the
// count norm of the first 40 s as 1 g: about 9 % off the factory scale; the gyro with the imu_tk
// example's 1/6258 rad/s per count, 30 % off), then calibrated; the fitted scale in counts per
// m/s^2 is (nominal counts per m/s^2) * s_a.
TEST(CalibrationRealData, XsensMultipositionMatchesFactoryScale) {
  const std::string path =
      data_dir() + "/imu_tk_xsens_multiposition/xsens_mti_multiposition_raw_counts.csv";
  if (!jt::test::need_shared_data(path)) return;
  const auto rows = read_csv(path, true, ',');
  LONGS_EQUAL(51175, static_cast<long>(rows.size()));
  const double g = 9.81744;  // the authors' local gravity (README)
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  int n_first = 0;
  for (const auto& r : rows)
    if (r[0] < 40.0) {
      first += Eigen::Vector3d(r[1], r[2], r[3]) - Eigen::Vector3d::Constant(32768.0);
      ++n_first;
    }
  const double counts_per_mps2 = (first / n_first).norm() / g;
  std::vector<jt::ImuSample> imu;
  for (const auto& r : rows) {
    jt::ImuSample s;
    s.time_ns = std::llround(r[0] * 1e9);
    for (int i = 0; i < 3; ++i) {
      s.accel_sensor_mps2[i] =
          static_cast<float>((r[static_cast<std::size_t>(1 + i)] - 32768.0) / counts_per_mps2);
      s.rate_sensor_radps[i] =
          static_cast<float>((r[static_cast<std::size_t>(4 + i)] - 32768.0) / 6258.0);
    }
    imu.push_back(s);
  }
  CalibrationOptions o;
  o.gravity_mps2 = g;
  o.fit_misalignment = true;
  auto r = calibrate(imu, o);
  CHECK_TEXT(r.ok(), r.message().c_str());
  const double factory[3] = {415.0, 413.0, 415.0};
  char line[300];
  std::snprintf(
      line, sizeof line,
      "xsens: %d poses, %d faces seen, residual RMS %.5f m/s^2 (target 0.01), condition %.3g",
      r.value().poses, static_cast<int>(r.value().observability.faces_seen.size()),
      r.value().residual_rms_mps2, r.value().observability.condition);
  UT_PRINT(line);
  CHECK(r.value().poses >= 30);
  CHECK_TEXT(r.value().residual_rms_mps2 <= 0.01, line);
  for (int i = 0; i < 3; ++i) {
    const double scale = counts_per_mps2 * r.value().errors.scale_accel[i];
    const double offset = 32768.0 + counts_per_mps2 * r.value().errors.bias_accel_mps2[i];
    std::snprintf(
        line, sizeof line,
        "xsens axis %c: scale %.2f counts/(m/s^2) (factory %.0f, %+.2f %%), offset %.1f counts, "
        "misalignment %s %+.4f rad",
        "xyz"[i], scale, factory[i], 100.0 * (scale / factory[i] - 1.0), offset,
        param_name(kMisalignYZ + i), r.value().errors.misalignment_accel_rad[i]);
    UT_PRINT(line);
    // Issue 5: within 1 % of the factory scale (itself good to about 1 %).
    CHECK_TEXT(std::abs(scale / factory[i] - 1.0) <= 0.01, line);
    // The offsets of the authors' script (33123, 33276, 32360), to 10 counts (0.024 m/s^2).
    const double factory_offset[3] = {33123.0, 33276.0, 32360.0};
    CHECK_TEXT(std::abs(offset - factory_offset[i]) <= 10.0, line);
  }
}

// NCSU six faces: one short clip per face, each starting at rest with the named axis up. The
// initial rests (README) are combined into one six-pose calibration.
TEST(CalibrationRealData, NcsuSixFacesNamedAxisReadsPlusG) {
  struct Clip {
    const char* file;
    Face face;
    double rest_s;
  };
  const Clip clips[6] = {{"xplus", {0, 1}, 0.11}, {"xminus", {0, -1}, 1.23},
                         {"yplus", {1, 1}, 0.01}, {"yminus", {1, -1}, 0.38},
                         {"zplus", {2, 1}, 1.35}, {"zminus", {2, -1}, 2.40}};
  const double g = kStandardGravity_mps2;  // the files are in g; 1 g = 9.80665 m/s^2 by definition
  std::vector<StaticPose> poses;
  for (const Clip& c : clips) {
    const std::string path = data_dir() + "/ncsu_airbrakes_six_face/" + c.file + ".csv";
    if (!jt::test::need_shared_data(path)) return;
    const auto rows = read_csv(path, true, ',');
    CHECK(!rows.empty());
    StaticPose p;
    Eigen::Vector3d sa = Eigen::Vector3d::Zero(), sa2 = Eigen::Vector3d::Zero(),
                    sw = Eigen::Vector3d::Zero();
    for (const auto& r : rows) {
      if (r[1] > c.rest_s && p.samples > 0) break;
      const Eigen::Vector3d a = g * Eigen::Vector3d(r[2], r[3], r[4]);
      sa += a;
      sa2 += a.cwiseAbs2();
      sw += Eigen::Vector3d(r[5], r[6], r[7]);
      ++p.samples;
    }
    p.accel_mean_sensor_mps2 = sa / p.samples;
    p.rate_mean_sensor_radps = sw / p.samples;
    p.accel_std_mps2 =
        (sa2 / p.samples - p.accel_mean_sensor_mps2.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
    // Axis signs: the named axis reads about +g (README: |acc| at rest 0.980-1.000 g).
    bool within = false;
    const Face f = nearest_face(p.accel_mean_sensor_mps2, 10.0, within);
    char line[200];
    std::snprintf(line, sizeof line, "%s: %d samples, mean (%+.3f, %+.3f, %+.3f) m/s^2 -> %s",
                  c.file, p.samples, p.accel_mean_sensor_mps2(0), p.accel_mean_sensor_mps2(1),
                  p.accel_mean_sensor_mps2(2), f.label().c_str());
    UT_PRINT(line);
    CHECK_TEXT(within && f == c.face, line);
    DOUBLES_EQUAL(g, c.face.sign * p.accel_mean_sensor_mps2(c.face.axis), 0.03 * g);
    poses.push_back(p);
  }
  auto r = fit_calibration(poses, CalibrationOptions());
  CHECK_TEXT(r.ok(), r.message().c_str());
  CHECK(r.value().observability.faces_missing.empty());
  for (std::size_t k = 0; k < poses.size(); ++k)
    CHECK(r.value().pose_info[k].face == clips[k].face);
  for (int i = 0; i < 3; ++i) {
    char line[200];
    std::snprintf(line, sizeof line, "ncsu axis %c: bias %+.4f m/s^2, scale %.4f", "xyz"[i],
                  r.value().errors.bias_accel_mps2[i], r.value().errors.scale_accel[i]);
    UT_PRINT(line);
    // Six poses, six parameters: an exact fit. A plausible MEMS calibration: scale within 2 %,
    // bias within 0.3 m/s^2 (the README's 0.980-1.000 g at rest).
    CHECK_TEXT(std::abs(r.value().errors.scale_accel[i] - 1.0) < 0.02, line);
    CHECK_TEXT(std::abs(r.value().errors.bias_accel_mps2[i]) < 0.3, line);
  }
  CHECK(r.value().residual_rms_mps2 < 1e-6);
}
