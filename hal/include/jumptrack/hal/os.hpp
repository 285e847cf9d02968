// Thin, injectable OS seam (docs/hal.md#testing-sources and "HAL layers"): the buses call open /
// ioctl / poll / read / close through it, so tests can check the exact spi_ioc_transfer and i2c_msg
// contents without a kernel. Every call returns its result or -errno (never touches the
// caller's errno), which keeps fakes simple.
#pragma once

#include <cstdint>

struct pollfd;

namespace jt::hal {

class Os {
 public:
  virtual ~Os() = default;
  /// Returns a file descriptor >= 0 or -errno.
  virtual int open(const char* path, int flags) = 0;
  /// Returns the ioctl's result (>= 0) or -errno.
  virtual int ioctl(int fd, unsigned long request, void* arg) = 0;
  /// Returns the number of ready descriptors, 0 on timeout, or -errno.
  virtual int poll(struct pollfd* fds, unsigned nfds, int timeout_ms) = 0;
  /// Returns the number of bytes read or -errno.
  virtual std::int32_t read(int fd, void* buf, std::uint32_t len) = 0;
  /// Returns 0 or -errno.
  virtual int close(int fd) = 0;
};

/// The real Linux implementation (a process-wide stateless instance).
Os& linux_os();

}  // namespace jt::hal
