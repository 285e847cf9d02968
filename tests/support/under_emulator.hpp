// Whether this test process runs under qemu-user (the aarch64 cross-test pass). qemu-user 7.2
// hangs in pthread_create (as it does in fork), and a hung thread cannot be probed for from
// inside the process, so tests that start threads ask this and skip with a note. qemu-user
// leaves /proc/self/comm alone: it names the emulator ("qemu-aarch64"), not the test.
#pragma once

#include <cstdio>
#include <cstring>

namespace jt::test {

inline bool under_qemu_user() {
  static int known = -1;
  if (known < 0) {
    char comm[64] = "";
    if (std::FILE* f = std::fopen("/proc/self/comm", "r")) {
      if (!std::fgets(comm, sizeof comm, f)) comm[0] = '\0';
      std::fclose(f);
    }
    known = std::strncmp(comm, "qemu-", 5) == 0 ? 1 : 0;
  }
  return known == 1;
}

/// true, after printing why, when threads cannot be started here.
inline bool skip_threads(const char* test) {
  if (!under_qemu_user()) return false;
  std::fprintf(stderr, "\n  note: %s: skipped under qemu-user (pthread_create hangs there); the host passes run it\n",
               test);
  return true;
}

}  // namespace jt::test
