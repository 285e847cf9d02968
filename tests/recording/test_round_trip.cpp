// Write every table, read it back, compare value by value (NaN -> NULL -> NaN included).

#include <cstring>
#include <string>
#include <vector>

#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"
#include "jumptrack/core/constants.hpp"
#include "recording_test_support.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt::rec;
using jt::rec::test::same;

namespace {

void check_same_estimate(const EstimateRow& want, const EstimateRow& got) {
  CHECK_TRUE(want.time_ns == got.time_ns);
  for (int k = 0; k < jt::state::kSize; ++k) {
    CHECK_TEXT(same(want.state[k], got.state[k]), state_column(k).c_str());
    CHECK_TEXT(same(want.var[k], got.var[k]), variance_column(k).c_str());
  }
  CHECK_EQUAL(want.zero_velocity, got.zero_velocity);
  UNSIGNED_LONGS_EQUAL(want.status, got.status);
}

}  // namespace

TEST_GROUP(RecordingRoundTrip) {
  test::TempDir dir;
  std::string path;
  void setup() override { path = dir.file("round_trip.db"); }
};

TEST(RecordingRoundTrip, ImuIdenticalIncludingNaNFlagsAndUnknownTemperature) {
  constexpr int kRows = 2500;  // more than one batch of 1024
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    for (int i = 0; i < kRows; ++i) CHECK_OK(w.add_imu(test::imu_sample(i)));
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto got = r.read_imu();
  CHECK_OK(got);
  LONGS_EQUAL(kRows, got.value().size());
  int nan_rows = 0;
  int no_temp = 0;
  int gaps = 0;
  for (int i = 0; i < kRows; ++i) {
    const auto want = test::imu_sample(i);
    const auto& g = got.value()[static_cast<std::size_t>(i)];
    CHECK_TRUE(want.time_ns == g.time_ns);
    for (int a = 0; a < 3; ++a) {
      CHECK_TRUE(same(want.accel_sensor_mps2[a], g.accel_sensor_mps2[a]));
      CHECK_TRUE(same(want.rate_sensor_radps[a], g.rate_sensor_radps[a]));
    }
    CHECK_EQUAL(want.has_temperature, g.has_temperature);
    if (want.has_temperature) CHECK_TRUE(want.temperature_c == g.temperature_c);
    UNSIGNED_LONGS_EQUAL(want.flags, g.flags);
    nan_rows += std::isnan(g.accel_sensor_mps2[1]) ? 1 : 0;
    no_temp += g.has_temperature ? 0 : 1;
    gaps += (g.flags & jt::kFlagGapBefore) != 0 ? 1 : 0;
  }
  CHECK_TRUE(nan_rows > 0 && no_temp > 0 && gaps > 0);  // the data exercised every case
  auto n = r.count_rows(Table::kImu);
  CHECK_OK(n);
  CHECK_TRUE(n.value() == kRows);
  CHECK_OK(r.check_imu_not_empty());
}

TEST(RecordingRoundTrip, TruthIdentical) {
  constexpr int kRows = 300;
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    for (int i = 0; i < kRows; ++i) CHECK_OK(w.add_truth(test::truth_sample(i)));
  }  // the destructor closes (and commits)
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto got = r.read_truth();
  CHECK_OK(got);
  LONGS_EQUAL(kRows, got.value().size());
  for (int i = 0; i < kRows; ++i) {
    const auto want = test::truth_sample(i);
    const auto& g = got.value()[static_cast<std::size_t>(i)];
    CHECK_TRUE(want.time_ns == g.time_ns);
    for (int k = 0; k < 4; ++k) CHECK_TRUE(same(want.quat[k], g.quat[k]));
    for (int a = 0; a < 3; ++a) {
      CHECK_TRUE(same(want.pos_global_m[a], g.pos_global_m[a]));
      CHECK_TRUE(same(want.vel_global_mps[a], g.vel_global_mps[a]));
      CHECK_TRUE(same(want.accel_global_mps2[a], g.accel_global_mps2[a]));
      CHECK_TRUE(same(want.rate_sensor_radps[a], g.rate_sensor_radps[a]));
    }
    CHECK_EQUAL(want.at_rest, g.at_rest);
  }
  CHECK_TRUE(std::isnan(got.value()[8].accel_global_mps2[0]));
}

TEST(RecordingRoundTrip, EstimateAndSmoothedIdentical) {
  constexpr int kRows = 200;
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    for (int i = 0; i < kRows; ++i) CHECK_OK(w.add_estimate(test::estimate_row(i)));
    // The smoother writes segments backwards in time; the reader returns time order.
    for (int i = kRows - 1; i >= 0; --i) CHECK_OK(w.add_smoothed(test::estimate_row(i), i / 50));
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto est = r.read_estimates();
  CHECK_OK(est);
  LONGS_EQUAL(kRows, est.value().size());
  auto sm = r.read_smoothed();
  CHECK_OK(sm);
  LONGS_EQUAL(kRows, sm.value().size());
  for (int i = 0; i < kRows; ++i) {
    const auto want = test::estimate_row(i);
    check_same_estimate(want, est.value()[static_cast<std::size_t>(i)]);
    check_same_estimate(want, sm.value()[static_cast<std::size_t>(i)].row);
    CHECK_TRUE(sm.value()[static_cast<std::size_t>(i)].segment_id == i / 50);
  }
  CHECK_TRUE(std::isnan(est.value()[1].state[10]));
  CHECK_TRUE(std::isnan(est.value()[2].var[24]));
}

TEST(RecordingRoundTrip, SegmentsIdentical) {
  std::vector<SegmentRow> want(3);
  for (int i = 0; i < 3; ++i) {
    SegmentRow& g = want[static_cast<std::size_t>(i)];
    g.segment_id = i;
    g.start_ns = 1'000'000'000LL * i + 7;
    g.end_ns = g.start_ns + 2'500'000'000LL;
    g.moving_start_ns = g.start_ns + 200'000'000;
    g.moving_end_ns = g.end_ns - 200'000'000;
    g.samples = 2501 + i;
    g.duration_s = 2.5;
    g.moving_duration_s = 2.1 + 0.1 * i;
    for (int a = 0; a < 3; ++a) {
      g.displacement_global_m[a] = 0.01 * (a + 1) * (i + 1) - 0.025;
      g.sigma_displacement_global_m[a] = 1e-3 * (a + 1);
    }
    g.displacement_m = 0.123456789012345 * (i + 1);
    g.sigma_displacement_m = i == 1 ? test::kNaN : 0.0017;
    g.peak_height_m = 0.3 + 1e-4 * i;
    g.sigma_peak_height_m = 0.0011;
    g.peak_time_ns = g.start_ns + 1'234'567'891;
    g.smoothed = i != 1;
    g.truncated = i == 2;
  }
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    for (int i = 2; i >= 0; --i) CHECK_OK(w.add_segment(want[static_cast<std::size_t>(i)]));
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  CHECK_TRUE(r.has_table(Table::kSegment));
  auto got = r.read_segments();
  CHECK_OK(got);
  LONGS_EQUAL(3, got.value().size());
  for (std::size_t i = 0; i < 3; ++i) {  // time order, every field exact
    const SegmentRow& a = want[i];
    const SegmentRow& b = got.value()[i];
    CHECK_TRUE(a.segment_id == b.segment_id && a.start_ns == b.start_ns && a.end_ns == b.end_ns);
    CHECK_TRUE(a.moving_start_ns == b.moving_start_ns && a.moving_end_ns == b.moving_end_ns);
    CHECK_TRUE(a.samples == b.samples && a.peak_time_ns == b.peak_time_ns);
    CHECK_TRUE(a.smoothed == b.smoothed && a.truncated == b.truncated);
    for (int k = 0; k < 3; ++k) {
      CHECK_TRUE(same(a.displacement_global_m[k], b.displacement_global_m[k]));
      CHECK_TRUE(same(a.sigma_displacement_global_m[k], b.sigma_displacement_global_m[k]));
    }
    CHECK_TRUE(same(a.duration_s, b.duration_s) && same(a.moving_duration_s, b.moving_duration_s));
    CHECK_TRUE(same(a.displacement_m, b.displacement_m) &&
               same(a.sigma_displacement_m, b.sigma_displacement_m));
    CHECK_TRUE(same(a.peak_height_m, b.peak_height_m) &&
               same(a.sigma_peak_height_m, b.sigma_peak_height_m));
  }
}

TEST(RecordingRoundTrip, EventsIdenticalInTimeOrder) {
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    CHECK_OK(w.add_event(2000, "saturation", "accel z saturated, 3 samples"));
    CHECK_OK(w.add_event(1000, "gap", "12 samples lost before t=1000 ns"));
    CHECK_OK(w.add_event(3000, "error", "text with, comma \"quotes\"\nand a newline"));
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto ev = r.read_events();
  CHECK_OK(ev);
  LONGS_EQUAL(3, ev.value().size());
  CHECK_TRUE(ev.value()[0].time_ns == 1000);
  STRCMP_EQUAL("gap", ev.value()[0].kind.c_str());
  STRCMP_EQUAL("12 samples lost before t=1000 ns", ev.value()[0].text.c_str());
  STRCMP_EQUAL("saturation", ev.value()[1].kind.c_str());
  STRCMP_EQUAL("text with, comma \"quotes\"\nand a newline", ev.value()[2].text.c_str());
}

TEST(RecordingRoundTrip, StreamingReadStopsEarly) {
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    for (int i = 0; i < 100; ++i) CHECK_OK(w.add_imu(test::imu_sample(i)));
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  int seen = 0;
  CHECK_OK(r.for_each_imu([&](const jt::ImuSample&) { return ++seen < 10; }));
  LONGS_EQUAL(10, seen);
}

TEST(RecordingRoundTrip, ColumnNamesCarryUnits) {
  STRCMP_EQUAL("q_w", state_column(0).c_str());
  STRCMP_EQUAL("accel_x_mps2", state_column(4).c_str());
  STRCMP_EQUAL("vel_x_mps", state_column(7).c_str());
  STRCMP_EQUAL("pos_x_m", state_column(10).c_str());
  STRCMP_EQUAL("rate_x_radps", state_column(13).c_str());
  STRCMP_EQUAL("bias_accel_x_mps2", state_column(16).c_str());
  STRCMP_EQUAL("bias_rate_z_radps", state_column(21).c_str());
  STRCMP_EQUAL("scale_accel_z", state_column(24).c_str());
  STRCMP_EQUAL("var_q_w", variance_column(0).c_str());
  STRCMP_EQUAL("var_accel_y_m2ps4", variance_column(5).c_str());
  STRCMP_EQUAL("var_vel_z_m2ps2", variance_column(9).c_str());
  STRCMP_EQUAL("var_pos_x_m2", variance_column(10).c_str());
  STRCMP_EQUAL("var_rate_x_rad2ps2", variance_column(13).c_str());
  STRCMP_EQUAL("var_scale_accel_x", variance_column(22).c_str());
  LONGS_EQUAL(1 + 2 * jt::state::kSize + 2, columns(Table::kEstimate).size());
  LONGS_EQUAL(columns(Table::kEstimate).size() + 1, columns(Table::kSmoothed).size());
  STRCMP_EQUAL("segment_id", columns(Table::kSmoothed).back().name.c_str());
}

TEST_GROUP(RecordingMeta) {
  test::TempDir dir;
  std::string path;
  void setup() override { path = dir.file("meta.db"); }
};

TEST(RecordingMeta, TypedValuesRoundTrip) {
  const std::string toml = "[filter]\nsigma_a = 0.5 # m/s^2\n\n[rest]\nwindow = 32\n";
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    CHECK_OK(w.set_meta(meta_key::kSource, source::kSim));
    CHECK_OK(w.set_meta(meta_key::kSensorModel, std::string("ICM-42688-P")));
    CHECK_OK(w.set_meta(meta_key::kNominalRateHz, 1000));
    CHECK_OK(w.set_meta(meta_key::kGravity, jt::kStandardGravity_mps2));
    CHECK_OK(w.set_meta(meta_key::kConfigToml, toml));
    CHECK_OK(w.set_meta("tenth", 0.1));
    CHECK_OK(w.set_meta("tiny", 4.9406564584124654e-324));
    CHECK_OK(w.set_meta("not_a_number", test::kNaN));
    CHECK_OK(w.set_meta("big", std::int64_t{-9'000'000'000'000'000'000LL}));
    CHECK_OK(w.set_meta("count", 42u));
    CHECK_OK(w.set_meta("flag", true));
    CHECK_OK(w.set_meta("replaced", "first"));
    CHECK_OK(w.set_meta("replaced", "second"));
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  LONGS_EQUAL(kFormatVersion, r.format_version());
  auto rate = r.get_meta_int(meta_key::kNominalRateHz);
  CHECK_OK(rate);
  CHECK_TRUE(rate.value() == 1000);
  auto g = r.get_meta_double(meta_key::kGravity);
  CHECK_OK(g);
  CHECK_TRUE(g.value() == jt::kStandardGravity_mps2);
  auto tenth = r.get_meta(meta_key::kSource);
  CHECK_OK(tenth);
  STRCMP_EQUAL("sim", tenth.value().c_str());
  CHECK_TRUE(r.get_meta_double("tenth").value() == 0.1);
  STRCMP_EQUAL("0.1", r.get_meta("tenth").value().c_str());
  CHECK_TRUE(r.get_meta_double("tiny").value() == 4.9406564584124654e-324);
  CHECK_TRUE(std::isnan(r.get_meta_double("not_a_number").value()));
  CHECK_TRUE(r.get_meta_int("big").value() == -9'000'000'000'000'000'000LL);
  STRCMP_EQUAL(toml.c_str(), r.get_meta(meta_key::kConfigToml).value().c_str());
  CHECK_TRUE(r.get_meta_int("count").value() == 42);
  STRCMP_EQUAL("1", r.get_meta("flag").value().c_str());

  auto all = r.read_meta();
  CHECK_OK(all);
  STRCMP_EQUAL("second", all.value().at("replaced").c_str());
  STRCMP_EQUAL(std::to_string(kFormatVersion).c_str(),
               all.value().at(meta_key::kFormatVersion).c_str());
  // Written by the writer itself:
  CHECK_TRUE(all.value().count(meta_key::kCreatedUtc) == 1);
  CHECK_TRUE(all.value().count(meta_key::kUnits) == 1);
  CHECK_TRUE(all.value().count(meta_key::kAxisConvention) == 1);
  CHECK_TRUE(all.value().count(meta_key::kSoftwareVersion) == 1);
  LONGS_EQUAL(20, all.value().at(meta_key::kCreatedUtc).size());  // 2024-01-02T03:04:05Z
}

TEST(RecordingMeta, WrongTypeAndMissingKeyNameTheProblem) {
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    CHECK_OK(w.set_meta("rate", 1000.5));
    CHECK_OK(w.set_meta("word", "abc"));
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto i = r.get_meta_int("rate");
  CHECK_FALSE(i.ok());
  STRCMP_CONTAINS("meta.rate is '1000.5', expected an integer", i.message().c_str());
  auto d = r.get_meta_double("word");
  CHECK_FALSE(d.ok());
  STRCMP_CONTAINS("meta.word is 'abc', expected a number", d.message().c_str());
  auto m = r.get_meta("nominal_rate_hz");
  CHECK_FALSE(m.ok());
  STRCMP_CONTAINS("has no meta key 'nominal_rate_hz'", m.message().c_str());
  STRCMP_CONTAINS(path.c_str(), m.message().c_str());
  STRCMP_CONTAINS("format_version", m.message().c_str());  // lists the keys present
}

TEST(RecordingMeta, FormatVersionIsManagedByTheWriter) {
  RecordingWriter w;
  CHECK_OK(w.open(path));
  auto s = w.set_meta(meta_key::kFormatVersion, 2);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("format_version is written by RecordingWriter", s.message().c_str());
  CHECK_FALSE(w.set_meta("", "x").ok());
}

TEST(RecordingMeta, TrueSensorErrorsRoundTrip) {
  jt::SensorErrors e;
  for (int a = 0; a < 3; ++a) {
    e.bias_accel_mps2[a] = 0.05 * (a + 1);
    e.scale_accel[a] = 1.0 + 0.001 * (a + 1);
    e.bias_rate_radps[a] = -0.002 * (a + 1);
    e.scale_rate[a] = 1.0 - 0.003 * (a + 1);
    e.misalignment_accel_rad[a] = 1e-3 * (a + 1);
  }
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    CHECK_OK(w.set_true_sensor_errors(e));
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  STRCMP_EQUAL("0.05", r.get_meta("true_bias_accel_x_mps2").value().c_str());
  CHECK_OK(r.get_meta("true_scale_accel_z"));
  CHECK_OK(r.get_meta("true_bias_rate_y_radps"));
  CHECK_OK(r.get_meta("true_misalignment_accel_xy_rad"));
  auto got = r.true_sensor_errors();
  CHECK_OK(got);
  for (int a = 0; a < 3; ++a) {
    CHECK_TRUE(got.value().bias_accel_mps2[a] == e.bias_accel_mps2[a]);
    CHECK_TRUE(got.value().scale_accel[a] == e.scale_accel[a]);
    CHECK_TRUE(got.value().bias_rate_radps[a] == e.bias_rate_radps[a]);
    CHECK_TRUE(got.value().scale_rate[a] == e.scale_rate[a]);
    CHECK_TRUE(got.value().misalignment_accel_rad[a] == e.misalignment_accel_rad[a]);
  }
}

TEST(RecordingMeta, BoardRecordingHasNoTrueSensorErrors) {
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    CHECK_OK(w.set_meta(meta_key::kSource, "board"));
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto got = r.true_sensor_errors();
  CHECK_FALSE(got.ok());
  STRCMP_CONTAINS("true_bias_accel_x_mps2", got.message().c_str());
  STRCMP_CONTAINS("only for simulated recordings", got.message().c_str());
}
