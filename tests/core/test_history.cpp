// HistoryRing: packing, wrap-around, holds(), pins and holes, clear(), and two threads (a
// writer that pushes and pins, a reader that checks every entry it reads is complete).
#include <cstdint>
#include <thread>
#include <vector>

#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/history.hpp"
#include "jumptrack/core/spsc_queue.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>
#include <CppUTest/TestMemoryAllocator.h>

using namespace jt;
using namespace jt::state;

namespace {
// Entry `index` holds time 1000 * index and x, P filled with the value index: a torn or stale
// entry shows up as a mismatch.
bool push_marked(HistoryRing& h, Ekf::StateVec& x, Ekf::StateMat& P) {
  const std::uint64_t index = h.total_pushed();
  const float v = static_cast<float>(index);
  x.setConstant(v);
  P.setConstant(v);
  return h.push(static_cast<std::int64_t>(index) * 1000, 0.001f, x, P,
                static_cast<std::uint32_t>(index));
}

bool entry_is(const HistoryEntry& e, std::uint64_t index) {
  const float v = static_cast<float>(index);
  if (e.time_ns != static_cast<std::int64_t>(index) * 1000 || e.status != index) return false;
  for (int i = 0; i < kSize; ++i)
    if (e.x[i] != v) return false;
  for (int i = 0; i < kPackedSize; ++i)
    if (e.P_packed[i] != v) return false;
  return true;
}

void push_n(HistoryRing& h, int n, std::vector<bool>* stored = nullptr) {
  Ekf::StateVec x;
  Ekf::StateMat P;
  for (int i = 0; i < n; ++i) {
    const bool ok = push_marked(h, x, P);
    if (stored) stored->push_back(ok);
  }
}
}  // namespace

TEST_GROUP(History){};

TEST(History, PackedEntryRoundTripAndSize) {
  Ekf::StateMat P;
  for (int i = 0; i < kSize; ++i)
    for (int j = 0; j < kSize; ++j)
      P(i, j) = static_cast<float>(std::min(i, j) + 0.5 * std::max(i, j));
  float packed[kPackedSize];
  pack_upper(P, packed);
  Ekf::StateMat Q;
  unpack_upper(packed, Q);
  CHECK(P == Q);
  Eigen::Matrix<double, kSize, kSize> Qd;
  unpack_upper(packed, Qd);
  CHECK(P.cast<double>() == Qd);
  CHECK(sizeof(HistoryEntry) <= 1500);  // per-step budget of the issue: <= 1.5 kB
}

TEST(History, WrapsAroundOverwritingTheOldestWithoutAllocating) {
  HistoryRing ring(8);
  Ekf ekf;
  GlobalMemoryAccountant accountant;
  accountant.start();
  for (int k = 0; k < 20; ++k) CHECK_TRUE(ring.push(k, 1e-3f, ekf.x(), ekf.P()));
  accountant.stop();
  STRCMP_CONTAINS("has not noticed any allocations", accountant.report().asCharString());
  LONGS_EQUAL(8, ring.capacity());
  LONGS_EQUAL(8, ring.size());
  LONGS_EQUAL(20, ring.total_pushed());
  LONGS_EQUAL(12, ring.oldest_index());
  CHECK(!ring.holds(11) && ring.holds(12) && ring.holds(19) && !ring.holds(20));
  LONGS_EQUAL(15, ring.at(15).time_ns);
  LONGS_EQUAL(19, ring.at(19).time_ns);
  CHECK_FALSE(ring.has_hole());
  LONGS_EQUAL(0, ring.holes());
}

TEST(History, HoldsTheLastCapacityEntriesWhileFilling) {
  HistoryRing ring(4);
  CHECK_FALSE(ring.holds(0));
  LONGS_EQUAL(0, ring.size());
  push_n(ring, 3);
  LONGS_EQUAL(3, ring.size());
  LONGS_EQUAL(0, ring.oldest_index());
  CHECK(ring.holds(0) && ring.holds(2) && !ring.holds(3));
  for (std::uint64_t k = 0; k < 3; ++k) CHECK_TRUE(entry_is(ring.at(k), k));
  UNSIGNED_LONGS_EQUAL(2, ring.status(2));
  push_n(ring, 3);  // 3..5: 4 and 5 take the slots of 0 and 1
  CHECK(!ring.holds(1) && ring.holds(2) && ring.holds(5));
  for (std::uint64_t k = 2; k < 6; ++k) CHECK_TRUE(entry_is(ring.at(k), k));
}

TEST(History, PinnedEntriesAreNeverOverwrittenAndTheHoleIsReported) {
  HistoryRing h(8);
  push_n(h, 4);                  // indices 0..3
  CHECK_TRUE(h.note_handed(0));  // a segment from index 0 goes to the smoother
  std::vector<bool> stored;
  push_n(h, 6, &stored);  // 4..9: 8 and 9 would overwrite the pinned 0 and 1
  CHECK_TRUE(stored[0] && stored[1] && stored[2] && stored[3]);
  CHECK_FALSE(stored[4]);
  CHECK_FALSE(stored[5]);
  CHECK_TRUE(h.has_hole());
  UNSIGNED_LONGS_EQUAL(9, h.hole_last());
  UNSIGNED_LONGS_EQUAL(2, h.holes());
  UNSIGNED_LONGS_EQUAL(10, h.total_pushed());  // a hole is counted: indices stay sample indices
  CHECK_TRUE(entry_is(h.at(0), 0));            // the pinned entries still hold their own data
  CHECK_TRUE(entry_is(h.at(1), 1));
  h.note_done();  // releases the pin
  stored.clear();
  push_n(h, 1, &stored);  // index 10 overwrites index 2: nothing pinned any more
  CHECK_TRUE(stored[0]);
  CHECK_TRUE(entry_is(h.at(10), 10));
  CHECK_TRUE(h.holds(10));
  CHECK_TRUE(h.holds(3));
  CHECK_FALSE(h.holds(2));
  CHECK_FALSE(h.holds(11));
  UNSIGNED_LONGS_EQUAL(9, h.hole_last());  // the last hole stays reported
}

TEST(History, OnlyTheOldestUnfinishedSegmentHoldsThePin) {
  HistoryRing h(8);
  push_n(h, 4);
  CHECK_TRUE(h.note_handed(1));  // two segments handed, from 1 and from 3
  CHECK_TRUE(h.note_handed(3));
  std::vector<bool> stored;
  push_n(h, 6, &stored);  // 4..9: 8 would overwrite 0 (free), 9 would overwrite the pinned 1
  CHECK_TRUE(stored[4]);
  CHECK_FALSE(stored[5]);
  h.note_done();  // the segment from 1 is done; the one from 3 still pins 3..
  stored.clear();
  push_n(h, 3, &stored);  // 10, 11 overwrite 2 and 3: 10 is free, 11 is pinned
  CHECK_TRUE(stored[0]);
  CHECK_FALSE(stored[1]);
  CHECK_FALSE(stored[2]);  // 12 would overwrite 4, after the pinned first 3: also kept
  UNSIGNED_LONGS_EQUAL(12, h.hole_last());
  CHECK_TRUE(entry_is(h.at(3), 3));
  CHECK_TRUE(entry_is(h.at(4), 4));
}

TEST(History, TooManyPinnedSegmentsAreRefused) {
  HistoryRing h(4);
  for (std::size_t i = 0; i < HistoryRing::kMaxPinned; ++i) CHECK_TRUE(h.note_handed(0));
  CHECK_FALSE(h.note_handed(0));
  h.note_done();
  CHECK_TRUE(h.note_handed(0));
}

TEST(History, ClearForgetsEntriesHolesAndPins) {
  HistoryRing h(4);
  push_n(h, 2);
  CHECK_TRUE(h.note_handed(0));
  push_n(h, 4);  // 4 and 5 become holes
  CHECK_TRUE(h.has_hole());
  h.clear();
  LONGS_EQUAL(0, h.total_pushed());
  LONGS_EQUAL(0, h.size());
  CHECK_FALSE(h.holds(0));
  CHECK_FALSE(h.has_hole());
  LONGS_EQUAL(0, h.holes());
  std::vector<bool> stored;
  push_n(h, 9, &stored);  // the old pin is gone: every push is stored
  for (bool ok : stored) CHECK_TRUE(ok);
  CHECK_TRUE(entry_is(h.at(8), 8));
  CHECK_FALSE(h.has_hole());
}

// Publication: a writer thread pushes 2000 entries into a ring that holds them all (no slot
// is written twice, so the reader's reads race with nothing); the reader checks each entry as
// soon as total_pushed() says it is held: it must be completely written, not the zeros the
// ring was allocated with.
TEST(History, TwoThreadsAnEntrySeenHeldIsComplete) {
  constexpr std::uint64_t kPushes = 2000;
  HistoryRing h(kPushes);
  std::thread writer([&] {
    Ekf::StateVec x;
    Ekf::StateMat P;
    for (std::uint64_t k = 0; k < kPushes; ++k) push_marked(h, x, P);
  });
  std::uint64_t next = 0, bad = 0, polls = 0;
  while (next < kPushes) {
    const std::uint64_t total = h.total_pushed();
    ++polls;
    if (total == next) std::this_thread::yield();
    for (; next < total; ++next) {
      CHECK_TRUE(h.holds(next));
      if (!entry_is(h.at(next), next)) ++bad;
    }
  }
  writer.join();
  UNSIGNED_LONGS_EQUAL(0, bad);
  UNSIGNED_LONGS_EQUAL(kPushes, next);
  CHECK_TRUE(polls > 0);
}

// Pins across threads: a writer pushes 20 000 entries into a 256-entry ring (it wraps 78
// times) and hands a 100-entry segment every 150 pushes (pinned first, and only when it
// holds no hole, as the segmenter does); the reader checks each segment entry by entry while
// the writer goes on, then releases it. No entry of a pinned segment may be overwritten.
TEST(History, TwoThreadsPinnedSegmentsStayIntactWhileTheWriterWraps) {
  constexpr std::uint64_t kPushes = 20'000;
  constexpr std::uint64_t kSegment = 100, kEvery = 150;
  HistoryRing h(256);
  struct Job {
    std::uint64_t first, last;
  };
  SpscQueue<Job> jobs(HistoryRing::kMaxPinned);
  std::uint64_t handed = 0, refused = 0, skipped = 0;
  std::thread writer([&] {
    Ekf::StateVec x;
    Ekf::StateMat P;
    for (std::uint64_t k = 0; k < kPushes; ++k) {
      push_marked(h, x, P);
      if (k + 1 < kSegment || (k + 1) % kEvery != 0) continue;
      const Job job{k + 1 - kSegment, k};
      if (h.has_hole() && job.first <= h.hole_last()) {
        ++skipped;
        continue;
      }
      if (!h.note_handed(job.first)) {
        ++refused;
        continue;
      }
      while (!jobs.try_push(job)) std::this_thread::yield();  // holds kMaxPinned: always fits
      ++handed;
    }
    while (!jobs.try_push(Job{1, 0})) std::this_thread::yield();  // end marker
  });
  std::uint64_t bad = 0, checked = 0, segments = 0;
  for (;;) {
    Job job;
    if (!jobs.try_pop(job)) {
      std::this_thread::yield();
      continue;
    }
    if (job.first > job.last) break;
    for (std::uint64_t k = job.first; k <= job.last; ++k) {
      if (!entry_is(h.at(k), k)) ++bad;
      ++checked;
    }
    h.note_done();
    ++segments;
  }
  writer.join();
  UNSIGNED_LONGS_EQUAL(0, bad);
  UNSIGNED_LONGS_EQUAL(handed, segments);
  UNSIGNED_LONGS_EQUAL(segments * kSegment, checked);
  UNSIGNED_LONGS_EQUAL(kPushes, h.total_pushed());
  UNSIGNED_LONGS_EQUAL(0, refused);
  CHECK_TRUE(segments > 0);
  // every push either stored or counted as a hole; segments are offered after each hole
  UNSIGNED_LONGS_EQUAL(kPushes / kEvery, handed + skipped);
}
