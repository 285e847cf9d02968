// SpscQueue: capacity rounding, full / empty edges, wrap-around, and a two-thread stress test
// that checks every item arrives once, in order.
#include <cstdint>
#include <thread>

#include "jumptrack/core/spsc_queue.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using jt::SpscQueue;

namespace {
struct Item {
  std::uint64_t seq;
  std::uint64_t check;  ///< a function of seq: a torn or stale slot shows up as a mismatch
};
std::uint64_t mix(std::uint64_t s) { return s * 0x9E3779B97F4A7C15ull ^ (s >> 7); }
}  // namespace

TEST_GROUP(SpscQueue){};

TEST(SpscQueue, CapacityIsRoundedUpToAPowerOfTwo) {
  LONGS_EQUAL(2, SpscQueue<int>(0).capacity());
  LONGS_EQUAL(8, SpscQueue<int>(5).capacity());
  LONGS_EQUAL(1024, SpscQueue<int>(1024).capacity());
  LONGS_EQUAL(2048, SpscQueue<int>(1025).capacity());
}

TEST(SpscQueue, FullRefusesAndEmptyReportsFalse) {
  SpscQueue<int> q(4);
  int v = -1;
  CHECK_FALSE(q.try_pop(v));
  for (int i = 0; i < 4; ++i) CHECK_TRUE(q.try_push(i));
  CHECK_FALSE(q.try_push(99));  // full: refused, not overwritten
  LONGS_EQUAL(4, q.size());
  for (int i = 0; i < 4; ++i) {
    CHECK_TRUE(q.try_pop(v));
    LONGS_EQUAL(i, v);
  }
  CHECK_FALSE(q.try_pop(v));
  CHECK_TRUE(q.empty());
}

TEST(SpscQueue, WrapsAroundManyTimesInOrder) {
  SpscQueue<int> q(8);
  int next_in = 0, next_out = 0, v = 0;
  for (int round = 0; round < 1000; ++round) {
    const int n = 1 + round % 8;  // varying fill levels cross the wrap point at every offset
    for (int i = 0; i < n; ++i) CHECK_TRUE(q.try_push(next_in++));
    for (int i = 0; i < n; ++i) {
      CHECK_TRUE(q.try_pop(v));
      LONGS_EQUAL(next_out++, v);
    }
  }
  LONGS_EQUAL(next_in, next_out);
}

TEST(SpscQueue, HighWaterRecordsTheFullestPoint) {
  SpscQueue<int> q(16);
  for (int i = 0; i < 11; ++i) {
    CHECK_TRUE(q.try_push(i));
    q.note_fill();
  }
  int v;
  while (q.try_pop(v)) {
  }
  CHECK_TRUE(q.try_push(1));
  q.note_fill();
  LONGS_EQUAL(11, q.high_water());
}

// Two threads, a small queue (so it is full and empty often), 500 k items: each arrives exactly
// once and in order, and the refused pushes are retried so nothing is lost.
TEST(SpscQueue, TwoThreadStressKeepsOrderWithoutLossOrDuplication) {
  constexpr std::uint64_t kItems = 500'000;
  SpscQueue<Item> q(64);
  std::uint64_t refused = 0;
  std::thread producer([&] {
    for (std::uint64_t s = 0; s < kItems; ++s) {
      const Item it{s, mix(s)};
      while (!q.try_push(it)) {
        ++refused;
        std::this_thread::yield();
      }
    }
  });
  std::uint64_t expected = 0, bad_order = 0, bad_check = 0;
  Item it{};
  while (expected < kItems) {
    if (!q.try_pop(it)) {
      std::this_thread::yield();
      continue;
    }
    if (it.seq != expected) ++bad_order;
    if (it.check != mix(it.seq)) ++bad_check;
    expected = it.seq + 1;
  }
  producer.join();
  UNSIGNED_LONGS_EQUAL(0, bad_order);
  UNSIGNED_LONGS_EQUAL(0, bad_check);
  UNSIGNED_LONGS_EQUAL(kItems, expected);
  CHECK_FALSE(q.try_pop(it));  // nothing duplicated after the last one
}
