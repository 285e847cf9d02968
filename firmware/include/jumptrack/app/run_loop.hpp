// The board program's loop (`jumptrack run`, docs/logging.md): three threads joined by
// fixed-capacity SPSC queues.
//   real-time thread: source.read() -> StreamingPipeline (EKF per sample) -> queues
//   smoother thread:  closed segments -> RTS pass over the shared history -> queue
//   logger thread:    queues -> RecordingWriter (SQLite WAL, a commit every commit_interval_s)
// The real-time thread never waits for the others and does not allocate after start-up; a
// full queue loses items, counts them and records an event.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>

#include "jumptrack/app/config.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/recording/writer.hpp"

namespace jt::app {

struct RunOptions {
  AppConfig config;
  /// Recording file of part `part` (0, 1, ... on rotation).
  std::function<std::string(int part)> path_for_part;
  double duration_s = 0.0;  ///< 0: until the source ends or stop is set
  bool stream = false;      ///< JSON lines on stdout
  double stream_rate_hz = 10.0;
  bool status_line = false;  ///< live status on stderr
  /// An unpaced source (a host run as fast as possible): the real-time thread waits for room
  /// in the queues instead of losing items. Never on a board.
  bool wait_for_queues = false;
  /// Set (e.g. by a signal handler) to stop reading; the queues are drained, the open segment
  /// smoothed and the recording committed before run_loop returns.
  const std::atomic<bool>* stop = nullptr;
  /// Meta keys of each new recording file (source, config, ...); called on the logger thread.
  std::function<rec::Status(rec::RecordingWriter&)> write_meta;
  /// Called on the real-time thread once start-up is done, and when it leaves its loop (tests
  /// count allocations in between).
  std::function<void()> on_rt_start, on_rt_stop;
  /// Called on the logger thread after each commit (tests stall the "disk" here).
  std::function<void()> on_logger_commit;
};

struct RunResult {
  int exit_code = 0;
  std::string error;                          ///< one line, when exit_code != 0
  ErrorCode error_code = ErrorCode::kFailed;  ///< the category of `error` (its exit code)
  /// Failed writes (a full disk) after which smaller commits kept every row; and the rows that
  /// did not fit when the last one failed (docs/logging.md#full-disk).
  std::uint64_t write_recoveries = 0, lost_at_write_failure = 0;
  std::uint64_t samples = 0, estimates = 0, events = 0, segments = 0, smoothed_rows = 0;
  std::uint64_t lost_samples_queue = 0, lost_estimates_queue = 0, lost_events_queue = 0;
  std::uint64_t source_lost_samples = 0;
  std::uint64_t history_holes = 0;  ///< history entries not stored: the smoother fell behind
  std::uint64_t commits = 0;
  int files = 0;
  std::size_t sample_queue_high_water = 0, estimate_queue_high_water = 0;
  bool realtime_scheduling = false, memory_locked = false;
  /// The real-time thread's time per sample (pipeline push: EKF step, history, hand-offs), us.
  double latency_median_us = 0.0, latency_p999_us = 0.0, latency_max_us = 0.0;
};

/// Runs until the source ends, duration_s passes or *stop is set. The source is start()ed here.
RunResult run_loop(hal::ImuSource& source, const RunOptions& options);

/// rec::Synchronous from its config name (off, normal, full, extra).
bool parse_synchronous(const std::string& name, rec::Synchronous& out);

}  // namespace jt::app
