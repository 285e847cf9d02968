// The movement segmenter: from the per-sample rest decision, which stretches of the filter
// history the smoother gets (docs/filter.md#the-rts-smoother). A movement opens when rest
// ends and closes smoother.margin_s after the next rest starts; it reaches back up to margin_s
// before the movement, never into the previous segment nor before a hole of the ring. A
// movement longer than the capacity is closed in fixed-lag parts of `capacity_samples` each.
//
// Fixed size, no heap, no exceptions: update() returns what happened as a value.
#pragma once

#include <cstddef>
#include <cstdint>

#include "jumptrack/core/history.hpp"

namespace jt {

struct SegmenterParams {
  double margin_s = 0.2;             ///< rest included before and after each movement
  int rest_window_samples = 10;      ///< the rest detector's W (RestDetectorParams)
  double min_rest_s = 0.05;          ///< the rest detector's min_rest_s
  std::size_t capacity_samples = 1;  ///< longest segment smoothed at once (at least 1)
};

/// A closed movement to smooth: sample indices [first, last] held in the history.
struct SegmentClose {
  std::int64_t id = 0;  ///< 0, 1, ... in the order closed
  std::uint64_t first = 0, last = 0;
  bool truncated = false;  ///< only the last part of the movement is in [first, last]
};

struct SegmenterEvent {
  enum Kind : std::uint8_t {
    /// The recording starts moving for longer than the capacity: only its last
    /// capacity_samples go into the first segment.
    kStartOverflow,
    /// A movement reached capacity_samples: [first, last] closed as a fixed-lag part.
    kOverflow,
    /// Samples [first, last] of a closing segment fell into a hole of the history (the
    /// smoother thread fell behind): not smoothed.
    kOverrun,
  };
  Kind kind = kOverflow;
  std::int64_t time_ns = 0;
  std::uint64_t first = 0, last = 0;
};

/// What one update() or finish() produced, to be reported in this order: the events, then the
/// segment.
struct SegmenterStep {
  static constexpr int kMaxEvents = 3;  ///< a start overflow, a fixed-lag overflow, an overrun
  SegmenterEvent events[kMaxEvents];
  int event_count = 0;
  bool closed = false;
  SegmentClose segment;  ///< valid when closed
};

class MovementSegmenter {
 public:
  explicit MovementSegmenter(const SegmenterParams& params);

  /// One sample, after its entry `index` was pushed into `history` (dt_s: the filter's time
  /// step into it). The first call's time is the start of the recording.
  SegmenterStep update(std::uint64_t index, std::int64_t time_ns, bool at_rest, float dt_s,
                       const HistoryRing& history);
  /// End of data: closes an open movement up to the last entry of `history`.
  SegmenterStep finish(const HistoryRing& history);

  bool open() const { return open_; }
  std::int64_t segments_closed() const { return segments_closed_; }

 private:
  void close(std::uint64_t first, std::uint64_t last, bool truncated, const HistoryRing& history,
             SegmenterStep& out);
  static void add_event(SegmenterStep& out, SegmenterEvent::Kind kind, std::int64_t time_ns,
                        std::uint64_t first, std::uint64_t last);

  SegmenterParams params_;
  std::int64_t margin_ns_;
  bool any_sample_ = false;
  std::int64_t first_ns_ = 0;
  bool moving_ = false, open_ = false, before_first_rest_ = true, first_truncated_ = false;
  std::uint64_t segment_first_ = 0, rest_since_ = 0, previous_last_ = 0;
  bool any_closed_ = false;
  std::int64_t rest_start_ns_ = 0;
  std::int64_t segments_closed_ = 0;
};

}  // namespace jt
