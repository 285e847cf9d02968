// The use cases (use_cases.hpp) on a short simulated recording: what each returns and reports,
// checked against the recording itself and against the messages the CLI prints.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include <unistd.h>

#include "jumptrack/app/use_cases.hpp"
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
