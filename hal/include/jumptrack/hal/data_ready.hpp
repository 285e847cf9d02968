// Data-ready sources (hal::DataReady, imu_source.hpp): libgpiod 1.6 line events on the chip's
// interrupt pin, or a timer when no line is wired. The libgpiod C calls sit behind GpiodApi, a
// seam as thin as os.hpp, so tests check chip name, offset, edge, bias flags, consumer and
// the timeout handling without a kernel (docs/hal.md#linux-bus-apis "libgpiod 1.6 C API",
// docs/hal.md#testing-sources).
#pragma once

#include <cstdint>

#include "jumptrack/hal/delay.hpp"
#include "jumptrack/hal/device_config.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/hal/status.hpp"

struct gpiod_chip;
struct gpiod_line;
struct timespec;

namespace jt::hal {

/// Request flags, the values of GPIOD_LINE_REQUEST_FLAG_BIAS_* in /usr/include/gpiod.h 1.6
/// (checked by a static_assert where libgpiod is compiled in).
constexpr int kGpiodFlagBiasDisable = 1 << 3;
constexpr int kGpiodFlagBiasPullDown = 1 << 4;
constexpr int kGpiodFlagBiasPullUp = 1 << 5;

/// The libgpiod 1.6 calls GpiodDataReady makes. Pointers are opaque; every int result is the
/// libgpiod result, with -errno in place of -1 (the caller's errno is not used).
class GpiodApi {
 public:
  virtual ~GpiodApi() = default;
  /// gpiod_chip_open_lookup: a name ("gpiochip0"), a path, a label or a number. nullptr and
  /// `err` = errno on failure.
  virtual gpiod_chip* chip_open_lookup(const char* descr, int& err) = 0;
  virtual gpiod_line* chip_get_line(gpiod_chip* chip, std::uint32_t offset, int& err) = 0;
  /// gpiod_line_request_{rising,falling}_edge_events_flags: 0 or -errno.
  virtual int line_request_edge_events(gpiod_line* line, EdgeKind edge, const char* consumer,
                                       int flags) = 0;
  /// gpiod_line_event_wait: 1 event pending, 0 timeout, -errno.
  virtual int line_event_wait(gpiod_line* line, const timespec& timeout) = 0;
  /// gpiod_line_event_read: 0 and the event's kernel timestamp `ts` in ns, or -errno.
  virtual int line_event_read(gpiod_line* line, std::int64_t& ts_ns) = 0;
  virtual void line_release(gpiod_line* line) = 0;
  virtual void chip_close(gpiod_chip* chip) = 0;
};

/// The real libgpiod; in a build without libgpiod (JT_HAVE_LIBGPIOD 0) every call fails with
/// ENOSYS, so a configured gpio_chip gives a clear error at start-up.
GpiodApi& libgpiod_api();
/// True when jt_hal was built with libgpiod.
bool have_libgpiod();

/// Edge events on one GPIO line. The kernel timestamp of the edge is CLOCK_MONOTONIC on
/// kernels >= 5.7 (docs/hal.md#real-time-facts) and is what the chip source back-dates the FIFO
/// from. A wait drains the events already queued and reports the newest edge, so a late reader does
/// not get a stale timestamp.
class GpiodDataReady final : public DataReady {
 public:
  static constexpr const char* kConsumer = "jumptrack";

  /// `edges_per_wait`: edges that make one wait (the MPU family pulses per sample, so its
  /// source waits for `watermark_samples` edges); the timeout applies to each edge.
  GpiodDataReady(GpiodApi& api, const DataReadyConfig& config, std::uint16_t edges_per_wait = 1);
  ~GpiodDataReady() override;
  GpiodDataReady(const GpiodDataReady&) = delete;
  GpiodDataReady& operator=(const GpiodDataReady&) = delete;

  /// Opens the chip and requests edge events on the line with the configured bias.
  Status open();
  void close();
  bool is_open() const { return line_ != nullptr; }

  Status wait(std::int32_t timeout_ms, std::int64_t& edge_time_ns, bool& timed_out) override;

 private:
  Status fail(BusOp op, int err) const;

  GpiodApi& api_;
  DataReadyConfig config_;
  std::uint16_t edges_per_wait_;
  gpiod_chip* chip_ = nullptr;
  gpiod_line* line_ = nullptr;
};

/// No interrupt line: ticks every `period_ns` on CLOCK_MONOTONIC (clock_nanosleep with
/// TIMER_ABSTIME through the MonotonicClock seam), so reads stay on a fixed grid. A tick
/// missed by more than one period (the reader was late) re-anchors the grid at now instead
/// of firing a burst of catch-up ticks.
class TimerDataReady final : public DataReady {
 public:
  TimerDataReady(MonotonicClock& clock, std::int64_t period_ns);
  Status wait(std::int32_t timeout_ms, std::int64_t& edge_time_ns, bool& timed_out) override;
  std::int64_t period_ns() const { return period_ns_; }

 private:
  MonotonicClock& clock_;
  std::int64_t period_ns_;
  std::int64_t next_ns_ = -1;
};

}  // namespace jt::hal
