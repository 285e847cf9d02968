// copy_meta_truth_imu (the filter command's first step) and CSV export.

#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "jumptrack/recording/csv_export.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"
#include "recording_test_support.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt::rec;
using jt::rec::test::same;

namespace {

constexpr int kImuRows = 1500;
constexpr int kTruthRows = 150;

void make_source(const std::string& path) {
  RecordingWriter w;
  CHECK_OK(w.open(path));
  CHECK_OK(w.set_meta(meta_key::kSource, "sim"));
  CHECK_OK(w.set_meta(meta_key::kNominalRateHz, 1000));
  CHECK_OK(w.set_meta(meta_key::kConfigToml, "[imu]\nrate_hz = 1000\nmodel = \"a,b\"\n"));
  for (int i = 0; i < kImuRows; ++i) CHECK_OK(w.add_imu(test::imu_sample(i)));
  for (int i = 0; i < kTruthRows; ++i) CHECK_OK(w.add_truth(test::truth_sample(i)));
  for (int i = 0; i < 20; ++i) CHECK_OK(w.add_estimate(test::estimate_row(i)));
  CHECK_OK(w.add_event(5, "gap", "lost, 3 \"samples\""));
  CHECK_OK(w.close());
}

std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string cell; std::getline(ss, cell, ',');) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

}  // namespace

TEST_GROUP(RecordingCopy) { test::TempDir dir; };

TEST(RecordingCopy, CopiesMetaImuTruthButNotEstimates) {
  const std::string in = dir.file("in.db");
  const std::string out = dir.file("out.db");
  make_source(in);

  RecordingReader src;
  CHECK_OK(src.open(in));
  {
    RecordingWriter w;
    CHECK_OK(w.open(out));
    CHECK_OK(w.add_estimate(test::estimate_row(0)));  // pending rows are committed first
    CHECK_OK(copy_meta_truth_imu(src, w));
    CHECK_OK(w.set_meta(meta_key::kConfigToml, "[filter]\n"));  // the filter's own config
    for (int i = 1; i < 5; ++i) CHECK_OK(w.add_estimate(test::estimate_row(i)));
    CHECK_OK(w.close());
  }

  RecordingReader r;
  CHECK_OK(r.open(out));
  auto imu = r.read_imu();
  CHECK_OK(imu);
  LONGS_EQUAL(kImuRows, imu.value().size());
  for (int i = 0; i < kImuRows; i += 97) {
    const auto want = test::imu_sample(i);
    const auto& g = imu.value()[static_cast<std::size_t>(i)];
    CHECK_TRUE(g.time_ns == want.time_ns);
    CHECK_TRUE(same(g.accel_sensor_mps2[1], want.accel_sensor_mps2[1]));
    CHECK_EQUAL(want.has_temperature, g.has_temperature);
    UNSIGNED_LONGS_EQUAL(want.flags, g.flags);
  }
  auto truth = r.read_truth();
  CHECK_OK(truth);
  LONGS_EQUAL(kTruthRows, truth.value().size());
  CHECK_TRUE(
      same(truth.value()[8].accel_global_mps2[0], test::truth_sample(8).accel_global_mps2[0]));
  CHECK_TRUE(truth.value()[77].pos_global_m[2] == test::truth_sample(77).pos_global_m[2]);

  auto est = r.read_estimates();
  CHECK_OK(est);
  LONGS_EQUAL(5, est.value().size());  // only the output's own, none of the input's 20
  CHECK_TRUE(r.count_rows(Table::kEvent).value() == 0);

  auto meta = r.read_meta();
  CHECK_OK(meta);
  STRCMP_EQUAL("sim", meta.value().at(meta_key::kSource).c_str());
  STRCMP_EQUAL("1000", meta.value().at(meta_key::kNominalRateHz).c_str());
  STRCMP_EQUAL("[filter]\n", meta.value().at(meta_key::kConfigToml).c_str());
  STRCMP_EQUAL(std::to_string(kFormatVersion).c_str(),
               meta.value().at(meta_key::kFormatVersion).c_str());
}

TEST(RecordingCopy, RefusesDuplicatesAndSelfCopy) {
  const std::string in = dir.file("in.db");
  make_source(in);
  RecordingReader src;
  CHECK_OK(src.open(in));

  RecordingWriter w;
  CHECK_OK(w.open(dir.file("out.db")));
  CHECK_OK(w.add_imu(test::imu_sample(0)));
  auto s = copy_meta_truth_imu(src, w);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("the destination table imu already has rows", s.message().c_str());
  // The failed copy rolled back completely and the writer still works.
  CHECK_OK(w.add_imu(test::imu_sample(1)));
  CHECK_OK(w.close());
  RecordingReader r;
  CHECK_OK(r.open(dir.file("out.db")));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 2);
  CHECK_TRUE(r.count_rows(Table::kTruth).value() == 0);

  RecordingWriter self;
  WriterOptions o;
  o.mode = OpenMode::kAppend;
  CHECK_OK(self.open(in, o));
  auto t = self.copy_from(src);
  CHECK_FALSE(t.ok());
  STRCMP_CONTAINS("same file", t.message().c_str());
}

TEST(RecordingCopy, CopiesEveryTableOnRequest) {
  const std::string in = dir.file("in.db");
  make_source(in);
  RecordingReader src;
  CHECK_OK(src.open(in));
  {
    RecordingWriter w;
    CHECK_OK(w.open(dir.file("all.db")));
    CHECK_OK(w.copy_from(
        src, kCopyMeta | kCopyImu | kCopyTruth | kCopyEstimate | kCopySmoothed | kCopyEvent));
  }
  RecordingReader r;
  CHECK_OK(r.open(dir.file("all.db")));
  CHECK_TRUE(r.count_rows(Table::kEstimate).value() == 20);
  auto ev = r.read_events();
  CHECK_OK(ev);
  LONGS_EQUAL(1, ev.value().size());
  STRCMP_EQUAL("lost, 3 \"samples\"", ev.value()[0].text.c_str());
}

TEST_GROUP(RecordingCsv) { test::TempDir dir; };

TEST(RecordingCsv, OneFilePerTableWithUnitsInTheHeader) {
  const std::string in = dir.file("in.db");
  make_source(in);
  const std::string out = dir.file("csv");
  auto files = export_csv(in, out);
  CHECK_OK(files);
  // one per table, segment included; the packed tables are in estimate.csv and smoothed.csv
  LONGS_EQUAL(kTableCount - 2, files.value().size());

  const auto imu = read_lines(out + "/imu.csv");
  LONGS_EQUAL(kImuRows + 1, imu.size());
  STRCMP_EQUAL(
      "time_ns,accel_x_mps2,accel_y_mps2,accel_z_mps2,rate_x_radps,rate_y_radps,rate_z_radps,"
      "temperature_c,flags",
      imu[0].c_str());
  // Row i = 3: accel_y NaN -> empty cell; temperature known; flags 0.
  // Row i = 4: temperature unknown -> empty cell; flags has the saturated-z bit.
  for (int i : {3, 4, 6}) {
    const auto want = test::imu_sample(i);
    const auto cells = split(imu[static_cast<std::size_t>(i) + 1]);
    LONGS_EQUAL(9, cells.size());
    STRCMP_EQUAL(std::to_string(want.time_ns).c_str(), cells[0].c_str());
    CHECK_TRUE(static_cast<float>(std::stod(cells[1])) == want.accel_sensor_mps2[0]);
    if (std::isnan(want.accel_sensor_mps2[1])) {
      STRCMP_EQUAL("", cells[2].c_str());
    } else {
      CHECK_TRUE(static_cast<float>(std::stod(cells[2])) == want.accel_sensor_mps2[1]);
    }
    CHECK_TRUE(static_cast<float>(std::stod(cells[6])) == want.rate_sensor_radps[2]);
    if (want.has_temperature) {
      CHECK_TRUE(static_cast<float>(std::stod(cells[7])) == want.temperature_c);
    } else {
      STRCMP_EQUAL("", cells[7].c_str());
    }
    STRCMP_EQUAL(std::to_string(want.flags).c_str(), cells[8].c_str());
  }

  const auto truth = read_lines(out + "/truth.csv");
  LONGS_EQUAL(kTruthRows + 1, truth.size());
  STRCMP_CONTAINS("time_ns,q_w,q_x,q_y,q_z,pos_x_m,", truth[0].c_str());
  const auto t7 = split(truth[8]);
  CHECK_TRUE(std::stod(t7[5]) == test::truth_sample(7).pos_global_m[0]);  // exact round trip

  const auto est = read_lines(out + "/estimate.csv");
  LONGS_EQUAL(21, est.size());
  STRCMP_CONTAINS("time_ns,q_w,q_x,q_y,q_z,accel_x_mps2,", est[0].c_str());
  STRCMP_CONTAINS(",var_pos_x_m2,", est[0].c_str());
  STRCMP_CONTAINS(",zero_velocity,status", est[0].c_str());
  const auto e1 = split(est[2]);  // row 1: pos_x NaN
  LONGS_EQUAL(columns(Table::kEstimate).size(), e1.size());
  STRCMP_EQUAL("", e1[11].c_str());

  const auto sm = read_lines(out + "/smoothed.csv");
  LONGS_EQUAL(1, sm.size());  // header only
  STRCMP_CONTAINS(",segment_id", sm[0].c_str());

  const auto ev = read_lines(out + "/event.csv");
  LONGS_EQUAL(2, ev.size());
  STRCMP_EQUAL("time_ns,kind,text", ev[0].c_str());
  STRCMP_EQUAL("5,gap,\"lost, 3 \"\"samples\"\"\"", ev[1].c_str());

  const auto meta = read_lines(out + "/meta.csv");
  STRCMP_EQUAL("key,value", meta[0].c_str());
  bool found_config = false;
  for (std::size_t i = 0; i < meta.size(); ++i) {
    if (meta[i] == "config_toml,\"[imu]") {  // a quoted multi-line cell
      found_config = true;
      STRCMP_EQUAL("rate_hz = 1000", meta[i + 1].c_str());
      STRCMP_EQUAL("model = \"\"a,b\"\"", meta[i + 2].c_str());
      STRCMP_EQUAL("\"", meta[i + 3].c_str());
    }
  }
  CHECK_TRUE(found_config);
}

TEST(RecordingCsv, RefusesToOverwriteAndCanSkipEmptyTables) {
  const std::string in = dir.file("in.db");
  make_source(in);
  const std::string out = dir.file("csv");
  CHECK_OK(export_csv(in, out));
  auto again = export_csv(in, out);
  CHECK_FALSE(again.ok());
  STRCMP_CONTAINS("meta.csv already exists", again.message().c_str());

  CsvOptions o;
  o.overwrite = true;
  o.skip_empty_tables = true;
  auto files = export_csv(in, dir.file("csv2"), o);
  CHECK_OK(files);
  LONGS_EQUAL(5, files.value().size());  // smoothed is empty
  std::ifstream probe(dir.file("csv2/smoothed.csv"));
  CHECK_FALSE(probe.good());

  auto missing = export_csv(dir.file("nope.db"), out);
  CHECK_FALSE(missing.ok());
  STRCMP_CONTAINS("no such file: ", missing.message().c_str());
}
