// What every HAL test needs: the units of docs/hal.md#register-facts, a Delay that costs no time,
// and a Status as text for CHECK_TEXT messages.
#pragma once

#include <cstdint>
#include <string>

#include "jumptrack/hal/delay.hpp"
#include "jumptrack/hal/status.hpp"

namespace jt::hal::test {

/// The driver's waits (resets, start-up) add up here instead of sleeping.
class FakeDelay final : public Delay {
 public:
  std::uint64_t total_us = 0;
  void sleep_us(std::uint32_t us) override { total_us += us; }
};

inline std::string message(const Status& s) {
  char buf[320];
  return format_status(s, buf, sizeof buf);
}

}  // namespace jt::hal::test
