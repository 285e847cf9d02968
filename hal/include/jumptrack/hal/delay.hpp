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

}  // namespace jt::hal
