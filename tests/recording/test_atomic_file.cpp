// Atomic outputs (recording/atomic_file.hpp): file identity, the temporary's life, rename and
// link semantics, the RecordingWriter's atomic mode, a signal and the file size limit in a
// forked child (skipped with a note where fork() does not work, e.g. qemu-user).
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "jumptrack/recording/atomic_file.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"
#include "recording_test_support.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt::rec;

namespace {

std::string read_all(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_all(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f << text;
}

/// The names in `dir`, sorted, joined by spaces (hidden files included).
std::string listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : " ") + n;
  return out;
}

ino_t inode_of(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

bool wait_for_child(pid_t pid, int seconds, int& status) {
  for (int i = 0; i < seconds * 100; ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) return true;
    usleep(10'000);
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return false;
}

bool fork_works() {
  static int known = -1;
  if (known < 0) {
    const pid_t pid = fork();
    if (pid == 0) _exit(0);
    int status = 0;
    known = pid > 0 && wait_for_child(pid, 3, status) ? 1 : 0;
    if (known == 0)
      std::fprintf(stderr,
                   "\n  note: fork() does not work here: skipping the AtomicFile fork "
                   "tests (signal, file size limit)\n");
  }
  return known == 1;
}

}  // namespace

TEST_GROUP(AtomicFile) { test::TempDir dir; };

TEST(AtomicFile, SameFileFollowsLinksAndPaths) {
  const std::string x = dir.file("x.db");
  write_all(x, "x");
  std::filesystem::create_directory(dir.file("sub"));
  std::filesystem::create_symlink("x.db", dir.file("sym.db"));
  std::filesystem::create_hard_link(x, dir.file("hard.db"));
  write_all(dir.file("other.db"), "x");  // same bytes, another file
  CHECK_TRUE(same_file(x, x));
  CHECK_TRUE(same_file(x, dir.file("sub/../x.db")));
  CHECK_TRUE(same_file(x, dir.path() + "/./sub/.././x.db"));
  CHECK_TRUE(same_file(x, dir.file("sym.db")));
  CHECK_TRUE(same_file(dir.file("hard.db"), dir.file("sym.db")));
  CHECK_FALSE(same_file(x, dir.file("other.db")));
  CHECK_FALSE(same_file(x, dir.file("missing.db")));
  CHECK_FALSE(same_file(dir.file("missing.db"), dir.file("missing.db")));
  CHECK_FALSE(same_file(x, ""));

  auto s = check_output_not_input(dir.file("sym.db"), {dir.file("other.db"), x});
  CHECK_TRUE(s.code == jt::ErrorCode::kOutputRefused);
  STRCMP_CONTAINS("is the same file as the input", s.message().c_str());
  STRCMP_CONTAINS("choose another -o", s.message().c_str());
  CHECK_OK(check_output_not_input(dir.file("new.db"), {x}));
  CHECK_OK(check_output_not_input(dir.file("other.db"), {x, ""}));
}

TEST(AtomicFile, NothingAtTheFinalPathBeforeCommit) {
  const std::string out = dir.file("out.toml");
  AtomicOutput a;
  CHECK_OK(a.prepare(out, false));
  CHECK_TRUE(a.active());
  // Beside the output, hidden, named after it.
  STRCMP_CONTAINS((dir.path() + "/.out.toml.tmp-").c_str(), a.temp_path().c_str());
  CHECK_TRUE(std::filesystem::exists(a.temp_path()));
  write_all(a.temp_path(), "complete\n");
  CHECK_FALSE(std::filesystem::exists(out));
  CHECK_OK(a.commit());
  CHECK_FALSE(a.active());
  STRCMP_EQUAL("complete\n", read_all(out).c_str());
  STRCMP_EQUAL("out.toml", listing(dir.path()).c_str());
  // A plain create's mode (0666 & ~umask), not mkstemp's 0600.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  struct stat st {};
  CHECK_TRUE(::stat(out.c_str(), &st) == 0);
  LONGS_EQUAL(0666 & ~mask, st.st_mode & 0777);
}

TEST(AtomicFile, WithoutOverwriteAnExistingFileIsRefusedAndKept) {
  const std::string out = dir.file("keep.db");
  write_all(out, "old");
  AtomicOutput a;
  auto s = a.prepare(out, false);
  CHECK_TRUE(s.code == jt::ErrorCode::kOutputRefused);
  STRCMP_EQUAL(
      (out + " already exists: refusing to overwrite it (pass --overwrite to replace it, or "
             "choose another -o)")
          .c_str(),
      s.message().c_str());
  CHECK_FALSE(a.active());
  STRCMP_EQUAL("old", read_all(out).c_str());
  STRCMP_EQUAL("keep.db", listing(dir.path()).c_str());
}

TEST(AtomicFile, AFileThatAppearsBeforeCommitIsNotReplaced) {
  const std::string out = dir.file("race.db");
  AtomicOutput a;
  CHECK_OK(a.prepare(out, false));
  write_all(a.temp_path(), "mine");
  write_all(out, "theirs");  // another process created it meanwhile
  auto s = a.commit();       // link() refuses: never replaced by accident
  CHECK_TRUE(s.code == jt::ErrorCode::kOutputRefused);
  STRCMP_EQUAL("theirs", read_all(out).c_str());
  STRCMP_EQUAL("race.db", listing(dir.path()).c_str());  // the temporary is gone
}

TEST(AtomicFile, OverwriteRenamesOverTheOldFileAndItsSideFiles) {
  const std::string out = dir.file("o.db");
  write_all(out, "old");
  write_all(out + "-wal", "stale");
  const ino_t old_inode = inode_of(out);
  AtomicOutput a;
  CHECK_OK(a.prepare(out, true));
  write_all(a.temp_path(), "new");
  STRCMP_EQUAL("old", read_all(out).c_str());  // untouched until commit
  const ino_t temp_inode = inode_of(a.temp_path());
  CHECK_OK(a.commit());
  STRCMP_EQUAL("new", read_all(out).c_str());
  CHECK_TRUE(inode_of(out) == temp_inode);  // rename(): the new file, not the old one rewritten
  CHECK_TRUE(inode_of(out) != old_inode);
  STRCMP_EQUAL("o.db", listing(dir.path()).c_str());
}

TEST(AtomicFile, TheTemporaryAndItsSideFilesGoOnDestructionAndDiscard) {
  const std::string out = dir.file("gone.db");
  std::string temp;
  {
    AtomicOutput a;
    CHECK_OK(a.prepare(out, false));
    temp = a.temp_path();
    for (const char* side : {"", "-wal", "-shm", "-journal"}) write_all(temp + side, "partial");
    AtomicOutput moved(std::move(a));  // the move owns it now
    CHECK_FALSE(a.active());
    CHECK_TRUE(moved.active());
  }
  STRCMP_EQUAL("", listing(dir.path()).c_str());
  AtomicOutput b;
  CHECK_OK(b.prepare(out, true));
  b.discard();
  b.discard();  // twice is fine
  STRCMP_EQUAL("", listing(dir.path()).c_str());
  CHECK_FALSE(b.commit().ok());  // nothing to commit
}

TEST(AtomicFile, RefusesADirectoryAStaleSideFileAndAMissingFolder) {
  AtomicOutput a;
  CHECK_TRUE(a.prepare(dir.path(), true).code == jt::ErrorCode::kUsage);
  write_all(dir.file("s.db-wal"), "stale");
  auto stale = a.prepare(dir.file("s.db"), false);
  CHECK_TRUE(stale.code == jt::ErrorCode::kOutputRefused);
  STRCMP_CONTAINS("s.db-wal exists without", stale.message().c_str());
  auto missing = a.prepare(dir.file("no_such_dir/x.db"), false);
  CHECK_TRUE(missing.code == jt::ErrorCode::kWriteFailed);
  STRCMP_CONTAINS("the folder does not exist", missing.message().c_str());
  CHECK_TRUE(a.prepare("", false).code == jt::ErrorCode::kUsage);
}

TEST(AtomicFile, WriteTextFile) {
  const std::string out = dir.file("cal.toml");
  CHECK_OK(write_text_file(out, "a = 1\n", false));
  STRCMP_EQUAL("a = 1\n", read_all(out).c_str());
  CHECK_TRUE(write_text_file(out, "a = 2\n", false).code == jt::ErrorCode::kOutputRefused);
  CHECK_TRUE(write_text_file(out, "a = 2\n", true, {out}).code == jt::ErrorCode::kOutputRefused);
  STRCMP_EQUAL("a = 1\n", read_all(out).c_str());
  CHECK_OK(write_text_file(out, "a = 3\n", true, {dir.file("in.db")}));
  STRCMP_EQUAL("a = 3\n", read_all(out).c_str());
  STRCMP_EQUAL("cal.toml", listing(dir.path()).c_str());
}

TEST(AtomicFile, AtomicWriterPublishesOnlyOnASuccessfulClose) {
  const std::string out = dir.file("w.db");
  WriterOptions o;
  o.atomic = true;
  {
    RecordingWriter w;
    CHECK_OK(w.open(out, o));
    CHECK_OK(w.add_imu(test::imu_sample(0)));
    CHECK_OK(w.flush());
    CHECK_FALSE(std::filesystem::exists(out));  // committed rows stay in the temporary
  }  // destroyed without close(): nothing published, the temporary removed
  STRCMP_EQUAL("", listing(dir.path()).c_str());

  RecordingWriter w;
  CHECK_OK(w.open(out, o));
  for (int i = 0; i < 3; ++i) CHECK_OK(w.add_imu(test::imu_sample(i)));
  CHECK_OK(w.close());
  STRCMP_EQUAL("w.db", listing(dir.path()).c_str());  // one self-contained file
  const std::string published = read_all(out);

  // abandon() over an existing output: the output keeps its bytes.
  o.mode = OpenMode::kOverwrite;
  CHECK_OK(w.open(out, o));
  CHECK_OK(w.add_imu(test::imu_sample(7)));
  w.abandon();
  CHECK_TRUE(read_all(out) == published);
  STRCMP_EQUAL("w.db", listing(dir.path()).c_str());

  // The output is one of the inputs: refused before anything is opened, in either mode.
  o.inputs = {dir.path() + "/./w.db"};
  auto s = w.open(out, o);
  CHECK_TRUE(s.code == jt::ErrorCode::kOutputRefused);
  o.atomic = false;
  CHECK_TRUE(w.open(out, o).code == jt::ErrorCode::kOutputRefused);
  CHECK_TRUE(read_all(out) == published);
  RecordingReader r;
  CHECK_OK(r.open(out));
  CHECK_TRUE(r.count_rows(Table::kImu).value() == 3);
}

TEST(AtomicFile, ASignalRemovesTheTemporaryAndKillsWithTheSignal) {
  if (!fork_works()) return;
  for (int sig : {SIGTERM, SIGINT, SIGHUP, SIGPIPE}) {
    const std::string out = dir.file("sig.db");
    write_all(out, "old");
    const pid_t pid = fork();
    CHECK_TRUE(pid >= 0);
    if (pid == 0) {
      AtomicOutput a;
      if (!a.prepare(out, true).ok()) _exit(1);
      write_all(a.temp_path(), "partial");
      write_all(a.temp_path() + "-wal", "partial");
      ::raise(sig);
      _exit(2);  // not reached: the signal's default action ends the child
    }
    int status = 0;
    CHECK_TEXT(wait_for_child(pid, 10, status), "the child did not finish");
    CHECK_TEXT(WIFSIGNALED(status), "the child was not killed by its signal");
    LONGS_EQUAL(sig, WTERMSIG(status));
    STRCMP_EQUAL("old", read_all(out).c_str());
    STRCMP_EQUAL("sig.db", listing(dir.path()).c_str());
  }
}

TEST(AtomicFile, TheFileSizeLimitIsAWriteFailureAndLeavesNothing) {
  if (!fork_works()) return;
  const std::string out = dir.file("big.toml");
  const std::string db = dir.file("big.db");
  const pid_t pid = fork();
  CHECK_TRUE(pid >= 0);
  if (pid == 0) {
    struct rlimit lim {};
    lim.rlim_cur = lim.rlim_max = 4096;
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) _exit(10);
    // SIGXFSZ is left at its default: AtomicOutput ignores it so the write fails with EFBIG.
    const Status text = write_text_file(out, std::string(100000, 'x'), false);
    if (text.code != jt::ErrorCode::kWriteFailed) _exit(11);
    if (text.message().find("file size limit") == std::string::npos) _exit(12);
    WriterOptions o;
    o.atomic = true;
    RecordingWriter w;
    Status s = w.open(db, o);
    for (int i = 0; s.ok() && i < 5000; ++i) s = w.add_imu(test::imu_sample(i));
    if (s.ok()) s = w.close();
    if (s.code != jt::ErrorCode::kWriteFailed) _exit(13);
    if (s.message().find("file size limit") == std::string::npos) _exit(14);
    _exit(0);
  }
  int status = 0;
  CHECK_TEXT(wait_for_child(pid, 60, status), "the child did not finish");
  CHECK_TEXT(WIFEXITED(status), "the child died (SIGXFSZ not ignored?)");
  LONGS_EQUAL(0, WEXITSTATUS(status));
  STRCMP_EQUAL("", listing(dir.path()).c_str());
}
