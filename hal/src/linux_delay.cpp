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

class LinuxClock final : public MonotonicClock {
 public:
  std::int64_t now_ns() override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  }
  void sleep_until_ns(std::int64_t time_ns) override {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(time_ns / 1000000000);
    ts.tv_nsec = static_cast<long>(time_ns % 1000000000);
    // Absolute: a signal that interrupts the sleep does not stretch the period.
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
    }
  }
};
}  // namespace

Delay& linux_delay() {
  static LinuxDelay d;
  return d;
}

MonotonicClock& linux_clock() {
  static LinuxClock c;
  return c;
}

}  // namespace jt::hal
