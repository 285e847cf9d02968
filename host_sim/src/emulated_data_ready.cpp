#include "jumptrack/host_sim/emulated_data_ready.hpp"

#include <utility>

namespace jt::sim {

EmulatedDataReady::EmulatedDataReady(const EmulatorFaults& faults, Tick tick,
                                     std::uint16_t edges_per_wait)
    : faults_(faults),
      tick_(std::move(tick)),
      edges_per_wait_(edges_per_wait > 0 ? edges_per_wait : 1),
      seen_pulses_(faults.int_pulses()) {}

jt::hal::Status EmulatedDataReady::wait(std::int32_t timeout_ms, std::int64_t& edge_time_ns,
                                        bool& timed_out) {
  timed_out = false;
  const std::int64_t deadline_ns = now_ns_ + static_cast<std::int64_t>(timeout_ms) * 1000000;
  std::uint64_t edges = 0;
  for (;;) {
    std::int64_t t = 0;
    if (!tick_(t)) {
      if (!flushed_) {
        // End of data: one last edge so the reader drains a partial batch.
        flushed_ = true;
        edge_time_ns = now_ns_;
        return jt::Status::success();
      }
      finished_ = true;
      timed_out = true;
      return jt::Status::success();
    }
    now_ns_ = t;
    const std::uint64_t pulses = faults_.int_pulses();
    edges += pulses - seen_pulses_;
    seen_pulses_ = pulses;
    if (edges >= edges_per_wait_) break;
    if (now_ns_ >= deadline_ns) {
      timed_out = true;
      return jt::Status::success();
    }
  }
  edge_time_ns = now_ns_;
  if (clock_ != nullptr) {
    if (wall_start_ns_ < 0) {
      wall_start_ns_ = clock_->now_ns();
      emu_start_ns_ = now_ns_;
    }
    clock_->sleep_until_ns(wall_start_ns_ + (now_ns_ - emu_start_ns_));
  }
  return jt::Status::success();
}

}  // namespace jt::sim
