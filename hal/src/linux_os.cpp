#include <fcntl.h>
#include <poll.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <cerrno>

#include "jumptrack/hal/os.hpp"

namespace jt::hal {
namespace {

class LinuxOs final : public Os {
 public:
  int open(const char* path, int flags) override {
    const int fd = ::open(path, flags | O_CLOEXEC);
    return fd < 0 ? -errno : fd;
  }
  int ioctl(int fd, unsigned long request, void* arg) override {
    const int r = ::ioctl(fd, request, arg);
    return r < 0 ? -errno : r;
  }
  int poll(struct pollfd* fds, unsigned nfds, int timeout_ms) override {
    const int r = ::poll(fds, static_cast<nfds_t>(nfds), timeout_ms);
    return r < 0 ? -errno : r;
  }
  std::int32_t read(int fd, void* buf, std::uint32_t len) override {
    const ssize_t r = ::read(fd, buf, len);
    return r < 0 ? -errno : static_cast<std::int32_t>(r);
  }
  int close(int fd) override { return ::close(fd) < 0 ? -errno : 0; }
};

}  // namespace

Os& linux_os() {
  static LinuxOs os;
  return os;
}

}  // namespace jt::hal
