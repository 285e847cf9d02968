// The summary row of one movement segment (table `segment`, `jumptrack segments`): start, end,
// duration, displacement and peak height above the preceding rest, with 1-sigma values. It
// uses the estimate only (no ground truth).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "jumptrack/recording/rows.hpp"

namespace jt::app {

/// Summarises the rows of one segment (time order; smoothed, or filtered when the RTS pass was
/// rejected). The rows before the first one without a zero-velocity update are the rest that
/// precedes the movement: its mean height is the reference of peak_height_m.
///
/// 1 sigma: the variance the segment added, sqrt(P(b) - P(a)) of the position diagonal. Exact
/// when the position error at a is uncorrelated with the error accumulated from a to b, which
/// holds at rest (velocity known to be zero; only the drift since then is new); the absolute
/// position uncertainty carried over from earlier movements cancels in a difference.
rec::SegmentRow summarize_segment(std::int64_t segment_id,
                                  const std::vector<rec::EstimateRow>& rows, bool smoothed,
                                  bool truncated);

/// `jumptrack segments` output. Times are seconds from t0_ns (the recording's first sample).
std::string segments_to_table(const std::vector<rec::SegmentRow>& segments, std::int64_t t0_ns);
/// One JSON object: {"segments": [{...}, ...]}, keys as the table columns
/// (docs/recording-format.md).
std::string segments_to_json(const std::vector<rec::SegmentRow>& segments, std::int64_t t0_ns);

}  // namespace jt::app
