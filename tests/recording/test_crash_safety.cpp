// Committed batches survive a writer that is never closed.
//  - Snapshot tests copy the files mid-write: the on-disk state a killed process or a power
//    cut leaves behind (main file + WAL, no clean close). They run everywhere.
//  - Fork tests let a child process write and die with _exit(0) (no close(), no destructors).
//    fork() hangs under qemu-user 7.2 (the cross-test pass), so they probe fork first and
//    skip with a note when it does not work.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"
#include "recording_test_support.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt::rec;

namespace {

/// Waits up to `seconds` for a child; kills it when it is still running. true = it exited.
bool wait_for_child(pid_t pid, int seconds, int& status) {
  for (int i = 0; i < seconds * 100; ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) return true;
    usleep(10'000);
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return false;
}

/// Whether a forked child runs at all here (it does not under qemu-user 7.2).
bool fork_works() {
  static int known = -1;
  if (known < 0) {
    const pid_t pid = fork();
    if (pid == 0) _exit(0);
    int status = 0;
    known = pid > 0 && wait_for_child(pid, 3, status) ? 1 : 0;
    if (known == 0) {
      std::fprintf(stderr,
                   "\n  note: fork() does not work in this environment (qemu-user?): "
                   "skipping the fork-based crash tests; the snapshot tests still ran\n");
    }
  }
  return known == 1;
}

/// Runs `body` in a child process that then dies with _exit(0): no destructors, no close().
template <class Body>
void in_abandoned_child(Body body) {
  const pid_t pid = fork();
  CHECK_TRUE(pid >= 0);
  if (pid == 0) {
    body();
    _exit(0);
  }
  int status = 0;
  CHECK_TEXT(wait_for_child(pid, 60, status), "the writing child did not finish within 60 s");
  CHECK_TRUE(WIFEXITED(status));
  LONGS_EQUAL(0, WEXITSTATUS(status));
}

/// Copies the main file and its WAL (not the -shm index: the reader must recover the WAL).
void snapshot(const std::string& from, const std::string& to) {
  namespace fs = std::filesystem;
  fs::copy_file(from, to, fs::copy_options::overwrite_existing);
  if (fs::exists(from + "-wal")) {
    fs::copy_file(from + "-wal", to + "-wal", fs::copy_options::overwrite_existing);
  }
}

}  // namespace

TEST_GROUP(RecordingCrashSafety) { test::TempDir dir; };

TEST(RecordingCrashSafety, SnapshotMidWriteHoldsExactlyTheFlushedRows) {
  const std::string path = dir.file("live.db");
  const std::string copy = dir.file("after_crash.db");
  RecordingWriter w;
  WriterOptions o;
  o.batch_rows = 0;  // commit only on flush()
  CHECK_OK(w.open(path, o));
  CHECK_OK(w.set_meta(meta_key::kSource, "board"));
  for (int i = 0; i < 600; ++i) CHECK_OK(w.add_imu(test::imu_sample(i)));
  CHECK_OK(w.add_event(7, "note", "flushed"));
  CHECK_OK(w.flush());
  for (int i = 600; i < 900; ++i) CHECK_OK(w.add_imu(test::imu_sample(i)));  // pending
  LONGS_EQUAL(300, w.pending_rows());
  snapshot(path, copy);

  RecordingReader r;
  CHECK_OK(r.open(copy));
  auto imu = r.read_imu();
  CHECK_OK(imu);
  LONGS_EQUAL(600, imu.value().size());
  for (int i = 0; i < 600; i += 37) {
    const auto& g = imu.value()[static_cast<std::size_t>(i)];
    CHECK_TRUE(g.time_ns == test::imu_sample(i).time_ns);
    UNSIGNED_LONGS_EQUAL(test::imu_sample(i).flags, g.flags);
  }
  STRCMP_EQUAL("board", r.get_meta(meta_key::kSource).value().c_str());
  CHECK_TRUE(r.count_rows(Table::kEvent).value() == 1);

  // The live writer is unaffected and commits the rest on close.
  CHECK_OK(w.close());
  CHECK_OK(r.open(path));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 900);
}

TEST(RecordingCrashSafety, SnapshotHoldsEveryFullBatchWithoutFlush) {
  const std::string path = dir.file("batches.db");
  const std::string copy = dir.file("batches_after_crash.db");
  RecordingWriter w;
  WriterOptions o;
  o.batch_rows = 100;
  CHECK_OK(w.open(path, o));
  for (int i = 0; i < 250; ++i) CHECK_OK(w.add_imu(test::imu_sample(i)));
  LONGS_EQUAL(50, w.pending_rows());
  snapshot(path, copy);
  RecordingReader r;
  CHECK_OK(r.open(copy));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 200);  // two full batches
}

TEST(RecordingCrashSafety, ForkedWriterDiesAfterFlush) {
  if (!fork_works()) return;
  const std::string path = dir.file("crash.db");
  in_abandoned_child([&] {
    WriterOptions o;
    o.batch_rows = 0;
    auto* w = new RecordingWriter;  // never deleted: the process dies without closing
    if (!w->open(path, o).ok()) _exit(2);
    if (!w->set_meta(meta_key::kSource, "board").ok()) _exit(3);
    for (int i = 0; i < 700; ++i) {
      if (!w->add_imu(test::imu_sample(i)).ok()) _exit(4);
    }
    if (!w->flush().ok()) _exit(6);
    for (int i = 700; i < 1000; ++i) {  // never committed
      if (!w->add_imu(test::imu_sample(i)).ok()) _exit(7);
    }
  });

  RecordingReader r;
  CHECK_OK(r.open(path));
  auto imu = r.read_imu();
  CHECK_OK(imu);
  LONGS_EQUAL(700, imu.value().size());
  for (int i = 0; i < 700; i += 50) {
    CHECK_TRUE(imu.value()[static_cast<std::size_t>(i)].time_ns == test::imu_sample(i).time_ns);
  }
  STRCMP_EQUAL("board", r.get_meta(meta_key::kSource).value().c_str());
}

TEST(RecordingCrashSafety, ForkedWriterDiesMidBatchThenFileIsAppendable) {
  if (!fork_works()) return;
  const std::string path = dir.file("batches.db");
  in_abandoned_child([&] {
    WriterOptions o;
    o.batch_rows = 100;
    auto* w = new RecordingWriter;
    if (!w->open(path, o).ok()) _exit(2);
    for (int i = 0; i < 250; ++i) {
      if (!w->add_imu(test::imu_sample(i)).ok()) _exit(4);
    }
    if (w->pending_rows() != 50) _exit(5);
  });

  RecordingReader r;
  CHECK_OK(r.open(path));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 200);
  RecordingWriter w;
  WriterOptions o;
  o.mode = OpenMode::kAppend;
  CHECK_OK(w.open(path, o));
  CHECK_OK(w.add_imu(test::imu_sample(250)));
  CHECK_OK(w.close());
  CHECK_OK(r.open(path));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 201);
}
