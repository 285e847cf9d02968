// Injectable sleep for drivers' datasheet waits (reset, power-up); emulators and tests pass a
// fake that records or advances emulated time.
#pragma once

#include <cstdint>

namespace jt::hal {

class Delay {
 public:
  virtual ~Delay() = default;
  virtual void sleep_us(std::uint32_t us) = 0;
};

/// nanosleep on CLOCK_MONOTONIC.
Delay& linux_delay();

/// CLOCK_MONOTONIC and absolute sleeps on it: the timer data-ready paces reads with it, and
/// tests and emulators pass a fake that only advances a counter.
class MonotonicClock {
 public:
  virtual ~MonotonicClock() = default;
  virtual std::int64_t now_ns() = 0;
  /// Sleeps until CLOCK_MONOTONIC reaches `time_ns` (returns at once if it has).
  virtual void sleep_until_ns(std::int64_t time_ns) = 0;
};

/// clock_gettime / clock_nanosleep(TIMER_ABSTIME) on CLOCK_MONOTONIC.
MonotonicClock& linux_clock();

}  // namespace jt::hal
