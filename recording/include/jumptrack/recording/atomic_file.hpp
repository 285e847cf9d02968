// Atomic outputs (issue 14): a derived file (filter, sim, import, export, calibrate, allan) is
// written to a temporary next to it and moved into place only after a complete, synced write.
//
//   jt::rec::AtomicOutput out;
//   if (auto s = out.prepare("noise.toml", overwrite, {"in.db"}); !s.ok()) return s;
//   ... write out.temp_path() (a file mkstemp created, closed, empty) ...
//   if (auto s = out.commit(); !s.ok()) return s;  // fsync, rename / link, fsync the folder
//
// Until commit() the final path is untouched: a failure, an exception or the destructor remove
// the temporary (and its SQLite -wal / -shm / -journal). SIGINT, SIGTERM, SIGHUP, SIGPIPE and
// SIGABRT remove every registered temporary from an async-signal-safe handler, then the signal
// takes its default action (exit status 128 + signal). SIGKILL cannot be caught: a stale
// `.NAME.tmp-XXXXXX` may then stay beside the output; the final path is intact either way.
// SIGXFSZ (ulimit -f) is ignored while a temporary exists, so the write fails with EFBIG and the
// command says so instead of dying. Host-side only (heap, std::string).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "jumptrack/recording/status.hpp"

namespace jt::rec {

/// True when both paths exist and are the same file: st_dev and st_ino of stat(), which follows
/// symbolic links (so a symlink, a hard link and `./../dir/x` all compare equal to `x`).
bool same_file(const std::string& a, const std::string& b);

/// kOutputRefused when `out` exists and is the same file as one of `inputs` (empty entries are
/// skipped); the message names both and says what to type.
/// `choose` is what the user picks instead (export: "another --csv directory").
Status check_output_not_input(const std::string& out, const std::vector<std::string>& inputs,
                              const char* choose = "another -o");

/// The user's message for an output that exists without --overwrite.
std::string already_exists_message(const std::string& path, const char* choose = "another -o");

/// A kWriteFailed Status for errno `err` while `what` (e.g. "writing x.toml"), with the fix: a
/// full disk (ENOSPC, EDQUOT), the file size limit (EFBIG), an I/O error, permissions.
Status write_error(const std::string& what, int err);

/// Writes `text` to `path` through an AtomicOutput (prepare, write, commit): the small text
/// outputs (calibrate's calibration.toml, allan's noise TOML).
Status write_text_file(const std::string& path, std::string_view text, bool overwrite,
                       const std::vector<std::string>& inputs = {});

/// The temporary of an atomic output. Move-only.
class AtomicOutput {
 public:
  AtomicOutput() = default;
  ~AtomicOutput();  ///< discard()s an uncommitted temporary
  AtomicOutput(AtomicOutput&& other) noexcept;
  AtomicOutput& operator=(AtomicOutput&& other) noexcept;
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  /// Checks the output (kOutputRefused: it exists without `overwrite`, it is one of `inputs`, a
  /// stale SQLite side file exists without it; kUsage: it is a directory) and creates the empty
  /// temporary `.NAME.tmp-XXXXXX` in the output's directory (kWriteFailed when it cannot).
  /// Nothing at `final_path` is opened or changed.
  Status prepare(const std::string& final_path, bool overwrite,
                 const std::vector<std::string>& inputs = {});

  /// fsync()s the temporary, moves it to the final path and fsync()s the directory. With
  /// overwrite: rename() (an existing file, and its SQLite side files, are replaced); without:
  /// link() + unlink(), which fails with kOutputRefused if the output appeared meanwhile. On
  /// failure the temporary is removed and the final path keeps what it had.
  Status commit();

  /// Removes the temporary (and its SQLite side files) unless committed. Safe to call twice.
  void discard();

  bool active() const { return slot_ >= 0; }
  const std::string& temp_path() const { return temp_; }
  const std::string& final_path() const { return final_; }

 private:
  std::string final_;
  std::string temp_;
  bool overwrite_ = false;
  int slot_ = -1;  ///< index in the signal handler's table, -1 when nothing is pending
};

}  // namespace jt::rec
