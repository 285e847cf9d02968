// Fault injection shared by the register-level chip emulators: a failing transfer (EIO on
// the Nth), a disconnected chip (all bytes 0xFF), a stuck interrupt line (no data-ready
// pulses), and the interrupt pulse counter the emulated data-ready waits on.
#pragma once

#include <cstdint>

#include "jumptrack/hal/status.hpp"

namespace jt::sim {

class EmulatorFaults {
 public:
  /// The transfer `after` transfers from now (0 = the next one) fails with `err`.
  void fail_transfer(int after, int err) {
    fail_at_ = static_cast<std::int64_t>(transfers_) + after;
    fail_errno_ = err;
  }
  /// Every transfer from the `after`-th on fails with `err` until cleared with -1.
  void fail_transfers_from(int after, int err) {
    fail_from_ = after < 0 ? -1 : static_cast<std::int64_t>(transfers_) + after;
    fail_errno_ = err;
  }
  void set_disconnected(bool d) { disconnected_ = d; }
  bool disconnected() const { return disconnected_; }
  /// The INT line never pulses (broken wire, wrong line offset).
  void set_int_stuck(bool stuck) { int_stuck_ = stuck; }
  std::uint64_t transfers() const { return transfers_; }

  /// Counts a transfer; a failure status when this one is to fail, else ok.
  jt::hal::Status on_transfer(jt::hal::BusOp op, std::uint8_t reg, const char* device) {
    const auto index = static_cast<std::int64_t>(transfers_++);
    if (index == fail_at_ || (fail_from_ >= 0 && index >= fail_from_)) {
      return jt::hal::make_error(jt::hal::ErrorCode::kOs, op, fail_errno_, reg, device);
    }
    return jt::Status::success();
  }

  /// The chip raises its interrupt output (suppressed when stuck).
  void pulse() {
    if (!int_stuck_) ++int_pulses_;
  }
  std::uint64_t int_pulses() const { return int_pulses_; }

 private:
  std::uint64_t transfers_ = 0;
  std::int64_t fail_at_ = -1;
  std::int64_t fail_from_ = -1;
  int fail_errno_ = 0;
  bool disconnected_ = false;
  bool int_stuck_ = false;
  std::uint64_t int_pulses_ = 0;
};

}  // namespace jt::sim
