// Shared pieces of the fuzz targets (docs/fuzzing.md): a per-process scratch directory for the
// parsers that take a path, and an invariant check that aborts (libFuzzer reports it as a crash
// and saves the input).
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace jt::fuzz {

/// A directory of this process, removed at exit: /dev/shm when it is writable (no disk I/O per
/// input), else $TMPDIR or /tmp.
inline const std::string& scratch_dir() {
  static const std::string dir = [] {
    std::string base = "/dev/shm";
    if (access(base.c_str(), W_OK) != 0) {
      const char* t = std::getenv("TMPDIR");
      base = (t != nullptr && *t != '\0') ? t : "/tmp";
    }
    std::string templ = base + "/jt-fuzz-XXXXXX";
    if (mkdtemp(templ.data()) == nullptr) {
      std::perror("jt-fuzz: mkdtemp");
      std::abort();
    }
    static std::string removed_at_exit;
    removed_at_exit = templ;
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(removed_at_exit, ec);
    });
    return templ;
  }();
  return dir;
}

/// Writes the input to scratch_dir()/name (replacing it) and returns the path.
inline std::string write_scratch(const std::string& name, const std::uint8_t* data,
                                 std::size_t size) {
  const std::string path = scratch_dir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(("jt-fuzz: writing " + path).c_str());
    std::abort();
  }
  return path;
}

/// Removes scratch_dir()/name (and nothing else).
inline void remove_scratch(const std::string& name) {
  std::error_code ec;
  std::filesystem::remove(scratch_dir() + "/" + name, ec);
}

/// An invariant of the parser's contract; a violation aborts with the message (a finding).
inline void require(bool ok, const char* what, const std::string& detail = {}) {
  if (ok) return;
  std::fprintf(stderr, "jt-fuzz: invariant violated: %s%s%s\n", what, detail.empty() ? "" : ": ",
               detail.c_str());
  std::abort();
}

}  // namespace jt::fuzz
