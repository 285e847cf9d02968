#include "jumptrack/hal/imu_source.hpp"

namespace jt::hal {

const char* source_event_name(SourceEventKind kind) {
  switch (kind) {
    case SourceEventKind::kNone:
      return "none";
    case SourceEventKind::kFifoOverflow:
      return "fifo_overflow";
    case SourceEventKind::kTimestampGap:
      return "timestamp_gap";
    case SourceEventKind::kBadHeader:
      return "fifo_bad_header";
    case SourceEventKind::kInvalidSample:
      return "invalid_sample";
    case SourceEventKind::kDataReadyTimeout:
      return "data_ready_timeout";
    case SourceEventKind::kBusError:
      return "bus_error";
    case SourceEventKind::kReinitialised:
      return "chip_reinitialised";
    case SourceEventKind::kEndOfData:
      return "end_of_data";
  }
  return "unknown";
}

}  // namespace jt::hal
