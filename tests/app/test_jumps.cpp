// Jump metrics against the simulator's truth (JumpEvent and the trajectory) at 100, 200 and
// 1000 Hz, heights 0.1 to 0.6 m, fixed seeds; `filter` writes the jump rows, `jumps` reads them.
#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "jumptrack/analysis/jump_metrics.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/core/state.hpp"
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

// configs/body-worn.toml: what a user filters a body-worn sensor with (standing as rest).
// JT_JUMPS_SET="key=value;key=value" applies --set overrides, sim.interval_mean included (a
// diagnostic: the numbers of docs/filter.md#process-noise-over-the-step-option and
// docs/jumps.md#every-type-and-mount); the targets are the shipped file's.
AppConfig body_worn_config() {
  std::vector<std::string> overrides;
  if (const char* set = std::getenv("JT_JUMPS_SET")) {
    std::string all = set;
    for (std::size_t from = 0; from <= all.size();) {
      const std::size_t to = std::min(all.find(';', from), all.size());
      if (to > from) overrides.push_back(all.substr(from, to - from));
      from = to + 1;
    }
  }
  auto c = load_config(std::string(JT_SOURCE_DIR) + "/configs/body-worn.toml", overrides);
  CHECK_TEXT(c.ok(), c.message().c_str());
  return c.value();
}

// The simulator's default jump: postural sway while standing, strap wobble after each landing.
JumpRun simulate_and_measure(double rate_hz, const std::vector<double>& heights, std::uint64_t seed,
                             bool calibrated, bool smoother = true) {
  sim::SimOptions o;
  o.motion = "jump";
  o.rate_hz = rate_hz;
  o.seed = seed;
  o.jump.heights_m = heights;
  o.jump.rest_s = 2.0;
  AppConfig config = body_worn_config();
  o.interval_mean = config.sim.interval_mean;  // false unless JT_JUMPS_SET says otherwise
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok(), s.message().c_str());
  JumpRun run{std::move(s.value()), {}};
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
    double worst_z[4] = {0.0, 0.0, 0.0, 0.0};  // max |error| / sigma: h_flight, h_velocity, apex, v
    for (std::size_t k = 0; k < run.jumps.size(); ++k) {
      e.add(run.jumps[k], run.sim.jumps[k], run.sim.gravity_mps2);
      const rec::JumpRow& j = run.jumps[k];
      const double z[4] = {e.h_flight_m.back() / j.sigma_height_flight_m,
                           e.h_velocity_m.back() / j.sigma_height_velocity_m,
                           e.apex_m.back() / j.sigma_apex_rise_m,
                           e.v_to_mps.back() / j.sigma_takeoff_velocity_mps};
      for (int i = 0; i < 4; ++i) worst_z[i] = std::max(worst_z[i], std::abs(z[i]));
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
    std::printf(
        "\n         max |error|/sigma: h_flight %.2f, h_velocity %.2f, apex %.2f, v_to %.2f",
        worst_z[0], worst_z[1], worst_z[2], worst_z[3]);
    for (const double z : worst_z) CHECK(z <= 3.0);  // the sigmas hold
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

namespace {
/// Rows at 200 Hz as the filter writes them: standing, a push over the 0.4 s before the take-off
/// at 2 s, from rest to v_to, ballistic until back at the take-off height, then standing. The
/// push's acceleration is continuous, a = A sin(pi s) - g s (s from 0 to 1 over the push: 0 when
/// it starts, -g at the take-off). The rows integrate the sampled acceleration with the model's
/// rule (v_k+1 = v_k + dt a_k+1, z_k+1 = z_k + dt v_k + dt^2 a_k+1 / 2: docs/jumps.md#metrics),
/// so that their velocity carries the model's right-sum offset; the true heights of the motion
/// come from a fine integration of the same acceleration.
struct Ballistic {
  std::vector<rec::EstimateRow> rows;
  double landing_s = 0.0;
  double z_standing_m = 0.0;  ///< true height while standing before the push (take-off: 0)
  double z_at_1_8_s_m = 0.0;  ///< true height 0.2 s before the take-off
};
/// flight_s < 0: until back at the take-off height; else a free fall of that length (a step off).
Ballistic ballistic_rows(double v_to, double g, double flight_s = -1.0) {
  constexpr int kVz = jt::state::kVel.offset + 2, kPz = jt::state::kPos.offset + 2,
                kAz = jt::state::kAccel.offset + 2;
  const double to_s = 2.0, push_s = 0.4, dt = 0.005;
  if (flight_s < 0.0) flight_s = 2.0 * v_to / g;
  const double A = (v_to / push_s + 0.5 * g) * 0.5 * M_PI;
  auto accel = [&](double t) {
    const double u = t - to_s;
    if (u <= -push_s) return 0.0;
    if (u <= 0.0) {
      const double s = (u + push_s) / push_s;
      return A * std::sin(M_PI * s) - g * s;
    }
    return u < flight_s ? -g : 0.0;
  };
  Ballistic b;
  b.landing_s = to_s + flight_s;
  // the truth: heights relative to the take-off, by fine trapezoids of the push
  {
    double v = 0.0, z = 0.0, z_1_8 = 0.0;
    const int n = 400000;
    const double h = push_s / n;
    for (int i = 0; i < n; ++i) {
      const double t = to_s - push_s + i * h;
      const double v_next = v + 0.5 * (accel(t) + accel(t + h)) * h;
      z += 0.5 * (v + v_next) * h;
      v = v_next;
      if (i + 1 == n / 2) z_1_8 = z;
    }
    b.z_standing_m = -z;  // z is the rise over the push
    b.z_at_1_8_s_m = z_1_8 - z;
  }
  double v = 0.0, z = b.z_standing_m;
  for (int k = 0; k < 1000; ++k) {
    const double t = k * dt;
    const double a = accel(t);
    if (k > 0) {
      z += dt * v + 0.5 * dt * dt * a;
      v += dt * a;
    }
    if (t >= b.landing_s && flight_s > 0.0) v = 0.0;  // landed: standing again
    rec::EstimateRow r;
    r.time_ns = static_cast<std::int64_t>(std::llround(t * 1e9));
    r.state[kPz] = z;
    r.state[kVz] = v;
    r.state[kAz] = a;
    for (double& x : r.var) x = 1e-6;
    b.rows.push_back(r);
  }
  return b;
}
}  // namespace

// measure_jump on rows made as the filter makes them: a rebound after a contact is a hop (a drop
// jump after a fall), its take-off velocity from the flight's parabola with the right-sum
// correction, contact time and RSI; a step off a box is a fall with no heights.
TEST(Jumps, MetricsOfAHopADropJumpAndAFall) {
  const double g = 9.81, v_to = 2.0;
  const Ballistic b = ballistic_rows(v_to, g);
  const std::vector<rec::EstimateRow>& rows = b.rows;
  const double landing_s = b.landing_s;
  JumpDetection d;
  d.takeoff_ns = 2'000'000'000;
  d.landing_ns = static_cast<std::int64_t>(std::llround(landing_s * 1e9));
  d.sample_period_s = 0.005f;
  d.peak_landing_mps2 = 60.0f;
  d.after_contact = true;
  d.contact_time_s = 0.2f;
  JumpMetricOptions o;
  o.gravity_mps2 = g;
  const rec::JumpRow hop = measure_jump(d, rows, true, nullptr, o);
  STRCMP_EQUAL("hop", hop.kind.c_str());
  // without the correction the rows' flight velocity is g dt / 2 = 0.0245 m/s low; what remains
  // is the right sum's dt^2 / 12 term of the push's start (2.5e-4 m/s)
  DOUBLES_EQUAL(v_to, hop.takeoff_velocity_mps, 1e-3);
  DOUBLES_EQUAL(v_to * v_to / (2 * g), hop.height_velocity_m, 2e-4);
  DOUBLES_EQUAL(2 * v_to / g, hop.flight_time_s, 1e-9);
  DOUBLES_EQUAL(0.2, hop.contact_time_s, 1e-6);
  DOUBLES_EQUAL(hop.height_flight_m / 0.2, hop.rsi, 1e-5);
  // an estimate whose noise acts over the step has no right-sum offset to add: the same rows
  // then read g dt / 2 low (they were made with the offset)
  JumpMetricOptions trapezoid = o;
  trapezoid.right_sum = false;
  DOUBLES_EQUAL(v_to - 0.5 * g * 0.005,
                measure_jump(d, rows, true, nullptr, trapezoid).takeoff_velocity_mps, 1e-3);
  CHECK(hop.sigma_rsi > 0.0 && std::isfinite(hop.sigma_rsi));
  // above the true height at the previous touchdown (0.2 s before the take-off); the rows' height
  // there is (dt / 2) v lower (1.5 mm at 0.6 m/s), which the reference takes out
  DOUBLES_EQUAL(v_to * v_to / (2 * g) - b.z_at_1_8_s_m, hop.apex_rise_m, 3e-4);
  CHECK_TRUE(std::isnan(hop.sigma_peak_landing_accel_mps2));
  rec::JumpRow fall;
  fall.kind = "fall";
  STRCMP_EQUAL("drop_jump", measure_jump(d, rows, true, &fall, o).kind.c_str());
  // from standing: the same flight, the same velocity
  d.after_contact = false;
  const rec::JumpRow cmj = measure_jump(d, rows, true, nullptr, o);
  STRCMP_EQUAL("cmj", cmj.kind.c_str());
  DOUBLES_EQUAL(v_to, cmj.takeoff_velocity_mps, 1e-3);
  DOUBLES_EQUAL(v_to * v_to / (2 * g) - b.z_standing_m, cmj.apex_rise_m, 3e-4);  // above standing
  DOUBLES_EQUAL(0.0, cmj.countermovement_depth_m, 1e-9);  // a push without a dip
  CHECK_TRUE(std::isnan(cmj.contact_time_s));
  CHECK_TRUE(std::isnan(cmj.rsi));
  // stepping off: no upward velocity
  const std::vector<rec::EstimateRow> off = ballistic_rows(0.0, g, 0.4).rows;
  d.landing_ns = d.takeoff_ns + 400'000'000;
  const rec::JumpRow step = measure_jump(d, off, true, nullptr, o);
  STRCMP_EQUAL("fall", step.kind.c_str());
  CHECK_TRUE(std::isnan(step.height_flight_m));
  CHECK_TRUE(std::isnan(step.height_velocity_m));
}

// The two heights of one rise: agreeing within 3 cm or 3 combined sigma, whichever is larger;
// a disagreement is flagged in the table, the JSON and the CSV (the real belt's 13.0 +- 0.3 cm
// against 8.2 +- 1.3 cm is such a case: 4.8 cm, 3.6 sigma).
TEST(Jumps, DisagreeingHeightsAreFlagged) {
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  auto row = [](std::int64_t id, double h_flight, double s_flight, double h_velocity,
                double s_velocity) {
    rec::JumpRow j;
    j.jump_id = id;
    j.kind = "cmj";
    j.takeoff_ns = id * 10'000'000'000;
    j.landing_ns = j.takeoff_ns + 300'000'000;
    j.height_flight_m = h_flight;
    j.sigma_height_flight_m = s_flight;
    j.height_velocity_m = h_velocity;
    j.sigma_height_velocity_m = s_velocity;
    return j;
  };
  const rec::JumpRow belt = row(0, 0.130, 0.003, 0.082, 0.013);
  const HeightAgreement a = height_agreement(belt);
  CHECK_FALSE(a.agree);
  DOUBLES_EQUAL(0.048, a.difference_m, 1e-12);
  DOUBLES_EQUAL(0.048 / std::sqrt(0.003 * 0.003 + 0.013 * 0.013), a.sigmas, 1e-9);
  CHECK_TRUE(height_agreement(row(1, 0.300, 0.002, 0.275, 0.002)).agree);   // 2.5 cm < 3 cm
  CHECK_FALSE(height_agreement(row(2, 0.300, 0.002, 0.265, 0.002)).agree);  // 3.5 cm, 12 sigma
  CHECK_TRUE(height_agreement(row(3, 0.300, 0.002, 0.250, 0.020)).agree);   // 5 cm < 3 sigma
  rec::JumpRow fall = row(4, kNaN, kNaN, kNaN, kNaN);
  fall.kind = "fall";
  CHECK_TRUE(height_agreement(fall).agree);
  const rec::JumpRow no_sigma = row(5, 0.300, kNaN, 0.200, kNaN);  // truth rows: no sigma
  CHECK_FALSE(height_agreement(no_sigma).agree);
  DOUBLES_EQUAL(0.0, height_agreement(no_sigma).sigmas, 0.0);

  const std::vector<rec::JumpRow> jumps = {belt, row(1, 0.300, 0.002, 0.275, 0.002), fall};
  const std::string table = jumps_to_table(jumps, {}, 0);
  CHECK_TEXT(
      table.find("jump 0: h_flight and h_velocity disagree by 4.8 cm (3.6 σ)") != std::string::npos,
      table.c_str());
  CHECK_TEXT(table.find("jump 1:") == std::string::npos, table.c_str());
  CHECK_TEXT(table.find("jump 4:") == std::string::npos, table.c_str());
  const std::string json = jumps_to_json(jumps, {}, 0);
  CHECK_TEXT(json.find("\"heights_agree\": false") != std::string::npos, json.c_str());
  CHECK_TEXT(json.find("\"heights_agree\": true") != std::string::npos, json.c_str());
  const std::string csv = jumps_to_csv(jumps, {}, 0);
  CHECK_TEXT(csv.find(",smoothed,heights_agree\n") != std::string::npos, csv.c_str());
  CHECK_TEXT(csv.find(",0,0,0\n") != std::string::npos, csv.c_str());  // belt: not saturated,
  CHECK_TEXT(csv.find(",0,0,1\n") != std::string::npos, csv.c_str());  // not smoothed
}

TEST(Jumps, TableNotesWhatALowRateDoesToLegMounts) {
  // Below 200 Hz a shank's or foot's push is aliased (SimJumpLeg.
  // APushSampledAt100HzIsAliasedForEveryLinearRule: up to 2.7 cm of height at 100 Hz, 0.7 cm at
  // 200 Hz): the table says so, with the rate; at 200 Hz and above, or with no rate, it does not.
  rec::JumpRow j;
  j.kind = "cmj";
  j.flight_time_s = 0.4;
  j.height_flight_m = 0.196;
  j.height_velocity_m = 0.199;
  const std::vector<rec::JumpRow> jumps = {j};
  const std::string at_100 = jumps_to_table(jumps, {}, 0, {100.0});
  CHECK_TEXT(at_100.find("sampled at 100 Hz: from a shank or a foot, h_velocity and the apex") !=
                 std::string::npos,
             at_100.c_str());
  CHECK_TEXT(
      at_100.find("docs/jumps.md#what-100-hz-samples-of-a-leg-push-hold") != std::string::npos,
      at_100.c_str());
  CHECK(jumps_to_table(jumps, {}, 0, {128.0}).find("sampled at 128 Hz") != std::string::npos);
  for (const double rate_hz : {200.0, 1000.0, std::numeric_limits<double>::quiet_NaN()})
    CHECK(jumps_to_table(jumps, {}, 0, {rate_hz}).find("sampled at") == std::string::npos);
  CHECK(jumps_to_table({}, {}, 0, {100.0}).find("sampled at") == std::string::npos);  // no jumps
}

TEST(Jumps, TableSaysWhenTheSigmasAreTheFilters) {
  // smoother.covariance = "filtered" (meta smoother_covariance): the smoothed jumps' sigmas are
  // the filtered ones, upper bounds; the table says so only then, and only for smoothed jumps.
  rec::JumpRow j;
  j.kind = "cmj";
  j.flight_time_s = 0.4;
  j.smoothed = true;
  const std::string note = "σ of the smoothed jumps: the filter's (smoother.covariance";
  const double kNaN = std::numeric_limits<double>::quiet_NaN();
  CHECK(jumps_to_table({j}, {}, 0, {kNaN, true}).find(note) != std::string::npos);
  CHECK(jumps_to_table({j}, {}, 0, {kNaN, false}).find(note) == std::string::npos);
  j.smoothed = false;
  CHECK(jumps_to_table({j}, {}, 0, {kNaN, true}).find(note) == std::string::npos);
}

// With truth: each true jump matched to the detected one its flight overlaps, the true values
// under it and the errors line (mean, RMS, max) computed by hand here.
TEST(Jumps, TableWithTruthShowsTheErrors) {
  auto row = [](std::int64_t to_ms, double flight_s, double h) {
    rec::JumpRow j;
    j.kind = "cmj";
    j.takeoff_ns = to_ms * 1'000'000;
    j.landing_ns = j.takeoff_ns + static_cast<std::int64_t>(flight_s * 1e9);
    j.flight_time_s = flight_s;
    j.height_flight_m = h;
    return j;
  };
  const std::vector<rec::JumpRow> detected = {row(1000, 0.50, 0.31), row(5000, 0.40, 0.19),
                                              row(9000, 0.30, 0.10)};  // the last: no truth
  const std::vector<rec::JumpRow> truth = {row(4990, 0.41, 0.20), row(1002, 0.49, 0.30),
                                           row(20000, 0.3, 0.1)};  // the last: missed
  const std::vector<JumpMatch> m = match_jumps(detected, truth);
  LONGS_EQUAL(3, m.size());
  LONGS_EQUAL(1, m[0].detected);
  LONGS_EQUAL(0, m[1].detected);
  LONGS_EQUAL(-1, m[2].detected);
  const std::string table = jumps_to_table(detected, truth, 0);
  CHECK(table.find("truth: 3 jumps, 2 matched, 1 missed, 1 detected without truth") !=
        std::string::npos);
  // h_flight errors: +1 cm and -1 cm: mean 0, RMS 1, max 1
  CHECK_TEXT(table.find("h_flight mean +0.00 RMS 1.00 max 1.00 cm") != std::string::npos,
             table.c_str());
  // flight: +10 ms and -10 ms (truth 0.49 vs 0.50; 0.41 vs 0.40)
  CHECK_TEXT(table.find("flight mean +0.00 RMS 10.00 max 10.00 ms") != std::string::npos,
             table.c_str());
  const std::string json = jumps_to_json(detected, truth, 0);
  CHECK(json.find("\"truth_index\": 1") != std::string::npos);
  const std::string csv = jumps_to_csv(detected, truth, 0);
  CHECK(csv.find(",truth_kind,truth_takeoff_s,truth_flight_time_s") != std::string::npos);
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
  fr.config = body_worn_config();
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

// Every jump type at every simulated mount, 100 and 1000 Hz, sway and wobble on, filtered with
// configs/body-worn.toml and the sensor errors known: each detected jump against the simulator's
// truth (JumpEvent, measured on the trajectory of the sensor point).
TEST_GROUP(JumpsEveryTypeAndMount){};

namespace {
// The table and its checks; the number of cases that fail. interval_means: the simulator's
// samples are their intervals' means (sim.interval_mean) and the detector is told so
// (jumps.interval_mean_samples).
int every_type_and_mount(bool interval_means) {
  struct Worst {
    double flight_s = 0, h_flight_m = 0, h_velocity_m = 0, apex_m = 0, contact_s = 0;
    double sum2_h = 0;
    int n_h = 0;
    int wrong_kind =
        0;  ///< detected kind != the simulator's (cmj, squat_jump, hop, drop_jump, fall)
  };
  std::printf(
      "\n  type   mount   rate | found/true | flight ms | h_flight cm | h_velocity cm "
      "| apex cm | contact ms");
  int failures = 0;
  // JT_JUMPS_CASE=type-mount-rate runs one case; JT_JUMPS_DETAIL=1 prints every jump's errors.
  const char* only = std::getenv("JT_JUMPS_CASE");
  const bool detail = std::getenv("JT_JUMPS_DETAIL") != nullptr;
  for (const char* type : {"cmj", "squat", "hops", "drop"}) {
    for (const char* mount : {"sacrum", "chest", "phone", "shank", "foot"}) {
      const bool leg = std::string(mount) == "shank" || std::string(mount) == "foot";
      if (leg && std::string(type) == "drop") continue;  // not simulated (docs/simulator.md)
      for (const double rate_hz : {100.0, 1000.0}) {
        if (only != nullptr && std::string(only) != std::string(type) + "-" + mount + "-" +
                                                        std::to_string(static_cast<int>(rate_hz)))
          continue;
        sim::SimOptions o;
        o.motion = "jump";
        o.rate_hz = rate_hz;
        o.seed = 21;
        o.jump.type = type;
        o.jump.mount = mount;
        o.jump.heights_m = {0.2, 0.5};
        o.jump.rest_s = 2.5;
        AppConfig config = body_worn_config();
        if (interval_means) config.sim.interval_mean = config.jumps.interval_mean_samples = true;
        o.interval_mean = config.sim.interval_mean;
        auto s = sim::simulate(o);
        CHECK_TEXT(s.ok(), s.message().c_str());
        const sim::SimResult& r = s.value();
        apply_known_sensor_errors(r.errors, config.filter);
        JumpCollector collector(r.imu, config, r.gravity_mps2);
        Pipeline p(config);
        p.run(
            r.imu, [&](const rec::EstimateRow& row) { collector.add_estimate(row); },
            [](const PipelineEvent&) {},
            [&](const SmoothedSegment& seg) { collector.add_segment(seg); });
        const std::vector<rec::JumpRow> jumps = collector.measure();
        Worst w;
        std::size_t matched = 0;
        const double g = r.gravity_mps2;
        for (const sim::JumpEvent& t : r.jumps) {
          const auto it = std::find_if(jumps.begin(), jumps.end(), [&](const rec::JumpRow& j) {
            return std::abs(static_cast<double>(j.takeoff_ns) * 1e-9 - t.takeoff_s) < 0.02;
          });
          if (it == jumps.end()) continue;
          ++matched;
          const rec::JumpRow& j = *it;
          // A foot stays flat through a squat and its hold: from the foot a squat jump is a
          // countermovement jump (docs/jumps.md#metrics).
          const std::string expected_kind =
              std::string(mount) == "foot" && t.kind == "squat_jump" ? "cmj" : t.kind;
          if (j.kind != expected_kind) {
            ++w.wrong_kind;
            std::printf("\n    kind %s, expected %s (take-off %.3f s)", j.kind.c_str(),
                        expected_kind.c_str(), t.takeoff_s);
          }
          if (detail) {
            std::printf(
                "\n    %-9s to %8.3f s: d_to %6.2f ms d_land %6.2f ms h_v %6.2f cm apex %6.2f cm "
                "contact %6.2f ms",
                t.kind.c_str(), t.takeoff_s,
                (static_cast<double>(j.takeoff_ns) * 1e-9 - t.takeoff_s) * 1e3,
                (static_cast<double>(j.landing_ns) * 1e-9 - t.touchdown_s) * 1e3,
                (j.height_velocity_m -
                 t.takeoff_velocity_mps * t.takeoff_velocity_mps / (2.0 * r.gravity_mps2)) *
                    1e2,
                (j.apex_rise_m - t.apex_rise_m) * 1e2,
                std::isfinite(t.contact_time_s) ? (j.contact_time_s - t.contact_time_s) * 1e3
                                                : 0.0);
          }
          w.flight_s = std::max(w.flight_s, std::abs(j.flight_time_s - t.flight_time_s));
          if (t.kind == "fall") continue;
          const double h_f = g * t.flight_time_s * t.flight_time_s / 8.0;
          const double h_v = t.takeoff_velocity_mps * t.takeoff_velocity_mps / (2.0 * g);
          const double e_f = j.height_flight_m - h_f, e_v = j.height_velocity_m - h_v;
          w.h_flight_m = std::max(w.h_flight_m, std::abs(e_f));
          w.h_velocity_m = std::max(w.h_velocity_m, std::abs(e_v));
          w.apex_m = std::max(w.apex_m, std::abs(j.apex_rise_m - t.apex_rise_m));
          w.sum2_h += e_f * e_f + e_v * e_v;
          w.n_h += 2;
          if (std::isfinite(t.contact_time_s))
            w.contact_s = std::max(w.contact_s, std::abs(j.contact_time_s - t.contact_time_s));
        }
        const double rms_h = w.n_h > 0 ? std::sqrt(w.sum2_h / w.n_h) : 0.0;
        std::printf("\n  %-6s %-6s %5.0f | %4zu/%-4zu  | %9.2f | %11.2f | %13.2f | %7.2f | %10.2f",
                    type, mount, rate_hz, matched, r.jumps.size(), w.flight_s * 1e3,
                    w.h_flight_m * 1e2, w.h_velocity_m * 1e2, w.apex_m * 1e2, w.contact_s * 1e3);
        const bool targets = w.flight_s <= 1.0 / rate_hz + 0.002 && w.h_flight_m <= 0.01 &&
                             w.h_velocity_m <= 0.01 && rms_h <= 0.005 && w.apex_m <= 0.01 &&
                             w.contact_s <= 0.01;
        if (!targets) std::printf("  <- misses a target (RMS of the heights %.2f cm)", rms_h * 1e2);
        // Every jump found, of its kind, and none extra, everywhere. The targets hold for
        // every type at every mount at 1 kHz and for every type at the trunk mounts at 100 Hz too
        // (hops and drop jumps since the right-sum correction of the flight's velocity and the
        // touchdown's height, docs/jumps.md#metrics). The leg mounts at 100 Hz meet the flight,
        // flight-height and contact targets (since the take-off is bounded by the first sample
        // in free fall), not yet the take-off velocity's height and the apex
        // (docs/jumps.md#every-type-and-mount): the test holds what is reached today, so that it
        // fails if that gets worse. With interval means the leg mounts' 100 Hz heights are within
        // 1.2 cm and the apex within 3 cm (a hop lands heel-up).
        const bool found =
            matched == r.jumps.size() && jumps.size() == r.jumps.size() && w.wrong_kind == 0;
        const bool must_meet = rate_hz >= 1000.0 || !leg;
        const double h_v_today = interval_means ? 0.015 : 0.035;
        const double apex_today = interval_means ? 0.035 : 0.12;
        const bool today =
            !leg || (w.flight_s <= 1.0 / rate_hz + 0.002 && w.h_flight_m <= 0.01 &&
                     w.h_velocity_m <= h_v_today && w.apex_m <= apex_today && w.contact_s <= 0.01);
        if (!found || (must_meet && !targets) || !today) {
          ++failures;
          std::printf("  <- FAILS");
        }
      }
    }
  }
  std::printf("\n");
  return failures;
}
}  // namespace

TEST(JumpsEveryTypeAndMount, TargetsOnTheRealisticSimulator) {
  LONGS_EQUAL(0, every_type_and_mount(false));
}

// The same with samples that are their intervals' means, as a chip that averages or decimates
// delivers them, and the detector's edge rules for them (docs/jumps.md#every-type-and-mount).
TEST(JumpsEveryTypeAndMount, TargetsWithIntervalMeanSamples) {
  LONGS_EQUAL(0, every_type_and_mount(true));
}
