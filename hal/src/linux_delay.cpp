#include <time.h>

#include <cerrno>

#include "jumptrack/hal/delay.hpp"

namespace jt::hal {
namespace {
class LinuxDelay final : public Delay {
 public:
  void sleep_us(std::uint32_t us) override {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(us / 1000000u);
    ts.tv_nsec = static_cast<long>((us % 1000000u) * 1000u);
    while (clock_nanosleep(CLOCK_MONOTONIC, 0, &ts, &ts) == EINTR) {
    }
  }
};
}  // namespace

Delay& linux_delay() {
  static LinuxDelay d;
  return d;
}

}  // namespace jt::hal
