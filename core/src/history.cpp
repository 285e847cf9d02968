#include "jumptrack/core/history.hpp"

#include <algorithm>  // std::copy_n

namespace jt {

using namespace state;

// P is exactly symmetric (the filter mirrors what it computes, EkfLong.TenMinutesStayConsistent),
// so row i of the upper triangle is column i of the lower one: contiguous in column-major P.
void pack_upper(const Ekf::StateMat& P, float* packed) {
  int n = 0;
  for (int i = 0; i < kSize; ++i) {
    const int len = kSize - i;
    std::copy_n(P.data() + i * kSize + i, len, packed + n);
    n += len;
  }
}

namespace {
template <typename S>
void unpack_upper_into(const float* packed, Eigen::Matrix<S, kSize, kSize>& P) {
  int n = 0;
  for (int i = 0; i < kSize; ++i) {
    const int len = kSize - i;
    std::copy_n(packed + n, len, P.data() + i * kSize + i);  // widened to S
    n += len;
  }
  P.template triangularView<Eigen::StrictlyUpper>() = P.transpose();
}
}  // namespace

void unpack_upper(const float* packed, Ekf::StateMat& P) { unpack_upper_into(packed, P); }

void unpack_upper(const float* packed, Eigen::Matrix<double, kSize, kSize>& P) {
  unpack_upper_into(packed, P);
}

HistoryRing::HistoryRing(std::size_t capacity)
    : capacity_(capacity > 0 ? capacity : 1),
      entries_(std::make_unique<HistoryEntry[]>(capacity_)) {}

void HistoryRing::clear() {
  total_.store(0, std::memory_order_release);
  has_hole_ = false;
  holes_ = 0;
  hole_last_ = 0;
  handed_ = 0;
  done_.store(0, std::memory_order_release);
}

bool HistoryRing::note_handed(std::uint64_t first) {
  if (handed_ - done_.load(std::memory_order_acquire) >= kMaxPinned) return false;
  pinned_first_[static_cast<std::size_t>(handed_ % kMaxPinned)] = first;
  ++handed_;
  return true;
}

bool HistoryRing::push(std::int64_t time_ns, float dt_s, const Ekf::StateVec& x,
                       const Ekf::StateMat& P, std::uint32_t status, float accel_inflation_var) {
  const std::uint64_t index = total_.load(std::memory_order_relaxed);
  const std::uint64_t done = done_.load(std::memory_order_acquire);
  // The entry this slot holds now (index - capacity) may still be read by the smoother.
  if (done < handed_ && index >= capacity_ &&
      index - capacity_ >= pinned_first_[static_cast<std::size_t>(done % kMaxPinned)]) {
    has_hole_ = true;
    hole_last_ = index;
    ++holes_;
    total_.store(index + 1, std::memory_order_release);
    return false;
  }
  HistoryEntry& e = entries_[slot(index)];
  e.time_ns = time_ns;
  e.dt_s = dt_s;
  e.status = status;
  e.accel_inflation_var = accel_inflation_var;
  for (int i = 0; i < kSize; ++i) e.x[i] = x(i);
  pack_upper(P, e.P_packed);
  total_.store(index + 1, std::memory_order_release);
  return true;
}

}  // namespace jt
