// Every clear error: overwrite refusal, missing file, non-SQLite file, SQLite without meta,
// meta without format_version, wrong format version, damaged schema, empty imu, misuse.
#include <sqlite3.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "jumptrack/recording/csv_export.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"
#include "recording_test_support.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt::rec;

namespace {

/// Runs SQL on a file with the plain SQLite API (to build foreign or damaged files).
void run_sql(const std::string& path, const char* sql) {
  sqlite3* db = nullptr;
  LONGS_EQUAL(SQLITE_OK, sqlite3_open(path.c_str(), &db));
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql, nullptr, nullptr, &err);
  const std::string msg = err != nullptr ? err : "";
  sqlite3_free(err);
  sqlite3_close(db);
  CHECK_TEXT(rc == SQLITE_OK, msg.c_str());
}

void make_recording(const std::string& path) {
  RecordingWriter w;
  CHECK_OK(w.open(path));
  CHECK_OK(w.add_imu(test::imu_sample(0)));
  CHECK_OK(w.close());
}

}  // namespace

TEST_GROUP(RecordingErrors) { test::TempDir dir; };

TEST(RecordingErrors, RefusesToOverwriteAnExistingFile) {
  const std::string path = dir.file("keep.db");
  make_recording(path);
  RecordingWriter w;
  auto s = w.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS((path + " already exists: refusing to overwrite").c_str(), s.message().c_str());
  STRCMP_CONTAINS("(pass --overwrite to replace it, or choose another -o)", s.message().c_str());
  CHECK_TRUE(s.code == jt::ErrorCode::kOutputRefused);
  CHECK_FALSE(w.is_open());
  // The existing recording is untouched.
  RecordingReader r;
  CHECK_OK(r.open(path));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 1);
}

TEST(RecordingErrors, RefusesToOverwriteAnyExistingFile) {
  const std::string path = dir.file("notes.txt");
  { std::ofstream(path) << "precious notes\n"; }
  RecordingWriter w;
  CHECK_FALSE(w.open(path).ok());
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  STRCMP_EQUAL("precious notes", line.c_str());
}

TEST(RecordingErrors, OverwriteModeStartsAFreshRecording) {
  const std::string path = dir.file("again.db");
  make_recording(path);
  {
    RecordingWriter w;
    WriterOptions o;
    o.mode = OpenMode::kOverwrite;
    CHECK_OK(w.open(path, o));
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 0);
  auto s = r.check_imu_not_empty();
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS((path + " has no IMU samples (table imu is empty)").c_str(), s.message().c_str());
}

TEST(RecordingErrors, AppendModeAddsRows) {
  const std::string path = dir.file("append.db");
  make_recording(path);
  {
    RecordingWriter w;
    WriterOptions o;
    o.mode = OpenMode::kAppend;
    CHECK_OK(w.open(path, o));
    CHECK_OK(w.add_imu(test::imu_sample(1)));
    CHECK_OK(w.add_smoothed(test::estimate_row(1), 7));
    CHECK_OK(w.close());
  }
  RecordingReader r;
  CHECK_OK(r.open(path));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 2);
  CHECK_TRUE(r.count_rows(Table::kSmoothed).value() == 1);

  RecordingWriter w;
  WriterOptions o;
  o.mode = OpenMode::kAppend;
  auto s = w.open(dir.file("absent.db"), o);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("no such file: ", s.message().c_str());
}

TEST(RecordingErrors, PageSizeIsSetOnANewFileAndABadOneIsRefused) {
  auto page_size = [](const std::string& path) {
    sqlite3* db = nullptr;
    LONGS_EQUAL(SQLITE_OK, sqlite3_open(path.c_str(), &db));
    sqlite3_stmt* st = nullptr;
    LONGS_EQUAL(SQLITE_OK, sqlite3_prepare_v2(db, "PRAGMA page_size", -1, &st, nullptr));
    LONGS_EQUAL(SQLITE_ROW, sqlite3_step(st));
    const long size = static_cast<long>(sqlite3_column_int64(st, 0));
    sqlite3_finalize(st);
    sqlite3_close(db);
    return size;
  };
  make_recording(dir.file("default.db"));
  LONGS_EQUAL(8192, page_size(dir.file("default.db")));
  for (const bool atomic : {false, true}) {
    const std::string path = dir.file(atomic ? "small_atomic.db" : "small.db");
    RecordingWriter w;
    WriterOptions o;
    o.page_size_bytes = 4096;
    o.atomic = atomic;
    CHECK_OK(w.open(path, o));
    CHECK_OK(w.add_imu(test::imu_sample(0)));
    CHECK_OK(w.close());
    LONGS_EQUAL(4096, page_size(path));
    RecordingReader r;
    CHECK_OK(r.open(path));
    CHECK_TRUE(r.count_rows(Table::kImu).value() == 1);
  }
  RecordingWriter w;
  WriterOptions o;
  o.page_size_bytes = 5000;
  auto s = w.open(dir.file("bad_page.db"), o);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("page_size_bytes 5000 is not a power of 2 from 512 to 65536",
                  s.message().c_str());
  std::ifstream left(dir.file("bad_page.db"));
  CHECK_FALSE(left.good());
}

TEST(RecordingErrors, MissingFile) {
  const std::string path = dir.file("nothing_here.db");
  RecordingReader r;
  auto s = r.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_EQUAL(("no such file: " + path).c_str(), s.message().c_str());
  CHECK_FALSE(r.is_open());
}

TEST(RecordingErrors, DirectoryIsNotARecording) {
  RecordingReader r;
  auto s = r.open(dir.path());
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("is a directory", s.message().c_str());
}

TEST(RecordingErrors, NotASQLiteFile) {
  const std::string path = dir.file("imu.csv");
  {
    std::ofstream out(path);
    out << "time_ns,accel_x_mps2,accel_y_mps2,accel_z_mps2\n";
    for (int i = 0; i < 50; ++i) out << i << ",0.1,0.2,9.8\n";
  }
  RecordingReader r;
  auto s = r.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS((path + " is not a jumptrack recording (not a SQLite database").c_str(),
                  s.message().c_str());
  CHECK_FALSE(r.is_open());

  const std::string tiny = dir.file("tiny.bin");
  { std::ofstream(tiny) << "hi"; }
  auto t = r.open(tiny);
  CHECK_FALSE(t.ok());
  STRCMP_CONTAINS((tiny + " is not a jumptrack recording").c_str(), t.message().c_str());
}

TEST(RecordingErrors, EmptyFileIsNotARecording) {
  const std::string path = dir.file("empty.db");
  { std::ofstream out(path); }
  RecordingReader r;
  auto s = r.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS((path + " is not a jumptrack recording (no meta.format_version)").c_str(),
                  s.message().c_str());
}

TEST(RecordingErrors, SQLiteFileWithoutMeta) {
  const std::string path = dir.file("other.sqlite");
  run_sql(path, "CREATE TABLE samples (t INTEGER, x REAL); INSERT INTO samples VALUES (1, 2.0);");
  RecordingReader r;
  auto s = r.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS((path + " is not a jumptrack recording (no meta.format_version)").c_str(),
                  s.message().c_str());
  STRCMP_CONTAINS("tables found: samples", s.message().c_str());
}

TEST(RecordingErrors, MetaWithoutFormatVersion) {
  const std::string path = dir.file("no_version.db");
  run_sql(path,
          "CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT);"
          "INSERT INTO meta VALUES ('source', 'board');");
  RecordingReader r;
  auto s = r.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS((path + " is not a jumptrack recording (no meta.format_version)").c_str(),
                  s.message().c_str());
}

TEST(RecordingErrors, UnsupportedFormatVersion) {
  const std::string path = dir.file("future.db");
  make_recording(path);
  run_sql(path, "UPDATE meta SET value = '99' WHERE key = 'format_version';");
  RecordingReader r;
  auto s = r.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS(
      (path +
       " has recording format_version 99, but this build supports "
       "format_version " +
       std::to_string(kOldestReadableFormatVersion) + ".." + std::to_string(kFormatVersion))
          .c_str(),
      s.message().c_str());
  STRCMP_CONTAINS("newer jumptrack", s.message().c_str());

  run_sql(path, "UPDATE meta SET value = 'one' WHERE key = 'format_version';");
  auto t = r.open(path);
  CHECK_FALSE(t.ok());
  STRCMP_CONTAINS("meta.format_version is 'one', expected an integer", t.message().c_str());

  // Appending to it is refused as well.
  RecordingWriter w;
  WriterOptions o;
  o.mode = OpenMode::kAppend;
  CHECK_FALSE(w.open(path, o).ok());
}

TEST(RecordingErrors, MissingTableOrColumnIsNamed) {
  const std::string path = dir.file("damaged.db");
  make_recording(path);
  run_sql(path, "ALTER TABLE imu DROP COLUMN temperature_c;");
  RecordingReader r;
  auto s = r.open(path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("table imu has no column temperature_c", s.message().c_str());
  STRCMP_CONTAINS("expects: time_ns, accel_x_mps2", s.message().c_str());
  STRCMP_CONTAINS("found: time_ns, accel_x_mps2", s.message().c_str());

  const std::string path2 = dir.file("damaged2.db");
  make_recording(path2);
  run_sql(path2, "DROP TABLE truth;");
  auto t = r.open(path2);
  CHECK_FALSE(t.ok());
  STRCMP_CONTAINS("table truth is missing", t.message().c_str());
}

TEST(RecordingErrors, CallsOnAClosedWriterOrReaderFailCleanly) {
  RecordingWriter w;
  auto s = w.add_imu(test::imu_sample(0));
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("no recording is open", s.message().c_str());
  CHECK_OK(w.close());  // closing a closed writer is fine
  CHECK_FALSE(w.flush().ok());

  RecordingReader r;
  auto imu = r.read_imu();
  CHECK_FALSE(imu.ok());
  STRCMP_CONTAINS("no recording is open", imu.message().c_str());

  const std::string path = dir.file("twice.db");
  CHECK_OK(w.open(path));
  auto again = w.open(dir.file("other.db"));
  CHECK_FALSE(again.ok());
  STRCMP_CONTAINS("already has", again.message().c_str());
}

TEST(RecordingErrors, WriterReportsAMissingDirectory) {
  const std::string path = dir.file("no/such/dir/x.db");
  RecordingWriter w;
  auto s = w.open(path);
  CHECK_FALSE(s.ok());
  CHECK_TRUE(s.code == jt::ErrorCode::kWriteFailed);
  STRCMP_CONTAINS(("creating " + path).c_str(), s.message().c_str());
  STRCMP_CONTAINS("the folder does not exist", s.message().c_str());
}

TEST_GROUP(RecordingFormatVersion1) { test::TempDir dir; };

TEST(RecordingFormatVersion1, OlderFileWithoutSegmentTableIsReadAndCopied) {
  // A format_version 1 file as the previous build wrote it: no segment table.
  const std::string old_path = dir.file("v1.db");
  make_recording(old_path);
  run_sql(old_path,
          "DROP TABLE segment; UPDATE meta SET value = '1' WHERE key = 'format_version';");
  RecordingReader r;
  CHECK_OK(r.open(old_path));
  LONGS_EQUAL(1, r.format_version());
  CHECK_FALSE(r.has_table(Table::kSegment));
  CHECK_TRUE(r.has_table(Table::kSmoothed));
  auto n = r.count_rows(Table::kSegment);
  CHECK_OK(n);
  LONGS_EQUAL(0, n.value());
  auto segs = r.read_segments();
  CHECK_OK(segs);
  LONGS_EQUAL(0, segs.value().size());
  LONGS_EQUAL(1, r.read_imu().value().size());
  // copied into a current file (what `jumptrack filter` does), which then has the table
  const std::string new_path = dir.file("v2.db");
  {
    RecordingWriter w;
    CHECK_OK(w.open(new_path));
    CHECK_OK(w.copy_from(r, kCopyMeta | kCopyImu | kCopyTruth | kCopySegment));
    CHECK_OK(w.close());
  }
  RecordingReader r2;
  CHECK_OK(r2.open(new_path));
  LONGS_EQUAL(kFormatVersion, r2.format_version());
  CHECK_TRUE(r2.has_table(Table::kSegment));
  LONGS_EQUAL(1, r2.read_imu().value().size());
  // CSV export of the old file writes the tables it has and no segment.csv
  CsvOptions o;
  o.skip_empty_tables = false;
  auto files = export_csv(old_path, dir.file("csv"), o);
  CHECK_OK(files);
  for (const auto& f : files.value()) CHECK_TRUE(f.find("segment.csv") == std::string::npos);
  LONGS_EQUAL(6, files.value().size());
}

TEST(RecordingFormatVersion1, OlderFileMissingAnotherTableIsStillDamaged) {
  const std::string old_path = dir.file("v1_damaged.db");
  make_recording(old_path);
  run_sql(old_path,
          "DROP TABLE segment; DROP TABLE event; UPDATE meta SET value = '1' WHERE key = "
          "'format_version';");
  RecordingReader r;
  const Status s = r.open(old_path);
  CHECK_FALSE(s.ok());
  STRCMP_CONTAINS("table event is missing (format_version 1", s.message().c_str());
}
