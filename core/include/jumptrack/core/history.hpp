// The filter history the smoother reads: one entry per forward step (time step, x, packed P,
// fusion status) in a fixed-capacity ring, written by the forward filter and read by the
// smoother, possibly on another thread (docs/filter.md#the-rts-smoother, docs/logging.md).
//
// Memory: one allocation at construction (capacity entries), none per sample. No exceptions.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>

#include "jumptrack/core/ekf.hpp"

namespace jt {

constexpr int kPackedSize = state::kSize * (state::kSize + 1) / 2;  // 325

/// One step of filter history.
struct HistoryEntry {
  std::int64_t time_ns;
  float dt_s;  ///< time step from the previous entry to this one (0 for the first)
  /// the forward filter's FilterStatus bits of this step; the backward pass reads
  /// kStatusVelocityReset (fits in what was padding)
  std::uint32_t status;
  /// variance the disturbance gate added to each a_g entry at this step (Ekf::accel_inflation_var,
  /// MotionAiding::accel_gate_nis): part of this step's process noise, for the backward pass
  float accel_inflation_var;
  float x[state::kSize];
  float P_packed[kPackedSize];  ///< upper triangle of P, row by row
};

// The docs and the capacity limits of the configuration quote this size (docs/configuration.md).
static_assert(sizeof(HistoryEntry) == 1424, "update the 1424 B of docs and config.cpp");

/// Where P(i, i) sits in P_packed (the upper triangle row by row: row i starts after
/// kSize + (kSize - 1) + ... + (kSize - i + 1) entries).
constexpr int packed_diagonal_index(int i) { return i * state::kSize - i * (i - 1) / 2; }
static_assert(packed_diagonal_index(state::kSize - 1) == kPackedSize - 1, "last entry is P(n, n)");

void pack_upper(const Ekf::StateMat& P, float* packed);
void unpack_upper(const float* packed, Ekf::StateMat& P);
/// The same, widened to double (the backward pass works in double).
void unpack_upper(const float* packed, Eigen::Matrix<double, state::kSize, state::kSize>& P);

/// Fixed-capacity ring of history entries, indexed from the start of the run (monotonic).
/// One writer (the forward filter) and one reader (the smoother) may run on two threads:
///  - the writer stores an entry, then publishes the new count (release); a reader's holds()
///    loads it (acquire), so an entry it sees held is completely written;
///  - segments handed to a reader are pinned: note_handed(first) by the writer, note_done() by
///    the reader when it no longer reads them (release / acquire). The writer never overwrites
///    a pinned entry; when it would, it leaves that slot alone (a hole: hole_last()), and the
///    segmenter starts no segment before the hole. So the ring needs capacity = longest
///    segment + the samples that arrive while the smoother is busy (the headroom).
/// Without pins (a smoother that runs inside the writer's thread, the tests) it is a plain
/// ring: the oldest entry is overwritten when full.
class HistoryRing {
 public:
  static constexpr std::size_t kMaxPinned = 256;  ///< segments handed and not yet done

  explicit HistoryRing(std::size_t capacity);

  std::size_t capacity() const { return capacity_; }
  /// Index of the next entry: the count of entries pushed (stored or holes) since clear().
  std::uint64_t total_pushed() const { return total_.load(std::memory_order_acquire); }
  /// Entries within the ring's reach (at most capacity).
  std::size_t size() const {
    const std::uint64_t total = total_pushed();
    return static_cast<std::size_t>(total < capacity_ ? total : capacity_);
  }
  std::uint64_t oldest_index() const { return total_pushed() - size(); }
  /// Whether `index` is within the last capacity entries. A hole's index counts as held (its
  /// slot keeps the pinned entry's data): callers check has_hole() / hole_last().
  bool holds(std::uint64_t index) const {
    const std::uint64_t total = total_pushed();
    return index < total && total - index <= capacity_;
  }
  const HistoryEntry& at(std::uint64_t index) const { return entries_[slot(index)]; }
  std::uint32_t status(std::uint64_t index) const { return entries_[slot(index)].status; }

  // Writer side.
  void clear();
  /// Appends one entry. false: the slot was pinned and left alone (the index became a hole).
  bool push(std::int64_t time_ns, float dt_s, const Ekf::StateVec& x, const Ekf::StateMat& P,
            std::uint32_t status = 0, float accel_inflation_var = 0.0f);
  /// The last index not stored because of a pin (valid when has_hole()).
  std::uint64_t hole_last() const { return hole_last_; }
  bool has_hole() const { return has_hole_; }
  /// Entries not stored because of a pin, since clear().
  std::uint64_t holes() const { return holes_; }
  /// A segment from `first` was handed to the reader. false: too many pinned (not pinned).
  bool note_handed(std::uint64_t first);

  // Reader side: the oldest handed segment is finished.
  void note_done() { done_.fetch_add(1, std::memory_order_release); }

 private:
  std::size_t slot(std::uint64_t index) const {
    return static_cast<std::size_t>(index % capacity_);
  }

  std::size_t capacity_;
  std::unique_ptr<HistoryEntry[]> entries_;
  std::atomic<std::uint64_t> total_{0};
  std::uint64_t hole_last_ = 0;
  bool has_hole_ = false;
  std::uint64_t holes_ = 0;
  std::uint64_t pinned_first_[kMaxPinned] = {};
  std::uint64_t handed_ = 0;
  std::atomic<std::uint64_t> done_{0};
};

}  // namespace jt
