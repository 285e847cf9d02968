// The use cases (use_cases.hpp) on a short simulated recording: what each returns and reports,
// checked against the recording itself and against the messages the CLI prints.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/core/state.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/recording/reader.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

std::string scratch(const char* name) {
  return (std::filesystem::temp_directory_path() /
          ("jt_use_cases_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

}  // namespace

TEST_GROUP(UseCases) {
  std::string sim_path, filtered_path;
  void setup() override {
    sim_path = scratch("cube.db");
    filtered_path = scratch("cube.f.db");
  }
  void teardown() override {
    std::remove(sim_path.c_str());
    std::remove(filtered_path.c_str());
  }
  void simulate() {
    SimRequest s;
    s.config.sim.motion = "cube";
    s.config.sim.seed = 3;
    s.out = sim_path;
    s.overwrite = true;
    auto r = simulate_recording(s);
    CHECK_TEXT(r.ok(), r.ok() ? "" : r.message().c_str());
    rec::RecordingReader reader;
    CHECK(reader.open(sim_path).ok());
    auto imu = reader.read_imu();
    CHECK(imu.ok());
    LONGS_EQUAL(imu.value().size(), r.value().samples);  // the report counts what was written
    CHECK(r.value().chip.empty());
  }
};

TEST(UseCases, FilterWritesWhatItReportsAndItsMeta) {
  simulate();
  FilterRequest f;
  f.in = sim_path;
  f.out = filtered_path;
  f.calibrate = true;
  std::vector<std::string> notes;
  f.note = [&notes](const std::string& line) { notes.push_back(line); };
  auto r = filter_recording(f);
  CHECK_TEXT(r.ok(), r.ok() ? "" : r.message().c_str());
  LONGS_EQUAL(1, notes.size());
  CHECK_TEXT(notes[0].rfind("calibrated from ", 0) == 0, notes[0].c_str());
  rec::RecordingReader reader;
  CHECK(reader.open(filtered_path).ok());
  auto estimates = reader.read_estimates();
  auto segments = reader.read_segments();
  CHECK(estimates.ok() && segments.ok());
  LONGS_EQUAL(estimates.value().size(), r.value().summary.samples);
  LONGS_EQUAL(segments.value().size(), r.value().summary.segments);
  STRCMP_EQUAL("self", reader.get_meta("filter_calibration").value().c_str());
  STRCMP_EQUAL("detector", reader.get_meta("filter_rest_source").value().c_str());
  STRCMP_EQUAL(software_version(), reader.get_meta("filter_software_version").value().c_str());

  // eval and segments read the same recording back
  EvalRequest e;
  e.in = filtered_path;
  auto ev = evaluate_recording(e);
  CHECK_TEXT(ev.ok(), ev.ok() ? "" : ev.message().c_str());
  CHECK(ev.value().has_truth && ev.value().smoothed.has_value() && !ev.value().dataset.has_value());
  LONGS_EQUAL(estimates.value().size(), ev.value().filtered.matched);
  const std::string j = evaluation_to_json(ev.value());
  CHECK(j.rfind("{\"matched_samples\": " + std::to_string(estimates.value().size()) + ", ", 0) ==
        0);
  auto sg = segments_of_recording(filtered_path);
  CHECK(sg.ok());
  LONGS_EQUAL(segments.value().size(), sg.value().segments.size());
}

TEST(UseCases, ErrorsAreTheCliMessages) {
  simulate();
  FilterRequest f;
  f.in = sim_path;
  f.out = filtered_path;
  f.calibrate = true;
  f.calibration_from_truth = true;
  auto both = filter_recording(f);
  CHECK_FALSE(both.ok());
  STRCMP_EQUAL("use one of --calibration FILE, --calibrate and --calibration-from-truth",
               both.message().c_str());
  CHECK_FALSE(std::filesystem::exists(filtered_path));  // checked before any output is made

  auto unfiltered = segments_of_recording(sim_path);
  CHECK_FALSE(unfiltered.ok());
  STRCMP_EQUAL(
      (sim_path + " has no estimates: run `jumptrack filter " + sim_path + " -o OUT.db` first")
          .c_str(),
      unfiltered.message().c_str());

  ImportRequest i;
  i.format = "pyshoe";
  i.inputs = {sim_path};
  i.out = filtered_path;
  i.columns = {"a=b"};
  auto import = import_recording(i);
  CHECK_FALSE(import.ok());
  STRCMP_EQUAL("--column, --accel-scale and --rate-scale apply to `jumptrack import csv` only",
               import.message().c_str());
}

// sim jump writes one truth_jump row per jump; every value is checked against the motion
// evaluated here independently (take-off = where the true specific force reaches 0, landing =
// where it leaves 0, velocities by central differences, extremes and means on a finer grid).
TEST(UseCases, SimJumpWritesTheTruthOfEveryJump) {
  const std::string path = scratch("jump.db");
  SimRequest s;
  s.config.sim.motion = "jump";
  s.config.sim.seed = 5;
  s.config.sim.rate_hz = 200.0;
  s.config.sim.jumps = 3;
  s.config.sim.jump_height_m = 0.5;
  s.config.sim.accel_range_g = 8.0;  // the landings (about 10.5 g) clip
  s.out = path;
  s.overwrite = true;
  auto r = simulate_recording(s);
  CHECK_TEXT(r.ok(), r.ok() ? "" : r.message().c_str());
  rec::RecordingReader reader;
  CHECK(reader.open(path).ok());
  auto rows = reader.read_jumps(rec::Table::kTruthJump);
  CHECK_TEXT(rows.ok(), rows.ok() ? "" : rows.message().c_str());
  LONGS_EQUAL(3, rows.value().size());
  auto imu = reader.read_imu();
  CHECK(imu.ok());

  sim::SimOptions o;  // the same motion, built here
  o.motion = "jump";
  o.seed = 5;
  o.jump.count = 3;
  o.jump.height_m = 0.5;
  auto motion = sim::make_motion(o);
  CHECK(motion.ok());
  const sim::Motion& m = *motion.value();
  const double g = s.config.filter.gravity_mps2;
  auto f_norm = [&](double t) {
    const sim::MotionState x = m.evaluate(t);
    return (x.accel_global_mps2 + Eigen::Vector3d(0.0, 0.0, g)).norm();
  };
  // First t in [a, b] where pred(t) holds (1e-4 s grid, then bisection to 1e-10 s).
  auto first = [&](double a, double b, auto pred) {
    double t = a;
    while (t < b && !pred(t)) t += 1e-4;
    double lo = t - 1e-4, hi = t;
    while (hi - lo > 1e-10) {
      const double mid = 0.5 * (lo + hi);
      (pred(mid) ? hi : lo) = mid;
    }
    return hi;
  };
  double standing_from = 0.0;
  for (const rec::JumpRow& j : rows.value()) {
    const double start = static_cast<double>(j.start_ns) * 1e-9;
    const double end = static_cast<double>(j.end_ns) * 1e-9;
    const double takeoff = first(start, end, [&](double t) { return f_norm(t) < 1e-6; });
    const double landing = first(takeoff + 0.05, end, [&](double t) { return f_norm(t) > 1e-6; });
    DOUBLES_EQUAL(takeoff, static_cast<double>(j.takeoff_ns) * 1e-9, 2e-9);
    DOUBLES_EQUAL(landing, static_cast<double>(j.landing_ns) * 1e-9, 2e-9);
    const double T = landing - takeoff;
    DOUBLES_EQUAL(T, j.flight_time_s, 1e-8);
    DOUBLES_EQUAL(g * T * T / 8.0, j.height_flight_m, 1e-7);
    const double h = 1e-6;
    const double v_to =
        (m.evaluate(takeoff + h).pos_global_m(2) - m.evaluate(takeoff - h).pos_global_m(2)) /
        (2.0 * h);
    DOUBLES_EQUAL(v_to, j.takeoff_velocity_mps, 1e-5);
    DOUBLES_EQUAL(v_to * v_to / (2.0 * g), j.height_velocity_m, 1e-5);
    // Standing before: trapezoid on a 0.25 ms grid.
    double sum = 0.0;
    const int n = static_cast<int>((start - standing_from) / 2.5e-4);
    for (int i = 0; i <= n; ++i) {
      const double w = (i == 0 || i == n) ? 0.5 : 1.0;
      sum += w * m.evaluate(standing_from + (start - standing_from) * i / n).pos_global_m(2);
    }
    const double standing = sum / n;
    double z_apex = -1.0, z_low = 1.0, peak = 0.0;
    for (double t = takeoff; t <= landing; t += 5e-5)
      z_apex = std::max(z_apex, m.evaluate(t).pos_global_m(2));
    for (double t = start; t <= takeoff; t += 5e-5)
      z_low = std::min(z_low, m.evaluate(t).pos_global_m(2));
    for (double t = landing; t <= end; t += 3e-6) peak = std::max(peak, f_norm(t));
    DOUBLES_EQUAL(z_apex - standing, j.apex_rise_m, 2e-6);
    DOUBLES_EQUAL(standing - z_low, j.countermovement_depth_m, 2e-6);
    DOUBLES_EQUAL(peak, j.peak_landing_accel_mps2, 0.05);
    CHECK(peak > 8.0 * g);
    const Eigen::Vector3d dp = m.evaluate(landing).pos_global_m - m.evaluate(takeoff).pos_global_m;
    DOUBLES_EQUAL(dp.head<2>().norm(), j.horizontal_displacement_m, 1e-9);
    // The chip clipped during the landing: flags bits 0-2 of a sample in it.
    bool clipped = false;
    for (const ImuSample& x : imu.value()) {
      if (x.time_ns >= j.landing_ns && x.time_ns <= j.end_ns && (x.flags & 0x7u) != 0u)
        clipped = true;
    }
    CHECK(clipped);
    CHECK(j.landing_saturated);
    STRCMP_EQUAL("cmj", j.kind.c_str());
    CHECK(std::isnan(j.contact_time_s) && std::isnan(j.rsi));  // from standing
    CHECK(std::isnan(j.sigma_flight_time_s) && std::isnan(j.sigma_apex_rise_m));
    CHECK(!j.smoothed);
    CHECK(j.start_ns < j.lowest_ns && j.lowest_ns < j.takeoff_ns && j.landing_ns < j.end_ns);
    standing_from = end;
  }
  std::remove(path.c_str());
}

// Drop jumps: the contact time and RSI of each rebound against the motion evaluated here (the
// fall's touchdown and the rebound's take-off where the true specific force leaves and reaches 0).
TEST(UseCases, SimDropJumpRowsCarryTheTrueContactTime) {
  const std::string path = scratch("drop.db");
  SimRequest s;
  s.config.sim.motion = "jump";
  s.config.sim.seed = 8;
  s.config.sim.rate_hz = 500.0;
  s.config.sim.jumps = 2;
  s.config.sim.jump.type = "drop";
  s.config.sim.jump.box_height_m = 0.4;
  s.config.sim.jump.drop_contact_s = 0.22;
  s.out = path;
  s.overwrite = true;
  auto r = simulate_recording(s);
  CHECK_TEXT(r.ok(), r.ok() ? "" : r.message().c_str());
  rec::RecordingReader reader;
  CHECK(reader.open(path).ok());
  auto rows = reader.read_jumps(rec::Table::kTruthJump);
  CHECK(rows.ok());
  LONGS_EQUAL(4, rows.value().size());

  sim::SimOptions o;
  o.motion = "jump";
  o.seed = 8;
  o.jump.count = 2;
  o.jump.type = "drop";
  o.jump.box_height_m = 0.4;
  o.jump.drop_contact_s = 0.22;
  auto motion = sim::make_motion(o);
  CHECK(motion.ok());
  const sim::Motion& m = *motion.value();
  const double g = s.config.filter.gravity_mps2;
  auto in_flight = [&](double t) {
    return (m.evaluate(t).accel_global_mps2 + Eigen::Vector3d(0.0, 0.0, g)).norm() < 1e-6;
  };
  auto edge = [&](double a, bool want) {  // first t >= a where in_flight(t) == want
    double t = a;
    while (in_flight(t) != want) t += 1e-4;
    double lo = t - 1e-4, hi = t;
    while (hi - lo > 1e-10) {
      const double mid = 0.5 * (lo + hi);
      (in_flight(mid) == want ? hi : lo) = mid;
    }
    return hi;
  };
  for (std::size_t k = 0; k < 4; k += 2) {
    const rec::JumpRow& fall = rows.value()[k];
    const rec::JumpRow& dj = rows.value()[k + 1];
    STRCMP_EQUAL("fall", fall.kind.c_str());
    STRCMP_EQUAL("drop_jump", dj.kind.c_str());
    const double fall_start = edge(static_cast<double>(fall.start_ns) * 1e-9, true);
    const double touchdown = edge(fall_start + 0.05, false);
    const double takeoff = edge(touchdown, true);
    // (the bisection finds where |f| crosses 1e-6 m/s^2: a few ns from the edge at its slope)
    DOUBLES_EQUAL(touchdown, static_cast<double>(fall.landing_ns) * 1e-9, 1e-8);
    DOUBLES_EQUAL(takeoff, static_cast<double>(dj.takeoff_ns) * 1e-9, 1e-8);
    DOUBLES_EQUAL(takeoff - touchdown, dj.contact_time_s, 1e-8);
    DOUBLES_EQUAL(0.22, dj.contact_time_s, 1e-9);
    DOUBLES_EQUAL(dj.height_flight_m / (takeoff - touchdown), dj.rsi, 1e-6);
    // The fall starts 2 cm below the box standing (0.4 m above the floor), leaving at 0.3 m/s.
    DOUBLES_EQUAL(0.38, m.evaluate(fall_start).pos_global_m(2), 1e-6);
    DOUBLES_EQUAL(-0.3, fall.takeoff_velocity_mps, 1e-9);
    CHECK(std::isnan(fall.contact_time_s) && std::isnan(fall.rsi));
  }
  std::remove(path.c_str());
}

TEST(UseCases, BatchFilterWritesEachInputAsAloneAndNamesTheFailures) {
  simulate();
  // the same recording under a second name, and a file that is no recording
  const std::string dir_in = scratch("batch_in"), dir_out = scratch("batch_out");
  std::filesystem::remove_all(dir_in);
  std::filesystem::remove_all(dir_out);
  std::filesystem::create_directories(dir_in);
  std::filesystem::copy_file(sim_path, dir_in + "/a.db");
  std::filesystem::copy_file(sim_path, dir_in + "/b.db");
  {
    std::FILE* f = std::fopen((dir_in + "/c.db").c_str(), "w");
    std::fputs("not sqlite", f);
    std::fclose(f);
  }
  auto inputs = batch_filter_inputs({dir_in, dir_in + "/missing.db"});
  CHECK_TEXT(inputs.ok(), inputs.ok() ? "" : inputs.message().c_str());
  LONGS_EQUAL(4, inputs.value().size());  // the directory's three *.db, sorted, then the file
  STRCMP_EQUAL((dir_in + "/a.db").c_str(), inputs.value()[0].c_str());
  FilterRequest f;
  f.calibration_from_truth = true;
  auto items = filter_recordings(f, inputs.value(), dir_out, 2);
  CHECK_TEXT(items.ok(), items.ok() ? "" : items.message().c_str());
  LONGS_EQUAL(4, items.value().size());
  CHECK(items.value()[0].result.ok() && items.value()[1].result.ok());
  // the failures: named by the reader, category kBadInput (exit 3), no output left behind
  for (std::size_t i : {2u, 3u}) {
    const auto& item = items.value()[i];
    CHECK_FALSE(item.result.ok());
    CHECK(item.result.code == ErrorCode::kBadInput);
    CHECK_TEXT(item.result.message().find(item.in) != std::string::npos,
               item.result.message().c_str());
    CHECK_FALSE(std::filesystem::exists(item.out));
  }
  // each output is what filter_recording of that input alone writes (threads change nothing)
  f.in = sim_path;
  f.out = filtered_path;
  f.overwrite = true;
  CHECK(filter_recording(f).ok());
  rec::RecordingReader alone, a, b;
  CHECK(alone.open(filtered_path).ok() && a.open(dir_out + "/a.db").ok() &&
        b.open(dir_out + "/b.db").ok());
  const auto e0 = alone.read_estimates().value(), ea = a.read_estimates().value(),
             eb = b.read_estimates().value();
  LONGS_EQUAL(e0.size(), ea.size());
  LONGS_EQUAL(e0.size(), eb.size());
  for (std::size_t k = 0; k < e0.size(); ++k)
    for (int i = 0; i < jt::state::kSize; ++i) {
      CHECK(std::memcmp(&e0[k].state[i], &ea[k].state[i], sizeof(double)) == 0);
      CHECK(std::memcmp(&e0[k].state[i], &eb[k].state[i], sizeof(double)) == 0);
    }
  LONGS_EQUAL(alone.read_smoothed().value().size(), b.read_smoothed().value().size());
  // two inputs of one name would write one output: refused before anything runs
  auto dup = filter_recordings(f, {dir_in + "/a.db", dir_out + "/a.db"}, scratch("batch_dup"), 2);
  CHECK_FALSE(dup.ok());
  CHECK(dup.code == ErrorCode::kUsage);
  auto empty = batch_filter_inputs({dir_out + "/none"});
  CHECK(empty.ok());  // a missing path is an input that fails by name, not a listing error
  std::filesystem::create_directories(dir_out + "/empty");
  CHECK_FALSE(batch_filter_inputs({dir_out + "/empty"}).ok());
  std::filesystem::remove_all(dir_in);
  std::filesystem::remove_all(dir_out);
  std::filesystem::remove_all(scratch("batch_dup"));
}
