#include "jumptrack/core/segmenter.hpp"

#include <algorithm>

namespace jt {

MovementSegmenter::MovementSegmenter(const SegmenterParams& params)
    : params_(params), margin_ns_(static_cast<std::int64_t>(params.margin_s * 1e9)) {}

void MovementSegmenter::add_event(SegmenterStep& out, SegmenterEvent::Kind kind,
                                  std::int64_t time_ns, std::uint64_t first, std::uint64_t last) {
  if (out.event_count >= SegmenterStep::kMaxEvents) return;  // cannot happen (one of each kind)
  SegmenterEvent& e = out.events[out.event_count++];
  e.kind = kind;
  e.time_ns = time_ns;
  e.first = first;
  e.last = last;
}

void MovementSegmenter::close(std::uint64_t first, std::uint64_t last, bool truncated,
                              const HistoryRing& history, SegmenterStep& out) {
  if (history.has_hole() && first <= history.hole_last()) {
    // The smoother was too slow and entries of this movement were not stored.
    const std::uint64_t lost_last = std::min(last, history.hole_last());
    add_event(out, SegmenterEvent::kOverrun, history.at(last).time_ns, first, lost_last);
    if (lost_last == last) return;
    first = lost_last + 1;
    truncated = true;
  }
  out.closed = true;
  out.segment = {segments_closed_++, first, last, truncated};
}

SegmenterStep MovementSegmenter::update(std::uint64_t index, std::int64_t time_ns, bool at_rest,
                                        float dt_s, const HistoryRing& history) {
  SegmenterStep out;
  if (!any_sample_) {
    any_sample_ = true;
    first_ns_ = time_ns;
  }
  const std::uint64_t limit = params_.capacity_samples;
  const std::uint64_t held = std::min<std::uint64_t>(index + 1, limit);
  const std::uint64_t oldest = index + 1 - held;  // oldest entry a segment may start at
  if (before_first_rest_) {
    // The detector reports motion until its window has filled and min_rest_s has passed: a
    // start at rest is no movement. A recording that starts moving gets its first segment
    // (from the oldest sample held) when the first rest comes.
    if (!at_rest) return out;
    before_first_rest_ = false;
    const double warmup_s =
        static_cast<double>(params_.rest_window_samples) * static_cast<double>(dt_s) +
        params_.min_rest_s + params_.margin_s;
    if (static_cast<double>(time_ns - first_ns_) * 1e-9 > warmup_s) {
      open_ = true;
      segment_first_ = oldest;
      rest_since_ = index;
      rest_start_ns_ = time_ns;
      first_truncated_ = segment_first_ > 0;
      if (first_truncated_)
        add_event(out, SegmenterEvent::kStartOverflow, time_ns, segment_first_, index);
    }
  } else if (!at_rest && !moving_) {  // a movement starts
    moving_ = true;
    if (!open_) {
      open_ = true;
      // back to the margin before the movement, but not into the last smoothed segment
      std::uint64_t first = index;
      while (first > oldest && time_ns - history.at(first - 1).time_ns <= margin_ns_ &&
             (!any_closed_ || first - 1 > previous_last_) &&
             (!history.has_hole() || first - 1 > history.hole_last()))
        --first;
      segment_first_ = first;
    }
  } else if (at_rest && moving_) {
    moving_ = false;
    rest_since_ = index;
    rest_start_ns_ = time_ns;
  }
  if (open_ && !moving_ && time_ns - rest_start_ns_ >= margin_ns_ && index >= rest_since_) {
    close(segment_first_, index, first_truncated_, history, out);
    first_truncated_ = false;
    open_ = false;
    any_closed_ = true;
    previous_last_ = index;
  } else if (open_ && index - segment_first_ + 1 >= limit) {
    // Longer than the ring: smooth what is held (fixed lag) and carry on with a new part.
    add_event(out, SegmenterEvent::kOverflow, time_ns, segment_first_, index);
    close(segment_first_, index, true, history, out);
    any_closed_ = true;
    previous_last_ = index;
    segment_first_ = index + 1;
  }
  return out;
}

SegmenterStep MovementSegmenter::finish(const HistoryRing& history) {
  SegmenterStep out;
  const std::uint64_t total = history.total_pushed();
  if (open_ && total > segment_first_ + 1 && history.holds(segment_first_) &&
      (!history.has_hole() || segment_first_ > history.hole_last()))
    close(segment_first_, total - 1, false, history, out);  // end of run
  open_ = false;
  return out;
}

}  // namespace jt
