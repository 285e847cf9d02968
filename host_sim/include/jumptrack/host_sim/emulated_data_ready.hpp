// A hal::DataReady driven by a register-level chip emulator: each wait advances emulated time
// sample by sample (the `tick` callback pushes the next sample into the emulator) until the
// emulator's INT output pulses (`EmulatorFaults::pulse`, from the FIFO watermark or per
// sample), and returns that sample's time as the edge time. A stuck line never pulses, so
// the wait times out after `timeout_ms` of emulated time. Host only (std::function).
#pragma once

#include <cstdint>
#include <functional>

#include "jumptrack/hal/delay.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/host_sim/emulator_faults.hpp"

namespace jt::sim {

class EmulatedDataReady final : public jt::hal::DataReady {
 public:
  /// Pushes the next sample into the emulator and sets `time_ns` to its time; false when the
  /// data has run out.
  using Tick = std::function<bool(std::int64_t& time_ns)>;

  /// `edges_per_wait`: pulses that make one wait (the MPU family pulses per sample).
  EmulatedDataReady(const EmulatorFaults& faults, Tick tick, std::uint16_t edges_per_wait = 1);

  /// Real-time pacing: every edge is delivered no earlier than its emulated time after the
  /// first wait (nullptr: as fast as possible, the default).
  void set_real_time(jt::hal::MonotonicClock* clock) { clock_ = clock; }

  jt::hal::Status wait(std::int32_t timeout_ms, std::int64_t& edge_time_ns,
                       bool& timed_out) override;

  /// The data ran out and the last partial batch was handed out (one final edge).
  bool finished() const { return finished_; }
  std::int64_t now_ns() const { return now_ns_; }

 private:
  const EmulatorFaults& faults_;
  Tick tick_;
  std::uint16_t edges_per_wait_;
  jt::hal::MonotonicClock* clock_ = nullptr;
  std::int64_t wall_start_ns_ = -1;
  std::int64_t emu_start_ns_ = 0;
  std::int64_t now_ns_ = 0;
  std::uint64_t seen_pulses_ = 0;
  bool flushed_ = false;
  bool finished_ = false;
};

}  // namespace jt::sim
