// Deferred Rauch-Tung-Striebel smoothing of the float EKF from a fixed-capacity history.
//
// The forward filter pushes, per sample, what the backward pass needs: the time step into
// this sample, the filtered state and the packed upper triangle of the filtered P (1.4 kB).
// The backward pass recomputes each prediction in double from the stored state (f, F and Q of
// the model) and runs in the 24-dimensional tangent space of the state: the quaternion's
// norm direction carries exactly zero variance after the filter's projection (errata 7), and
// a 25-state RTS divides by it. Attitude differences are 3-vectors (2 Xi(q)^T dq), corrections
// are applied multiplicatively. The gain solves against the predicted P without inverting it
// (hard zero-velocity updates make it nearly singular, errata 9): a pivoted LDLT of its
// unit-diagonal scaling, pivots below a relative threshold given no gain.
//
// Memory: one allocation at construction (capacity entries), none per sample or per pass.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#include "jumptrack/core/ekf.hpp"

namespace jt {

constexpr int kPackedSize = state::kSize * (state::kSize + 1) / 2;  // 325

/// One step of filter history.
struct HistoryEntry {
  std::int64_t time_ns;
  float dt_s;        ///< time step from the previous entry to this one (0 for the first)
  float x[state::kSize];
  float P_packed[kPackedSize];  ///< upper triangle of P, row by row
};

void pack_upper(const Ekf::StateMat& P, float* packed);
void unpack_upper(const float* packed, Ekf::StateMat& P);

/// Fixed-capacity ring of history entries (oldest overwritten when full).
class HistoryRing {
 public:
  explicit HistoryRing(std::size_t capacity);

  void clear() { size_ = 0; total_ = 0; }
  /// Appends one entry; overwrites the oldest when full. No allocation.
  void push(std::int64_t time_ns, float dt_s, const Ekf::StateVec& x, const Ekf::StateMat& P);

  std::size_t capacity() const { return capacity_; }
  std::size_t size() const { return size_; }
  /// Index of an entry counted from the start of the run (monotonic); valid while held.
  std::uint64_t total_pushed() const { return total_; }
  std::uint64_t oldest_index() const { return total_ - size_; }
  bool holds(std::uint64_t index) const { return index >= oldest_index() && index < total_; }
  const HistoryEntry& at(std::uint64_t index) const {
    return buf_[static_cast<std::size_t>(index % capacity_)];
  }

 private:
  std::unique_ptr<HistoryEntry[]> buf_;
  std::size_t capacity_;
  std::size_t size_ = 0;
  std::uint64_t total_ = 0;
};

/// One smoothed sample, handed to the caller from last to first.
struct SmoothedSample {
  std::uint64_t index;
  std::int64_t time_ns;
  Ekf::StateVec x;
  Eigen::Matrix<float, state::kSize, 1> var;  ///< diagonal of the smoothed P
};

struct SmootherStats {
  std::size_t steps = 0;
  std::size_t singular_directions = 0;  ///< pivots treated as zero, summed over the steps
};

class RtsSmoother {
 public:
  /// `params` must be those of the forward filter (the backward pass recomputes its predict).
  explicit RtsSmoother(const FilterParams& params);

  /// Smooths entries [first, last] of `ring` (both held). Calls `out` for last..first.
  template <typename Out>
  SmootherStats smooth(const HistoryRing& ring, std::uint64_t first, std::uint64_t last, Out&& out);

  static constexpr int kErr = state::kSize - 1;  ///< tangent-space dimension (24)
  using ErrVec = Eigen::Matrix<double, kErr, 1>;
  using ErrMat = Eigen::Matrix<double, kErr, kErr>;
  /// Relative pivot threshold of the scaled predicted covariance (below: no information).
  static constexpr double kPivotThreshold = 1e-12;

 private:
  /// One backward step: from the smoothed k+1 to the smoothed k. Returns singular pivots.
  int step(const HistoryEntry& k, const HistoryEntry& k1, Eigen::Matrix<double, state::kSize, 1>& xs,
           ErrMat& Ps);
  /// diag(B Ps B^T): the smoothed variances of the 25 states.
  static Eigen::Matrix<float, state::kSize, 1> full_variance(const Eigen::Matrix<double, state::kSize, 1>& x,
                                                             const ErrMat& Ps);
  /// T(q) P T(q)^T with T = blockdiag(2 Xi(q)^T, I): 25 -> 24.
  static ErrMat to_tangent(const Eigen::Matrix<double, state::kSize, 1>& x,
                           const Eigen::Matrix<double, state::kSize, state::kSize>& P);

  FilterParams params_;
};

template <typename Out>
SmootherStats RtsSmoother::smooth(const HistoryRing& ring, std::uint64_t first, std::uint64_t last,
                                  Out&& out) {
  SmootherStats stats;
  if (!ring.holds(first) || !ring.holds(last) || last < first) return stats;
  Eigen::Matrix<double, state::kSize, 1> xs;
  ErrMat Ps;
  Ekf::StateMat Pf;
  const HistoryEntry& end = ring.at(last);
  for (int i = 0; i < state::kSize; ++i) xs(i) = static_cast<double>(end.x[i]);
  unpack_upper(end.P_packed, Pf);
  Ps = to_tangent(xs, Pf.cast<double>());
  SmoothedSample s;
  auto emit = [&](std::uint64_t index, const HistoryEntry& e) {
    s.index = index;
    s.time_ns = e.time_ns;
    s.x = xs.cast<float>();
    s.var = full_variance(xs, Ps);
    out(static_cast<const SmoothedSample&>(s));
  };
  emit(last, end);
  for (std::uint64_t k = last; k > first; --k) {
    stats.singular_directions += static_cast<std::size_t>(step(ring.at(k - 1), ring.at(k), xs, Ps));
    ++stats.steps;
    emit(k - 1, ring.at(k - 1));
  }
  return stats;
}

}  // namespace jt
