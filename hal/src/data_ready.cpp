#include "jumptrack/hal/data_ready.hpp"

#include <time.h>

#include <cerrno>

namespace jt::hal {

namespace {
int bias_flags(BiasKind bias) {
  switch (bias) {
    case BiasKind::kAsIs:
      return 0;
    case BiasKind::kDisabled:
      return kGpiodFlagBiasDisable;
    case BiasKind::kPullUp:
      return kGpiodFlagBiasPullUp;
    case BiasKind::kPullDown:
      return kGpiodFlagBiasPullDown;
  }
  return 0;
}
}  // namespace

GpiodDataReady::GpiodDataReady(GpiodApi& api, const DataReadyConfig& config,
                               std::uint16_t edges_per_wait)
    : api_(api), config_(config), edges_per_wait_(edges_per_wait > 0 ? edges_per_wait : 1) {}

GpiodDataReady::~GpiodDataReady() { close(); }

Status GpiodDataReady::fail(BusOp op, int err) const {
  Status s = make_error(ErrorCode::kOs, op, err, 0, config_.gpio_chip);
  s.line = config_.line_offset;
  return s;
}

Status GpiodDataReady::open() {
  close();
  int err = 0;
  chip_ = api_.chip_open_lookup(config_.gpio_chip, err);
  if (chip_ == nullptr) return fail(BusOp::kGpioOpen, err != 0 ? err : ENODEV);
  gpiod_line* line = api_.chip_get_line(chip_, config_.line_offset, err);
  if (line == nullptr) {
    close();
    return fail(BusOp::kGpioLine, err != 0 ? err : EINVAL);
  }
  const int r =
      api_.line_request_edge_events(line, config_.edge, kConsumer, bias_flags(config_.bias));
  if (r < 0) {
    close();
    return fail(BusOp::kGpioRequest, -r);
  }
  line_ = line;
  return Status::success();
}

void GpiodDataReady::close() {
  if (line_ != nullptr) api_.line_release(line_);
  if (chip_ != nullptr) api_.chip_close(chip_);
  line_ = nullptr;
  chip_ = nullptr;
}

Status GpiodDataReady::wait(std::int32_t timeout_ms, std::int64_t& edge_time_ns, bool& timed_out) {
  timed_out = false;
  if (line_ == nullptr) return fail(BusOp::kGpioWait, EBADF);
  if (timeout_ms < 0) timeout_ms = 0;
  timespec timeout{};
  timeout.tv_sec = static_cast<time_t>(timeout_ms / 1000);
  timeout.tv_nsec = static_cast<long>(timeout_ms % 1000) * 1000000L;
  // The kernel keeps 16 events and its overflow is undetectable (docs/hal.md#real-time-facts):
  // edges only pace the reads, losses are found from the FIFO. Queued edges are drained (zero
  // timeout) and the newest one's time is kept.
  const timespec no_wait{};
  constexpr std::uint32_t kMaxDrain = 64;  // the kernel queues 16; bounds a misbehaving line
  std::uint32_t edges = 0;
  while (edges < edges_per_wait_) {
    int w = api_.line_event_wait(line_, timeout);
    if (w < 0) return fail(BusOp::kGpioWait, -w);
    if (w == 0) {
      timed_out = true;
      return Status::success();
    }
    std::uint32_t drained = 0;
    do {
      const int r = api_.line_event_read(line_, edge_time_ns);
      if (r < 0) return fail(BusOp::kGpioWait, -r);
      ++edges;
      w = api_.line_event_wait(line_, no_wait);
      if (w < 0) return fail(BusOp::kGpioWait, -w);
    } while (w == 1 && ++drained < kMaxDrain);
  }
  return Status::success();
}

TimerDataReady::TimerDataReady(MonotonicClock& clock, std::int64_t period_ns)
    : clock_(clock), period_ns_(period_ns > 0 ? period_ns : 1000000) {}

Status TimerDataReady::wait(std::int32_t timeout_ms, std::int64_t& edge_time_ns, bool& timed_out) {
  timed_out = false;
  const std::int64_t now = clock_.now_ns();
  if (next_ns_ < 0 || now - next_ns_ > period_ns_) next_ns_ = now + period_ns_;
  const std::int64_t timeout_ns =
      static_cast<std::int64_t>(timeout_ms < 0 ? 0 : timeout_ms) * 1000000;
  if (next_ns_ - now > timeout_ns) {
    // The period is longer than the caller wants to wait: report a timeout after sleeping
    // the timeout, the next call keeps the grid.
    clock_.sleep_until_ns(now + timeout_ns);
    timed_out = true;
    return Status::success();
  }
  clock_.sleep_until_ns(next_ns_);
  edge_time_ns = next_ns_;
  next_ns_ += period_ns_;
  return Status::success();
}

}  // namespace jt::hal
