// Jump metrics against the simulator's truth (JumpEvent and the trajectory) at 100, 200 and
// 1000 Hz, heights 0.1 to 0.6 m, fixed seeds; `filter` writes the jump rows, `jumps` reads them.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

struct JumpRun {
  sim::SimResult sim;
  std::vector<rec::JumpRow> jumps;
};

JumpRun simulate_and_measure(double rate_hz, const std::vector<double>& heights, std::uint64_t seed,
                             bool calibrated, bool smoother = true) {
  sim::SimOptions o;
  o.motion = "jump";
  o.rate_hz = rate_hz;
  o.seed = seed;
  o.jump.heights_m = heights;
  o.jump.rest_s = 2.0;
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok(), s.message().c_str());
  JumpRun run{std::move(s.value()), {}};
  AppConfig config;
  config.smoother.enabled = smoother;
  if (calibrated) apply_known_sensor_errors(run.sim.errors, config.filter);
  JumpCollector collector(run.sim.imu, config, run.sim.gravity_mps2);
  Pipeline p(config);
  p.run(
      run.sim.imu, [&](const rec::EstimateRow& r) { collector.add_estimate(r); },
      [](const PipelineEvent&) {}, [&](const SmoothedSegment& seg) { collector.add_segment(seg); });
  run.jumps = collector.measure();
  return run;
}

struct Errors {
  std::vector<double> flight_s, h_flight_m, h_velocity_m, apex_m, v_to_mps, depth_m;
  void add(const rec::JumpRow& j, const sim::JumpEvent& t, double g) {
    const double flight = t.touchdown_s - t.takeoff_s;
    flight_s.push_back(j.flight_time_s - flight);
    h_flight_m.push_back(j.height_flight_m - g * flight * flight / 8.0);
    h_velocity_m.push_back(j.height_velocity_m -
                           t.takeoff_velocity_mps * t.takeoff_velocity_mps / (2.0 * g));
    apex_m.push_back(j.apex_rise_m - t.apex_height_m);
    v_to_mps.push_back(j.takeoff_velocity_mps - t.takeoff_velocity_mps);
    depth_m.push_back(j.countermovement_depth_m - t.squat_depth_m);
  }
};
double max_abs(const std::vector<double>& v) {
  double m = 0.0;
  for (double x : v) m = std::max(m, std::abs(x));
  return m;
}
double rms(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x * x;
  return v.empty() ? 0.0 : std::sqrt(s / static_cast<double>(v.size()));
}

const std::vector<double> kHeights = {0.1, 0.2, 0.3, 0.45, 0.6};

}  // namespace

TEST_GROUP(Jumps){};

// The brief's targets with the sensor errors known (calibrated): every jump found, flight time
// within one sample + 2 ms, both heights and the apex within 1 cm, height RMS <= 0.5 cm.
TEST(Jumps, CalibratedSimulatedCmjsMeetTheTargets) {
  std::printf(
      "\n  rate  | flight max ms | h_flight max/RMS cm | h_velocity max/RMS cm | apex max/RMS cm"
      " | v_to max m/s | depth max cm | smoothed");
  for (const double rate_hz : {100.0, 200.0, 1000.0}) {
    const JumpRun run = simulate_and_measure(rate_hz, kHeights, 11, true);
    LONGS_EQUAL(run.sim.jumps.size(), run.jumps.size());
    Errors e;
    std::size_t smoothed = 0;
    for (std::size_t k = 0; k < run.jumps.size(); ++k) {
      e.add(run.jumps[k], run.sim.jumps[k], run.sim.gravity_mps2);
      STRCMP_EQUAL("cmj", run.jumps[k].kind.c_str());
      CHECK_TRUE(std::isnan(run.jumps[k].contact_time_s));
      CHECK_TRUE(std::isfinite(run.jumps[k].sigma_height_velocity_m));
      smoothed += run.jumps[k].smoothed ? 1 : 0;
    }
    std::printf(
        "\n  %5.0f | %13.2f | %8.2f / %5.2f    | %8.2f / %5.2f      | %6.2f / %5.2f  "
        "| %12.3f | %12.2f | %zu/%zu",
        rate_hz, max_abs(e.flight_s) * 1e3, max_abs(e.h_flight_m) * 1e2, rms(e.h_flight_m) * 1e2,
        max_abs(e.h_velocity_m) * 1e2, rms(e.h_velocity_m) * 1e2, max_abs(e.apex_m) * 1e2,
        rms(e.apex_m) * 1e2, max_abs(e.v_to_mps), max_abs(e.depth_m) * 1e2, smoothed,
        run.jumps.size());
    LONGS_EQUAL(run.jumps.size(), smoothed);
    CHECK(max_abs(e.flight_s) <= 1.0 / rate_hz + 0.002);
    CHECK(max_abs(e.h_flight_m) <= 0.01);
    CHECK(rms(e.h_flight_m) <= 0.005);
    CHECK(max_abs(e.h_velocity_m) <= 0.01);
    CHECK(rms(e.h_velocity_m) <= 0.005);
    CHECK(max_abs(e.apex_m) <= 0.01);
    CHECK(max_abs(e.depth_m) <= 0.02);
  }
}

// Uncalibrated (the filter estimates the simulated MPU-6050's errors itself): every jump found and
// the height from flight time within 1 cm (it needs no estimate); the estimate's heights are
// printed, not checked: they depend on the estimator, not on the jump code (calibrate first).
TEST(Jumps, UncalibratedSimulatedCmjs) {
  for (const double rate_hz : {100.0, 1000.0}) {
    const JumpRun run = simulate_and_measure(rate_hz, kHeights, 11, false);
    LONGS_EQUAL(run.sim.jumps.size(), run.jumps.size());
    Errors e;
    for (std::size_t k = 0; k < run.jumps.size(); ++k)
      e.add(run.jumps[k], run.sim.jumps[k], run.sim.gravity_mps2);
    std::printf(
        "\n  uncalibrated %4.0f Hz: max |error| h_flight %.2f cm, h_velocity %.2f cm, apex "
        "%.2f cm, depth %.2f cm",
        rate_hz, max_abs(e.h_flight_m) * 1e2, max_abs(e.h_velocity_m) * 1e2,
        max_abs(e.apex_m) * 1e2, max_abs(e.depth_m) * 1e2);
    CHECK(max_abs(e.h_flight_m) <= 0.01);  // the flight time does not depend on the estimate
  }
}

// Without the smoother the metrics come from the forward filter (smoothed = 0).
TEST(Jumps, WithoutTheSmootherFromTheFilteredEstimate) {
  const JumpRun run = simulate_and_measure(200.0, {0.3, 0.4}, 5, true, false);
  LONGS_EQUAL(2, run.jumps.size());
  for (std::size_t k = 0; k < run.jumps.size(); ++k) {
    CHECK_FALSE(run.jumps[k].smoothed);
    DOUBLES_EQUAL(run.sim.jumps[k].takeoff_velocity_mps, run.jumps[k].takeoff_velocity_mps, 0.1);
  }
}

// filter writes one jump row per jump with meta jumps_detected; jumps reads them back; an
// unfiltered recording is refused with the command to run.
TEST(Jumps, FilterWritesJumpRowsAndJumpsReadsThem) {
  const std::string dir = "jumps_test_tmp";
  (void)std::system(("rm -rf " + dir + " && mkdir -p " + dir).c_str());
  SimRequest sr;
  sr.out = dir + "/sim.db";
  sr.config.sim.motion = "jump";
  sr.config.sim.rate_hz = 200.0;
  sr.config.sim.jumps = 2;
  auto sim = simulate_recording(sr);
  CHECK_TEXT(sim.ok(), sim.message().c_str());
  auto unfiltered = jumps_of_recording(sr.out);
  CHECK_FALSE(unfiltered.ok());
  CHECK(unfiltered.message().find("jumptrack filter") != std::string::npos);
  FilterRequest fr;
  fr.in = sr.out;
  fr.out = dir + "/filtered.db";
  auto filtered = filter_recording(fr);
  CHECK_TEXT(filtered.ok(), filtered.message().c_str());
  LONGS_EQUAL(2, filtered.value().jumps.size());
  auto report = jumps_of_recording(fr.out);
  CHECK_TEXT(report.ok(), report.message().c_str());
  LONGS_EQUAL(2, report.value().jumps.size());
  for (std::size_t k = 0; k < 2; ++k) {
    const rec::JumpRow& a = filtered.value().jumps[k];
    const rec::JumpRow& b = report.value().jumps[k];
    LONGS_EQUAL(a.takeoff_ns, b.takeoff_ns);
    DOUBLES_EQUAL(a.height_flight_m, b.height_flight_m, 1e-12);
    CHECK_TRUE(b.smoothed);
    DOUBLES_EQUAL(0.3, b.height_flight_m, 0.02);
  }
  rec::RecordingReader r;
  CHECK(r.open(fr.out).ok());
  auto n = r.get_meta_int("jumps_detected");
  CHECK(n.ok());
  LONGS_EQUAL(2, n.value());
  const std::string table = jumps_to_table(report.value().jumps, report.value().truth, 0);
  CHECK(table.find("cmj") != std::string::npos);
  (void)std::system(("rm -rf " + dir).c_str());
}
