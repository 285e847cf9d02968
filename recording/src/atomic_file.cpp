#include "jumptrack/recording/atomic_file.hpp"

#include <fcntl.h>
#include <pthread.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <mutex>

namespace jt::rec {
namespace {

// ---- the signal handler's table of temporaries -------------------------------------------------
// Fixed size, no heap: the handler reads it with nothing but atomic loads, memcpy-free loops and
// unlink(). A slot is claimed (state kFree -> kFilling) by the main program, filled, then
// published (kInUse); the handler only touches kInUse slots.

constexpr int kSlots = 32;
constexpr std::size_t kPathMax = 4096;
constexpr int kFree = 0, kFilling = 1, kInUse = 2;
const char* const kSideSuffixes[] = {"-wal", "-shm", "-journal"};

struct Slot {
  std::atomic<int> state{kFree};
  char path[kPathMax] = {};
};
Slot g_slots[kSlots];

void unlink_with_sides(const char* path) {
  (void)::unlink(path);
  char buf[kPathMax + 16];
  std::size_t n = 0;
  while (path[n] != '\0' && n < kPathMax) {
    buf[n] = path[n];
    ++n;
  }
  for (const char* suffix : kSideSuffixes) {
    std::size_t k = 0;
    for (; suffix[k] != '\0'; ++k) buf[n + k] = suffix[k];
    buf[n + k] = '\0';
    (void)::unlink(buf);
  }
}

extern "C" void jt_atomic_output_signal(int sig) {
  const int saved = errno;
  for (Slot& s : g_slots) {
    if (s.state.load(std::memory_order_acquire) == kInUse) unlink_with_sides(s.path);
  }
  errno = saved;
  // SA_RESETHAND restored the default action; the signal is blocked until we return, then it
  // terminates the process with the status a default disposition gives (128 + sig).
  (void)::raise(sig);
}

const int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE, SIGABRT};

/// Installs the handler for each signal whose disposition is the default (a handler the program
/// installed, or an ignored signal such as nohup's SIGHUP, is left alone). Once per process.
void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kCleanupSignals) {
      struct sigaction old {};
      if (::sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL) continue;
      struct sigaction sa {};
      sa.sa_handler = jt_atomic_output_signal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND;
      (void)::sigaction(sig, &sa, nullptr);
    }
    // A write beyond the file size limit (ulimit -f) then fails with EFBIG, which the command
    // reports, instead of SIGXFSZ killing it.
    struct sigaction old {};
    if (::sigaction(SIGXFSZ, nullptr, &old) == 0 && old.sa_handler == SIG_DFL) {
      (void)std::signal(SIGXFSZ, SIG_IGN);
    }
  });
}

int register_temp(const std::string& path) {
  if (path.size() >= kPathMax) return -2;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (g_slots[i].state.compare_exchange_strong(expected, kFilling, std::memory_order_acq_rel)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(kInUse, std::memory_order_release);
      return i;
    }
  }
  return -2;  // table full: the temporary is still removed on failure, not on a signal
}

void unregister_temp(int slot) {
  if (slot >= 0 && slot < kSlots) g_slots[slot].state.store(kFree, std::memory_order_release);
}

void remove_with_sides(const std::string& path) { unlink_with_sides(path.c_str()); }

std::string dir_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

bool lexists(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0;
}

/// fsync() of a path (a file or a directory), opened read-only.
int fsync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | (directory ? O_DIRECTORY : 0));
  if (fd < 0) return errno;
  int err = 0;
  if (::fsync(fd) != 0) err = errno;
  ::close(fd);
  return err;
}

}  // namespace

bool same_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  struct stat sa {};
  struct stat sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

Status check_output_not_input(const std::string& out, const std::vector<std::string>& inputs,
                              const char* choose) {
  for (const std::string& in : inputs) {
    if (in.empty() || !same_file(in, out)) continue;
    const std::string what = in == out ? out + " is also the input"
                                       : out + " is the same file as the input " + in +
                                             " (a link or another path to it)";
    return Status::failure(
        ErrorCode::kOutputRefused,
        what + ": refusing to write over an input, even with --overwrite: " + "choose " + choose);
  }
  return Status::success();
}

std::string already_exists_message(const std::string& path, const char* choose) {
  return path + " already exists: refusing to overwrite it (pass --overwrite to replace it, or " +
         "choose " + choose + ")";
}

Status write_error(const std::string& what, int err) {
  std::string hint;
  switch (err) {
    case ENOSPC:
      hint = "the disk is full: free space or write to another device";
      break;
    case EDQUOT:
      hint = "the disk quota is exhausted: free space or write to another device";
      break;
    case EFBIG:
      hint =
          "the file is larger than the file size limit allows (ulimit -f): raise the limit "
          "or write less";
      break;
    case EIO:
      hint = "I/O error: check the storage device and the file system";
      break;
    case EACCES:
    case EPERM:
      hint = "permission denied: write to a folder you may write to";
      break;
    case EROFS:
      hint = "the file system is read-only: write to a writable device";
      break;
    case ENOENT:
    case ENOTDIR:
      hint = "the folder does not exist: create it or choose another -o";
      break;
    default:
      hint = "check the folder and the device";
      break;
  }
  return Status::failure(
      ErrorCode::kWriteFailed,
      what + " failed: " + std::strerror(err) + " (errno " + std::to_string(err) + "): " + hint);
}

Status write_text_file(const std::string& path, std::string_view text, bool overwrite,
                       const std::vector<std::string>& inputs) {
  AtomicOutput out;
  if (auto s = out.prepare(path, overwrite, inputs); !s.ok()) return s;
  const int fd = ::open(out.temp_path().c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) return write_error("writing " + path, errno);
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      return write_error("writing " + path, err);  // `out` removes the temporary
    }
    done += static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) return write_error("writing " + path, errno);
  return out.commit();
}

AtomicOutput::~AtomicOutput() { discard(); }

AtomicOutput::AtomicOutput(AtomicOutput&& other) noexcept
    : final_(std::move(other.final_)),
      temp_(std::move(other.temp_)),
      overwrite_(other.overwrite_),
      slot_(other.slot_) {
  other.slot_ = -1;
  other.temp_.clear();
}

AtomicOutput& AtomicOutput::operator=(AtomicOutput&& other) noexcept {
  if (this != &other) {
    discard();
    final_ = std::move(other.final_);
    temp_ = std::move(other.temp_);
    overwrite_ = other.overwrite_;
    slot_ = other.slot_;
    other.slot_ = -1;
    other.temp_.clear();
  }
  return *this;
}

Status AtomicOutput::prepare(const std::string& final_path, bool overwrite,
                             const std::vector<std::string>& inputs) {
  discard();
  if (final_path.empty()) {
    return Status::failure(ErrorCode::kUsage, "empty output path: give the output file name");
  }
  struct stat st {};
  const bool present = ::stat(final_path.c_str(), &st) == 0;
  if (present && S_ISDIR(st.st_mode)) {
    return Status::failure(ErrorCode::kUsage,
                           final_path + " is a directory: give a file name for the output");
  }
  if (auto s = check_output_not_input(final_path, inputs); !s.ok()) return s;
  if (!overwrite) {
    if (lexists(final_path)) {
      return Status::failure(ErrorCode::kOutputRefused, already_exists_message(final_path));
    }
    for (const char* suffix : kSideSuffixes) {
      if (lexists(final_path + suffix)) {
        return Status::failure(ErrorCode::kOutputRefused,
                               final_path + suffix + " exists without " + final_path +
                                   ": a stale SQLite side file would be applied to the new "
                                   "file; delete it or choose another -o");
      }
    }
  }
  std::string tmpl = dir_of(final_path) + "/." + base_of(final_path) + ".tmp-XXXXXX";
  install_handlers();
  // No signal between creating the temporary and registering it: it would stay behind.
  sigset_t block;
  sigset_t previous;
  sigemptyset(&block);
  for (int sig : kCleanupSignals) sigaddset(&block, sig);
  (void)::pthread_sigmask(SIG_BLOCK, &block, &previous);
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) {
    const int err = errno;
    (void)::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
    return write_error("creating a temporary file next to " + final_path, err);
  }
  // mkstemp gives 0600; the output gets the mode a plain create would give (0666 & ~umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  (void)::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  temp_ = tmpl;
  final_ = final_path;
  overwrite_ = overwrite;
  slot_ = register_temp(temp_);
  if (slot_ == -2) slot_ = kSlots;  // active, not in the table
  (void)::pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  return Status::success();
}

Status AtomicOutput::commit() {
  if (!active()) {
    return Status::failure("AtomicOutput::commit: nothing prepared (call prepare() first)");
  }
  auto fail = [this](Status s) {
    discard();
    return s;
  };
  for (const char* suffix : kSideSuffixes) {
    if (lexists(temp_ + suffix)) {
      return fail(Status::failure(ErrorCode::kWriteFailed,
                                  final_ + ": the SQLite side file " + temp_ + suffix +
                                      " is still there: the file is not complete; write it again"));
    }
  }
  if (const int err = fsync_path(temp_, false); err != 0) {
    return fail(write_error("syncing " + final_ + " (as " + temp_ + ")", err));
  }
  if (overwrite_) {
    // Stale side files of the old file would be applied to the new one.
    for (const char* suffix : kSideSuffixes) (void)::unlink((final_ + suffix).c_str());
    if (::rename(temp_.c_str(), final_.c_str()) != 0) {
      return fail(write_error("moving the finished file to " + final_, errno));
    }
  } else if (::link(temp_.c_str(), final_.c_str()) == 0) {
    (void)::unlink(temp_.c_str());
  } else {
    const int err = errno;
    if (err == EEXIST) {
      return fail(Status::failure(ErrorCode::kOutputRefused, already_exists_message(final_)));
    }
    if (err != EPERM && err != EOPNOTSUPP && err != EMLINK) {
      return fail(write_error("moving the finished file to " + final_, err));
    }
    // A file system without hard links (e.g. FAT): rename, the existence checked just before.
    if (lexists(final_)) {
      return fail(Status::failure(ErrorCode::kOutputRefused, already_exists_message(final_)));
    }
    if (::rename(temp_.c_str(), final_.c_str()) != 0) {
      return fail(write_error("moving the finished file to " + final_, errno));
    }
  }
  if (slot_ < kSlots) unregister_temp(slot_);
  slot_ = -1;
  temp_.clear();
  // Best effort: the rename survives a power cut once the directory is synced. File systems
  // that cannot sync a directory (EINVAL) are not an error.
  (void)fsync_path(dir_of(final_), true);
  return Status::success();
}

void AtomicOutput::discard() {
  if (!active()) return;
  remove_with_sides(temp_);  // then unregister: a signal in between finds nothing to remove
  if (slot_ < kSlots) unregister_temp(slot_);
  slot_ = -1;
  temp_.clear();
}

}  // namespace jt::rec
