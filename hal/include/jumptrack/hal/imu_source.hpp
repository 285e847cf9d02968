// The interface the filter pipeline consumes (issue 7): a chip driver behind its data-ready
// source, the simulator, or a recording replay. No heap, no exceptions: the caller owns the
// sample array, and losses are reported as events beside the samples, never hidden.
#pragma once

#include <cstdint>

#include "jumptrack/hal/imu_sample.hpp"
#include "jumptrack/hal/status.hpp"

namespace jt::hal {

/// Something a source noticed besides the samples; the run loop records each as an `event`.
enum class SourceEventKind : std::uint8_t {
  kNone = 0,
  kFifoOverflow,      ///< the chip's FIFO filled: `lost_samples` is an estimate
  kTimestampGap,      ///< consecutive samples further apart than 1.5 output periods
  kBadHeader,         ///< a FIFO packet header was invalid; the batch was dropped
  kInvalidSample,     ///< a packet held the chip's "invalid" code
  kDataReadyTimeout,  ///< no data-ready edge within the timeout (stuck or unwired line)
  kBusError,          ///< a transfer failed; `status` holds the cause
  kReinitialised,     ///< after repeated failures the chip was reset and configured again
  kEndOfData,         ///< replay / simulation finished
};

struct SourceEvent {
  SourceEventKind kind = SourceEventKind::kNone;
  std::int64_t time_ns = 0;        ///< time of the sample (or read) it concerns
  std::uint32_t lost_samples = 0;  ///< known or estimated number of samples lost
  Status status;                   ///< the low-level cause, where there is one
};

/// Short name of an event kind for the recording's `event.kind` column, e.g. "fifo_overflow".
const char* source_event_name(SourceEventKind kind);

/// Result of one read() call.
struct SourceRead {
  std::uint16_t samples = 0;  ///< written to the caller's array, in time order
  bool end_of_data = false;   ///< no more samples will come (replay or simulation done)
};

class ImuSource {
 public:
  virtual ~ImuSource() = default;

  /// Probe, reset and configure (chips), or open (replay). Call once before read().
  virtual Status start() = 0;

  /// Waits at most `timeout_ms` for data, then writes up to `capacity` samples to `out`.
  /// A timeout is not an error: it returns ok with 0 samples and queues a kDataReadyTimeout
  /// event. A returned error is fatal for this source (the driver already retried and
  /// re-initialised as far as it could).
  virtual Status read(ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                      SourceRead& result) = 0;

  /// Pops the oldest pending event; false when there is none. Sources keep a small fixed
  /// queue and count what does not fit in `dropped_events()`.
  virtual bool poll_event(SourceEvent& event) = 0;

  /// Nominal output rate, for sizing buffers and pacing.
  virtual double nominal_rate_hz() const = 0;

  /// Human-readable name for logs and messages, e.g. "ICM-42688-P on /dev/spidev0.0".
  virtual const char* name() const = 0;

  /// Samples known lost so far (overflows, gaps); 0 for lossless sources.
  virtual std::uint64_t lost_samples() const { return 0; }
};

/// Waits for the chip's data-ready (or FIFO watermark) interrupt; implemented with libgpiod
/// 1.6 line events, or by a timer when no interrupt line is wired.
class DataReady {
 public:
  virtual ~DataReady() = default;
  /// Waits for the next edge. ok + `timed_out` false: `edge_time_ns` is the kernel's
  /// CLOCK_MONOTONIC timestamp of the edge (timer: the tick time). ok + `timed_out`: nothing
  /// within `timeout_ms`.
  virtual Status wait(std::int32_t timeout_ms, std::int64_t& edge_time_ns, bool& timed_out) = 0;
};

}  // namespace jt::hal
