// Fixed-capacity single-producer single-consumer queue: a power-of-two ring of T with two
// monotonic counters. Lock-free and wait-free on both sides: the producer only stores `head_`
// (release) after writing the slot, the consumer only stores `tail_` (release) after reading
// it; each side loads the other's counter with acquire. One allocation, in the constructor
// (sized at start-up, before mlockall); none per push or pop. No exceptions.
//
//   SpscQueue<Item> q(8192);          // capacity rounded up to a power of two
//   producer: if (!q.try_push(item)) ++lost;   // never blocks
//   consumer: Item it; while (q.try_pop(it)) use(it);
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>

namespace jt {

template <typename T>
class SpscQueue {
  static_assert(std::is_trivially_copyable_v<T>,
                "items are copied into the ring with plain assignment");

 public:
  /// Capacity is rounded up to a power of two (at least 2).
  explicit SpscQueue(std::size_t min_capacity)
      : capacity_(round_up(min_capacity)), mask_(capacity_ - 1), buf_(new T[capacity_]) {}

  SpscQueue(const SpscQueue&) = delete;
  SpscQueue& operator=(const SpscQueue&) = delete;

  std::size_t capacity() const { return capacity_; }

  /// Producer side. false when full (the caller counts the loss); the item is not stored.
  bool try_push(const T& item) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ >= capacity_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ >= capacity_) return false;
    }
    buf_[static_cast<std::size_t>(head & mask_)] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer side. false when empty.
  bool try_pop(T& item) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return false;
    }
    item = buf_[static_cast<std::size_t>(tail & mask_)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Items held (exact from either side's own thread, approximate from a third).
  std::size_t size() const {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    const std::uint64_t head = head_.load(std::memory_order_acquire);
    return static_cast<std::size_t>(head - tail);
  }
  bool empty() const { return size() == 0; }
  /// Highest size() seen by the producer at a push (for the run summary: how close to full).
  std::size_t high_water() const { return high_water_.load(std::memory_order_relaxed); }
  /// Producer side: records the fill level (call after a push; one acquire load).
  void note_fill() {
    const std::size_t n = static_cast<std::size_t>(head_.load(std::memory_order_relaxed) -
                                                   tail_.load(std::memory_order_acquire));
    if (n > high_water_.load(std::memory_order_relaxed))
      high_water_.store(n, std::memory_order_relaxed);
  }

 private:
  static std::size_t round_up(std::size_t n) {
    std::size_t c = 2;
    while (c < n) c <<= 1;
    return c;
  }

  const std::size_t capacity_;
  const std::uint64_t mask_;
  std::unique_ptr<T[]> buf_;
  // Producer and consumer counters on their own cache lines (no false sharing).
  alignas(64) std::atomic<std::uint64_t> head_{0};
  std::uint64_t tail_cache_ = 0;  ///< producer's last view of tail_
  std::atomic<std::size_t> high_water_{0};
  alignas(64) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t head_cache_ = 0;  ///< consumer's last view of head_
};

}  // namespace jt
