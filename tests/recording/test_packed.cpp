// The packed estimate store (format_version 4, EstimateDetail::kDefault): what comes back, what
// it costs, and that files written before it are still read.
#include <sqlite3.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "jumptrack/core/state.hpp"
#include "jumptrack/recording/csv_export.hpp"
#include "jumptrack/recording/packed.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"
#include "recording_test_support.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt::rec;

namespace {

void run_sql(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  CHECK_TRUE(sqlite3_open(path.c_str(), &db) == SQLITE_OK);
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  CHECK_TEXT(rc == SQLITE_OK, err != nullptr ? err : "sqlite3_exec failed");
  sqlite3_free(err);
  sqlite3_close(db);
}

// Sample times: 1 kHz with jitter, one 10 s gap (past a uint32 offset) and a step back in time.
std::int64_t time_of(int i) {
  std::int64_t t = 1'000'000'000'000LL + static_cast<std::int64_t>(i) * 1'000'000 + (i % 7) * 1013;
  if (i >= 700) t += 10'000'000'000LL;
  if (i == 900) t -= 5'000'000;  // not monotone: the block ends, the row is kept
  return t;
}

// State i of row k: fast states vary fast (a sine), slow values linearly in k within the key
// spacing, so linear interpolation between key samples reproduces them up to float rounding.
double state_value(int k, int i) {
  if (jt::rec::packed::is_fast(i)) return std::sin(0.37 * k + i) * (1.0 + i);
  return 0.01 * i + 1e-4 * k;
}
double var_value(int k, int i) { return 1e-6 * (i + 1) + 1e-9 * k; }

EstimateRow row_of(int k) {
  EstimateRow r;
  r.time_ns = time_of(k);
  for (int i = 0; i < jt::state::kSize; ++i) {
    r.state[i] = state_value(k, i);
    r.var[i] = var_value(k, i);
  }
  r.zero_velocity = (k / 40) % 3 == 0;                       // rest phases of 40 rows
  r.status = static_cast<std::uint32_t>((k / 100) % 3) * 4;  // a status that changes
  if (k == 5) r.state[jt::state::kPos.offset] = test::kNaN;
  return r;
}

WriterOptions packed_options() {
  WriterOptions o;
  o.estimate_detail = EstimateDetail::kDefault;
  o.batch_rows = 300;
  return o;
}

constexpr int kRows = 1300;  // blocks of 512, a gap and a step back: seven blocks

void write_rows(const std::string& path, const WriterOptions& o) {
  RecordingWriter w;
  CHECK_OK(w.open(path, o));
  for (int k = 0; k < kRows; ++k) {
    CHECK_OK(w.add_estimate(row_of(k)));
    CHECK_OK(w.add_smoothed(row_of(k), k < 600 ? 3 : 4));
  }
  CHECK_OK(w.close());
}

/// The blocks [first, last) the writer cuts the rows into (at a new segment when `segments`).
std::vector<std::pair<int, int>> blocks_of(bool segments) {
  std::vector<std::pair<int, int>> blocks;
  int start = 0;
  for (int k = 1; k <= kRows; ++k) {
    const bool cut = k == kRows || k - start == packed::kMaxSamples ||
                     time_of(k) < time_of(k - 1) || time_of(k) - time_of(start) > 0xFFFFFFFFLL ||
                     (segments && k == 600);
    if (!cut) continue;
    blocks.emplace_back(start, k);
    start = k;
  }
  return blocks;
}

/// Reading order: blocks by their first time, each in insertion order; whether each row is a
/// key sample of its block.
void expected_order(bool segments, std::vector<int>& order, std::vector<bool>& key) {
  auto blocks = blocks_of(segments);
  std::stable_sort(blocks.begin(), blocks.end(), [](const auto& a, const auto& b) {
    return time_of(a.first) < time_of(b.first);
  });
  order.clear();
  key.assign(kRows, false);
  for (const auto& [first, last] : blocks) {
    std::vector<std::uint16_t> flags;
    for (int k = first; k < last; ++k) {
      const EstimateRow r = row_of(k);
      flags.push_back(static_cast<std::uint16_t>(r.status | (r.zero_velocity ? 0x8000u : 0u)));
    }
    for (int k = first; k < last; ++k) {
      order.push_back(k);
      key[static_cast<std::size_t>(k)] = packed::is_key(k - first, last - first, flags.data());
    }
  }
}

}  // namespace

TEST_GROUP(RecordingPacked) { test::TempDir dir; };

TEST(RecordingPacked, RowsComeBackAsFloat32WithExactTimesFlagsAndSegments) {
  const std::string path = dir.file("p.db");
  write_rows(path, packed_options());
  RecordingReader r;
  CHECK_OK(r.open(path));
  LONGS_EQUAL(4, r.format_version());
  auto est = r.read_estimates();
  CHECK_OK(est);
  LONGS_EQUAL(kRows, est.value().size());
  LONGS_EQUAL(kRows, r.count_rows(Table::kEstimate).value());
  std::vector<int> order;
  std::vector<bool> key;
  expected_order(false, order, key);
  for (std::size_t n = 0; n < est.value().size(); ++n) {
    const int k = order[n];
    const EstimateRow& got = est.value()[n];
    const EstimateRow want = row_of(k);
    CHECK_TRUE(got.time_ns == want.time_ns);
    CHECK_EQUAL(want.zero_velocity, got.zero_velocity);
    CHECK_EQUAL(want.status, got.status);
    for (int i = 0; i < jt::state::kSize; ++i) {
      const double w = static_cast<double>(static_cast<float>(want.state[i]));
      const bool at_key = key[static_cast<std::size_t>(k)];
      if (packed::is_fast(i) || at_key) {
        CHECK_TEXT(test::same(w, got.state[i]), ("state " + std::to_string(i)).c_str());
      } else {  // linear values: the interpolation is exact up to float32 rounding
        DOUBLES_EQUAL(want.state[i], got.state[i], 4e-7 * (std::abs(want.state[i]) + 1e-3));
      }
      if (at_key) {
        CHECK_TRUE(test::same(static_cast<double>(static_cast<float>(want.var[i])), got.var[i]));
      } else {
        DOUBLES_EQUAL(want.var[i], got.var[i], 4e-7 * want.var[i]);
      }
    }
  }
  auto smo = r.read_smoothed();
  CHECK_OK(smo);
  LONGS_EQUAL(kRows, smo.value().size());
  expected_order(true, order, key);
  for (std::size_t n = 0; n < smo.value().size(); ++n) {
    LONGS_EQUAL(order[n] < 600 ? 3 : 4, smo.value()[n].segment_id);
    CHECK_TRUE(smo.value()[n].row.time_ns == time_of(order[n]));
  }
}

TEST(RecordingPacked, InterpolatesSlowValuesLinearlyBetweenKeySamples) {
  // A slow value that is not linear: between two key samples the reader returns the chord.
  const std::string path = dir.file("q.db");
  {
    RecordingWriter w;
    CHECK_OK(w.open(path, packed_options()));
    for (int k = 0; k < 2 * packed::kKeyStride + 1; ++k) {
      EstimateRow row;
      row.time_ns = k * 1'000'000;
      row.state[jt::state::kBiasAccel.offset] = static_cast<double>(k * k);
      // σ = 1e5: the chord's error (at most stride^2 / 4 = 1024) is within 0.1 σ
      row.var[jt::state::kBiasAccel.offset] = 1e10;
      CHECK_OK(w.add_estimate(row));
    }
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto est = r.read_estimates().value();
  const int s = packed::kKeyStride;
  LONGS_EQUAL(2 * s + 1, est.size());
  const int k = s / 2;  // halfway between the keys 0 and s: (0 + s^2) / 2
  DOUBLES_EQUAL(0.5 * s * s, est[static_cast<std::size_t>(k)].state[jt::state::kBiasAccel.offset],
                1e-9);
  DOUBLES_EQUAL(static_cast<double>(s * s), est[static_cast<std::size_t>(s)].state[16], 0.0);
}

TEST(RecordingPacked, KeySamplesAreAddedWhereTheChordWouldMissByMoreThanTheTolerance) {
  // The same parabola with σ = 1 (and a variance that falls as 1 / (1 + k)): the writer adds key
  // samples until every row is within 0.1 σ and 2 % of its variance.
  const std::string path = dir.file("adaptive.db");
  const int b = jt::state::kBiasAccel.offset;
  auto value = [](int k) { return 1e-3 * k * k; };
  auto var = [](int k) { return 1.0 / (1.0 + k); };
  {
    RecordingWriter w;
    CHECK_OK(w.open(path, packed_options()));
    for (int k = 0; k < 500; ++k) {
      EstimateRow row;
      row.time_ns = k * 1'000'000;
      row.state[b] = value(k);
      for (double& v : row.var) v = var(k);
      CHECK_OK(w.add_estimate(row));
    }
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto est = r.read_estimates().value();
  LONGS_EQUAL(500, est.size());
  for (int k = 0; k < 500; ++k) {
    const EstimateRow& got = est[static_cast<std::size_t>(k)];
    DOUBLES_EQUAL(value(k), got.state[b], packed::kStateTolerance * std::sqrt(var(k)) + 1e-6);
    DOUBLES_EQUAL(var(k), got.var[0], packed::kVarianceTolerance * var(k) * 1.001);
  }
}

TEST(RecordingPacked, AVarianceStepAtARestPhaseIsKeptOnBothSides) {
  // The velocity variance drops by 1e6 when a rest starts at row 37 (not a stride multiple):
  // both rows around the step are key samples, read back exactly.
  const std::string path = dir.file("step.db");
  const int vz = jt::state::kVel.offset + 2;
  {
    RecordingWriter w;
    CHECK_OK(w.open(path, packed_options()));
    for (int k = 0; k < 100; ++k) {
      EstimateRow row;
      row.time_ns = k * 1'000'000;
      row.zero_velocity = k >= 37;
      row.var[vz] = k >= 37 ? 1e-8 : 1e-2;
      CHECK_OK(w.add_estimate(row));
    }
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto est = r.read_estimates().value();
  for (int k = 0; k < 100; ++k)
    DOUBLES_EQUAL(k >= 37 ? 1e-8 : 1e-2, est[static_cast<std::size_t>(k)].var[vz],
                  (k >= 37 ? 1e-8 : 1e-2) * 1e-6);
}

TEST(RecordingPacked, CostsWhatItsLayoutSaysAndAFractionOfTheFullDetail) {
  // 20 000 rows at 1 kHz in one segment: blocks of 512, a key sample every 64 and at each end
  // of a rest phase.
  const int rows = 20000;
  const auto write = [&](const std::string& path, EstimateDetail detail) {
    WriterOptions o = packed_options();
    o.estimate_detail = detail;
    RecordingWriter w;
    CHECK_OK(w.open(path, o));
    for (int k = 0; k < rows; ++k) {
      EstimateRow row = row_of(k);
      row.time_ns = k * 1'000'000LL;
      row.status = 0;
      row.zero_velocity = (k / 1000) % 2 == 0;  // 1 s rest, 1 s moving
      CHECK_OK(w.add_estimate(row));
    }
    CHECK_OK(w.close());
  };
  const std::string none = dir.file("none.db"), full = dir.file("full.db"),
                    packed_path = dir.file("packed.db");
  write(none, EstimateDetail::kFull);
  run_sql(none, "DELETE FROM estimate; VACUUM;");
  write(full, EstimateDetail::kFull);
  write(packed_path, EstimateDetail::kDefault);
  const auto size_of = [](const std::string& p) {
    return static_cast<double>(std::filesystem::file_size(p));
  };
  const int blocks = (rows + packed::kMaxSamples - 1) / packed::kMaxSamples;
  double layout = 0;  // bytes the blobs hold: offset 4 + flags 2 + fast 40 per sample, keys 160
  for (int b = 0; b < blocks; ++b) {
    const int first = b * packed::kMaxSamples;
    const int n = std::min(packed::kMaxSamples, rows - first);
    std::vector<std::uint16_t> flags;
    for (int k = first; k < first + n; ++k) flags.push_back((k / 1000) % 2 == 0 ? 0x8000 : 0);
    int keys = 0;
    for (int i = 0; i < n; ++i) keys += packed::is_key(i, n, flags.data()) ? 1 : 0;
    layout += n * (4.0 + 2.0 + 4.0 * packed::kFastCount) + keys * (2.0 + 4.0 * packed::kSlowCount);
  }
  const double packed_bytes = size_of(packed_path) - size_of(none);
  // SQLite adds a page's tail per block row (at most 4 KB) and a few bytes per row
  CHECK_TEXT(packed_bytes <= layout + blocks * 4096.0,
             (std::to_string(packed_bytes) + " > " + std::to_string(layout)).c_str());
  CHECK_TEXT(size_of(full) - size_of(none) > 8 * packed_bytes,
             std::to_string(size_of(full) - size_of(none)).c_str());
}

TEST(RecordingPacked, StatusAboveBit14IsRefusedWithTheKey) {
  RecordingWriter w;
  CHECK_OK(w.open(dir.file("s.db"), packed_options()));
  EstimateRow row;
  row.status = 1u << 15;
  const Status s = w.add_estimate(row);
  CHECK_FALSE(s.ok());
  CHECK_TRUE(s.message().find("estimate_detail") != std::string::npos);
  CHECK_OK(w.close());
}

TEST(RecordingPacked, FlushWritesThePartialBlockAndCsvHasEveryRow) {
  const std::string path = dir.file("f.db");
  RecordingWriter w;
  CHECK_OK(w.open(path, packed_options()));
  for (int k = 0; k < 10; ++k) CHECK_OK(w.add_estimate(row_of(k)));
  LONGS_EQUAL(10, w.pending_rows());
  CHECK_OK(w.flush());
  LONGS_EQUAL(0, w.pending_rows());
  {
    RecordingReader r;  // a reader while the writer is open sees the committed block
    CHECK_OK(r.open(path));
    LONGS_EQUAL(10, r.read_estimates().value().size());
  }
  for (int k = 10; k < 20; ++k) CHECK_OK(w.add_estimate(row_of(k)));
  CHECK_OK(w.close());
  auto files = export_csv(path, dir.file("csv"));
  CHECK_OK(files);
  std::ifstream csv(dir.file("csv") + "/estimate.csv");
  std::string line;
  int lines = 0;
  std::getline(csv, line);
  CHECK_TRUE(line.rfind("time_ns,q_w,", 0) == 0);
  while (std::getline(csv, line)) ++lines;
  LONGS_EQUAL(20, lines);
  for (const auto& f : files.value()) CHECK_TRUE(f.find("packed") == std::string::npos);
}

TEST(RecordingPacked, Version3FileIsReadCopiedAndExportedExactly) {
  // A format_version 3 file as the previous build wrote it: REAL columns, no packed tables.
  const std::string old_path = dir.file("v3.db");
  WriterOptions o;
  o.estimate_detail = EstimateDetail::kFull;
  write_rows(old_path, o);
  run_sql(old_path,
          "DROP TABLE estimate_packed; DROP TABLE smoothed_packed; "
          "UPDATE meta SET value = '3' WHERE key = 'format_version';");
  RecordingReader r;
  CHECK_OK(r.open(old_path));
  LONGS_EQUAL(3, r.format_version());
  CHECK_FALSE(r.has_table(Table::kEstimatePacked));
  auto est = r.read_estimates();
  CHECK_OK(est);
  LONGS_EQUAL(kRows, est.value().size());
  const EstimateRow want = row_of(17);  // exact doubles
  for (int i = 0; i < jt::state::kSize; ++i) {
    CHECK_TRUE(test::same(want.state[i], est.value()[17].state[i]));
    CHECK_TRUE(test::same(want.var[i], est.value()[17].var[i]));
  }
  LONGS_EQUAL(kRows, r.read_smoothed().value().size());
  // copied into a version 4 file (the filter command copies meta/imu/truth; estimates too here)
  const std::string new_path = dir.file("v4.db");
  {
    RecordingWriter w;
    CHECK_OK(w.open(new_path, packed_options()));
    CHECK_OK(w.copy_from(r, kCopyMeta | kCopyEstimate | kCopySmoothed));
    CHECK_OK(w.close());
  }
  RecordingReader r2;
  CHECK_OK(r2.open(new_path));
  LONGS_EQUAL(kFormatVersion, r2.format_version());
  LONGS_EQUAL(kRows, r2.read_estimates().value().size());
  CsvOptions co;
  co.skip_empty_tables = false;
  auto files = export_csv(old_path, dir.file("csv3"), co);
  CHECK_OK(files);
  LONGS_EQUAL(9, files.value().size());  // the nine tables of version 3
}

TEST(RecordingPacked, TimeRangeIsTheFirstAndLastRow) {
  const std::string path = dir.file("t.db");
  {
    RecordingWriter w;
    CHECK_OK(w.open(path));
    for (int k : {5, 1, 9, 3}) {  // out of order: the range is min and max, not first and last
      jt::ImuSample s;
      s.time_ns = 1000LL * k;
      CHECK_OK(w.add_imu(s));
    }
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  auto range = r.time_range(Table::kImu);
  CHECK_OK(range);
  CHECK_TRUE(range.value().first == 1000 && range.value().second == 9000);
  auto none = r.time_range(Table::kTruth);  // empty: last < first
  CHECK_OK(none);
  CHECK_TRUE(none.value().second < none.value().first);
}
