// MovementSegmenter on hand-made rest sequences at 1 kHz: which [first, last] each movement
// gets (margins, the first rest, fixed-lag parts, the previous segment, holes of the ring).
// The expected indices are worked out by hand from the rules in segmenter.hpp.
#include <cstdint>
#include <vector>

#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/history.hpp"
#include "jumptrack/core/segmenter.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

using namespace jt;

namespace {
constexpr std::int64_t kStepNs = 1'000'000;  // 1 kHz

// margin 5 ms = 5 samples; the first rest opens a segment only after
// W dt + min_rest_s + margin = 2 ms + 2 ms + 5 ms = 9 ms.
SegmenterParams params(std::size_t capacity) {
  SegmenterParams p;
  p.margin_s = 0.005;
  p.rest_window_samples = 2;
  p.min_rest_s = 0.002;
  p.capacity_samples = capacity;
  return p;
}

struct Run {
  explicit Run(std::size_t capacity, std::size_t headroom = 0)
      : ring(capacity + headroom), segmenter(params(capacity)) {}

  void collect(const SegmenterStep& s) {
    for (int i = 0; i < s.event_count; ++i) events.push_back(s.events[i]);
    if (s.closed) segments.push_back(s.segment);
  }
  void step(bool at_rest) {
    const std::uint64_t k = ring.total_pushed();
    const std::int64_t t_ns = static_cast<std::int64_t>(k) * kStepNs;
    const float dt_s = k > 0 ? 1e-3f : 0.0f;
    ring.push(t_ns, dt_s, x, P);
    collect(segmenter.update(k, t_ns, at_rest, dt_s, ring));
  }
  void steps(bool at_rest, int n) {
    for (int i = 0; i < n; ++i) step(at_rest);
  }
  void finish() { collect(segmenter.finish(ring)); }
  int count(SegmenterEvent::Kind kind) const {
    int n = 0;
    for (const auto& e : events) n += e.kind == kind ? 1 : 0;
    return n;
  }

  HistoryRing ring;
  MovementSegmenter segmenter;
  Ekf::StateVec x = Ekf::StateVec::Zero();
  Ekf::StateMat P = Ekf::StateMat::Identity();
  std::vector<SegmentClose> segments;
  std::vector<SegmenterEvent> events;
};

void check_segment(const SegmentClose& s, std::int64_t id, std::uint64_t first, std::uint64_t last,
                   bool truncated) {
  LONGS_EQUAL(id, s.id);
  UNSIGNED_LONGS_EQUAL(first, s.first);
  UNSIGNED_LONGS_EQUAL(last, s.last);
  CHECK_EQUAL(truncated, s.truncated);
}
}  // namespace

TEST_GROUP(Segmenter){};

TEST(Segmenter, AStartAtRestIsNoMovement) {
  Run r(1000);
  r.steps(false, 5);  // the detector's warm-up: motion until its window has filled
  r.steps(true, 200);
  r.finish();
  LONGS_EQUAL(0, static_cast<long>(r.segments.size()));
  LONGS_EQUAL(0, static_cast<long>(r.events.size()));
  CHECK_FALSE(r.segmenter.open());
}

TEST(Segmenter, AMovementGetsTheMarginBeforeAndAfter) {
  Run r(1000);
  r.steps(false, 5);
  r.steps(true, 45);   // 5..49 at rest
  r.steps(false, 20);  // 50..69 moving
  r.steps(true, 5);    // 70..74: rest, less than the margin
  LONGS_EQUAL(0, static_cast<long>(r.segments.size()));
  CHECK_TRUE(r.segmenter.open());
  r.step(true);  // 75: 5 ms of rest
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 45, 75, false);  // 50 - 5 samples .. 70 + 5 samples
  r.steps(true, 100);
  r.finish();
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  LONGS_EQUAL(0, static_cast<long>(r.events.size()));
}

TEST(Segmenter, AShortRestInsideTheMovementDoesNotCloseIt) {
  Run r(1000);
  r.steps(false, 5);
  r.steps(true, 45);
  r.steps(false, 10);  // 50..59
  r.steps(true, 3);    // 60..62: shorter than the margin
  r.steps(false, 10);  // 63..72
  r.steps(true, 10);   // 73..: closes at 78
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 45, 78, false);
}

TEST(Segmenter, ARecordingThatStartsMovingGetsItsFirstSegmentAtTheFirstRest) {
  Run r(1000);
  r.steps(false, 30);  // 0..29 moving from the start
  r.steps(true, 5);    // 30..34
  LONGS_EQUAL(0, static_cast<long>(r.segments.size()));
  r.step(true);  // 35: 5 ms after the first rest
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 0, 35, false);  // from the first sample
  LONGS_EQUAL(0, static_cast<long>(r.events.size()));
}

TEST(Segmenter, AStartLongerThanTheCapacityIsTruncatedToItsLastPart) {
  Run r(20);
  r.steps(false, 30);  // 0..29 moving: only 20 entries fit
  r.step(true);        // 30: the first rest; held are 11..30
  LONGS_EQUAL(2, static_cast<long>(r.events.size()));
  LONGS_EQUAL(SegmenterEvent::kStartOverflow, r.events[0].kind);
  LONGS_EQUAL(30 * kStepNs, r.events[0].time_ns);
  UNSIGNED_LONGS_EQUAL(11, r.events[0].first);
  // The 20 held entries are a full part at once: closed (fixed lag) before the margin after.
  LONGS_EQUAL(SegmenterEvent::kOverflow, r.events[1].kind);
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 11, 30, true);
  r.steps(true, 10);  // the margin after it becomes the next part, still flagged truncated
  LONGS_EQUAL(2, static_cast<long>(r.segments.size()));
  check_segment(r.segments[1], 1, 31, 35, true);
}

TEST(Segmenter, AMovementLongerThanTheCapacityIsSplitIntoFixedLagParts) {
  Run r(20);
  r.steps(false, 5);
  r.steps(true, 45);
  r.steps(false, 60);  // 50..109; the segment starts at 45
  r.steps(true, 20);   // 110..: closes at 115
  LONGS_EQUAL(4, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 45, 64, true);  // 20 samples each
  check_segment(r.segments[1], 1, 65, 84, true);
  check_segment(r.segments[2], 2, 85, 104, true);
  check_segment(r.segments[3], 3, 105, 115, false);
  LONGS_EQUAL(3, r.count(SegmenterEvent::kOverflow));
  LONGS_EQUAL(3, static_cast<long>(r.events.size()));
  LONGS_EQUAL(64 * kStepNs, r.events[0].time_ns);
  for (std::size_t i = 1; i < r.segments.size(); ++i)
    UNSIGNED_LONGS_EQUAL(r.segments[i - 1].last + 1, r.segments[i].first);
}

TEST(Segmenter, ASegmentNeverReachesBackIntoThePreviousOne) {
  Run r(1000);
  r.steps(false, 5);
  r.steps(true, 45);
  r.steps(false, 10);  // 50..59
  r.steps(true, 8);    // 60..67: closes [45, 65] at 65
  r.steps(false, 10);  // 68..77: the margin would reach 63, the previous segment ends at 65
  r.steps(true, 10);   // 78..: closes at 83
  LONGS_EQUAL(2, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 45, 65, false);
  check_segment(r.segments[1], 1, 66, 83, false);
}

namespace {
// A 30-sample limit in a 40-entry ring: a first movement 50..59 closes [45, 65], which is
// handed to a smoother that keeps it pinned for a while. From index 85 on (85 - 40 = 45), a
// push would overwrite the pinned entry: the slots are left alone, the indices become holes.
void first_segment_pinned(Run& r) {
  r.steps(false, 5);
  r.steps(true, 45);
  r.steps(false, 10);
  r.steps(true, 6);
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 45, 65, false);
  CHECK_TRUE(r.ring.note_handed(45));
}
}  // namespace

TEST(Segmenter, AHoleMovesTheStartPastIt) {
  Run r(30, 10);
  first_segment_pinned(r);
  r.steps(true, 25);  // 66..90: from 85 on, the slots are 45's: holes
  r.ring.note_done();
  CHECK_TRUE(r.ring.has_hole());
  UNSIGNED_LONGS_EQUAL(90, r.ring.hole_last());
  r.steps(true, 2);  // 91, 92
  // 93..100: the margin would reach 88, inside the hole. (A hole's slot keeps the pinned
  // entry's older time, so the margin's time test stops there as well as the hole test.)
  r.steps(false, 8);
  r.steps(true, 10);  // 101..: closes at 106
  LONGS_EQUAL(2, static_cast<long>(r.segments.size()));
  check_segment(r.segments[1], 1, 91, 106, false);
  LONGS_EQUAL(0, static_cast<long>(r.events.size()));
}

TEST(Segmenter, ASegmentOverAHoleKeepsThePartAfterItAndReportsTheRest) {
  Run r(30, 10);
  first_segment_pinned(r);
  r.steps(true, 4);    // 66..69
  r.steps(false, 17);  // 70..86: the segment starts at 66; 85.. are holes
  r.steps(true, 3);    // 87..89
  r.ring.note_done();  // released after 89
  UNSIGNED_LONGS_EQUAL(89, r.ring.hole_last());
  r.steps(true, 3);  // 90..92: closes at 92
  LONGS_EQUAL(1, static_cast<long>(r.events.size()));
  LONGS_EQUAL(SegmenterEvent::kOverrun, r.events[0].kind);
  UNSIGNED_LONGS_EQUAL(66, r.events[0].first);
  UNSIGNED_LONGS_EQUAL(89, r.events[0].last);
  LONGS_EQUAL(92 * kStepNs, r.events[0].time_ns);
  LONGS_EQUAL(2, static_cast<long>(r.segments.size()));
  check_segment(r.segments[1], 1, 90, 92, true);
}

TEST(Segmenter, ASegmentEntirelyInAHoleIsOnlyReported) {
  Run r(30, 10);
  first_segment_pinned(r);
  r.steps(true, 19);  // 66..84
  r.steps(false, 6);  // 85..90: 85 is the first hole, so the segment starts at 85
  r.steps(true, 6);   // 91..96: closes at 96, still pinned: all holes up to 96
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  LONGS_EQUAL(1, static_cast<long>(r.events.size()));
  LONGS_EQUAL(SegmenterEvent::kOverrun, r.events[0].kind);
  UNSIGNED_LONGS_EQUAL(85, r.events[0].first);
  UNSIGNED_LONGS_EQUAL(96, r.events[0].last);
  LONGS_EQUAL(1, r.segmenter.segments_closed());  // no id used for it
}

TEST(Segmenter, TheEndOfTheRunClosesAnOpenMovement) {
  Run r(1000);
  r.steps(false, 5);
  r.steps(true, 45);
  r.steps(false, 30);  // 50..79, still moving at the end
  CHECK_TRUE(r.segmenter.open());
  r.finish();
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
  check_segment(r.segments[0], 0, 45, 79, false);
  CHECK_FALSE(r.segmenter.open());
  r.finish();  // once only
  LONGS_EQUAL(1, static_cast<long>(r.segments.size()));
}

TEST(Segmenter, UpdatesDoNotAllocate) {
  HistoryRing ring(64);
  MovementSegmenter segmenter(params(64));
  const Ekf::StateVec x = Ekf::StateVec::Zero();
  const Ekf::StateMat P = Ekf::StateMat::Identity();
  int closed = 0, events = 0;
  GlobalMemoryAccountant accountant;
  accountant.start();
  for (std::uint64_t k = 0; k < 2000; ++k) {
    const std::int64_t t_ns = static_cast<std::int64_t>(k) * kStepNs;
    ring.push(t_ns, 1e-3f, x, P);
    const bool at_rest = (k / 100) % 2 == 0 || (k % 100) < 10;  // 90 moving, 110 at rest
    const SegmenterStep s = segmenter.update(k, t_ns, at_rest, 1e-3f, ring);
    closed += s.closed ? 1 : 0;
    events += s.event_count;
  }
  closed += segmenter.finish(ring).closed ? 1 : 0;
  accountant.stop();
  STRCMP_CONTAINS("has not noticed any allocations", accountant.report().asCharString());
  LONGS_EQUAL(20, closed);  // 10 movements of 90 samples, each in two parts (64 + the rest)
  LONGS_EQUAL(10, events);
}
