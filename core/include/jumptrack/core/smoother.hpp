// Deferred Rauch-Tung-Striebel smoothing of the float EKF from a fixed-capacity history.
//
// The forward filter pushes, per sample, what the backward pass needs: the time step into
// this sample, the filtered state and the packed upper triangle of the filtered P (1.4 kB).
// The backward pass recomputes each prediction from the stored state (f, F and Q of the model),
// in float by default or in double (SmootherPrecision, docs/filter.md#smoother-precision), and runs
// in the 24-dimensional tangent space of the state: the quaternion's norm direction carries exactly
// zero variance after the filter's projection (docs/filter.md#correction-7), and a 25-state RTS
// divides by it. Attitude differences are 3-vectors (2 Xi(q)^T dq), corrections are applied
// multiplicatively. F, T, B and Q are never formed: their blocks are applied directly (F_e is I
// plus the attitude rows and the dt, dt^2/2 blocks). The gain solves against the predicted P
// without inverting it (hard zero-velocity updates make it nearly singular,
// docs/filter.md#correction-9): a diagonally pivoted LDLT of its unit-diagonal scaling that stops
// at the first pivot below a relative threshold; directions past that rank get no gain. With
// SmootherCovariance::kFiltered the covariance recursion is skipped: the gain is applied to one
// vector and the rows keep the filtered variance (docs/filter.md#smoother-covariance).
//
// The history ring is history.hpp's. Memory: no allocation per pass.
#pragma once

#include <cstddef>
#include <cstdint>

#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/history.hpp"

namespace jt {

/// One smoothed sample, handed to the caller from last to first.
struct SmoothedSample {
  std::uint64_t index;
  std::int64_t time_ns;
  Ekf::StateVec x;
  /// diagonal of the smoothed P; of the filtered P with SmootherCovariance::kFiltered
  Eigen::Matrix<float, state::kSize, 1> var;
};

struct SmootherStats {
  std::size_t steps = 0;
  std::size_t singular_directions = 0;  ///< pivots treated as zero, summed over the steps
};

class RtsSmoother {
 public:
  /// `params` must be those of the forward filter (the backward pass recomputes its predict).
  explicit RtsSmoother(const FilterParams& params,
                       SmootherPrecision precision = SmootherPrecision::kFloat,
                       SmootherCovariance covariance = SmootherCovariance::kSmoothed);
  const FilterParams& params() const { return params_; }
  SmootherPrecision precision() const { return precision_; }
  SmootherCovariance covariance() const { return covariance_; }

  /// Smooths entries [first, last] of `ring` (both held). Calls `out` for last..first.
  template <typename Out>
  SmootherStats smooth(const HistoryRing& ring, std::uint64_t first, std::uint64_t last,
                       Out&& out) {
    return precision_ == SmootherPrecision::kFloat ? smooth_in<float>(ring, first, last, out)
                                                   : smooth_in<double>(ring, first, last, out);
  }

  static constexpr int kErr = tangent::kSize;  ///< tangent-space dimension (24, state.hpp)
  template <typename S>
  using ErrVecT = Eigen::Matrix<S, kErr, 1>;
  template <typename S>
  using ErrMatT = Eigen::Matrix<S, kErr, kErr>;
  template <typename S>
  using StateVecT = Eigen::Matrix<S, state::kSize, 1>;
  template <typename S>
  using StateMatT = Eigen::Matrix<S, state::kSize, state::kSize>;
  using ErrVec = ErrVecT<double>;
  using ErrMat = ErrMatT<double>;
  using StateVecD = StateVecT<double>;
  using StateMatD = StateMatT<double>;
  /// Relative pivot threshold of the scaled predicted covariance (below: no information), per
  /// precision: about 4500 and 40 units in the last place of the unit diagonal.
  template <typename S>
  static constexpr S pivot_threshold() {
    return sizeof(S) == sizeof(double) ? S(1e-12) : S(5e-6);
  }

  /// The prediction of one backward step in the tangent space (F_e = T(x_pred) F B(x_filt)).
  template <typename S>
  struct TangentPredictionT {
    StateVecT<S> x_pred;  ///< f(x_filt)
    ErrMatT<S> PFt;       ///< P_e F_e^T, the cross covariance of x_k and x_pred
    ErrMatT<S> P_pred;    ///< F_e P_e F_e^T + T(x_pred) Q T(x_pred)^T
  };
  using TangentPrediction = TangentPredictionT<double>;

  // The structured products of the backward pass, public so the tests can hold them
  // against the dense products T P T^T, T F B and B P B^T. The double overloads call the
  // templates' double instances.
  /// T(q) P T(q)^T with T = blockdiag(2 Xi(q)^T, I): 25 -> 24.
  template <typename S>
  static ErrMatT<S> to_tangent_t(const StateVecT<S>& x, const StateMatT<S>& P);
  static ErrMat to_tangent(const StateVecD& x, const StateMatD& P) { return to_tangent_t(x, P); }
  /// The prediction from (x_filt, P_e) over dt_s. F_e is I except the attitude rows (attitude
  /// and rate columns) and the dt, dt^2/2 blocks of the velocity and position rows.
  /// With velocity_reset (the forward filter re-initialised v at the step predicted into), v's
  /// rows of F_e are zero: v's columns of PFt and v's couplings in P_pred vanish.
  /// accel_inflation_var is the disturbance gate's a_g variance of that step (HistoryEntry).
  template <typename S>
  static void predict_tangent_t(const StateVecT<S>& x_filt, S dt_s, const ProcessNoise& noise,
                                const ErrMatT<S>& P_e, TangentPredictionT<S>& out,
                                bool velocity_reset, S accel_inflation_var);
  static void predict_tangent(const StateVecD& x_filt, double dt_s, const ProcessNoise& noise,
                              const ErrMat& P_e, TangentPrediction& out,
                              bool velocity_reset = false, double accel_inflation_var = 0.0) {
    predict_tangent_t(x_filt, dt_s, noise, P_e, out, velocity_reset, accel_inflation_var);
  }
  /// diag(B Ps B^T): the smoothed variances of the 25 states.
  template <typename S>
  static Eigen::Matrix<float, state::kSize, 1> full_variance_t(const StateVecT<S>& x,
                                                               const ErrMatT<S>& Ps);
  static Eigen::Matrix<float, state::kSize, 1> full_variance(const StateVecD& x, const ErrMat& Ps) {
    return full_variance_t(x, Ps);
  }

 private:
  /// Asks the cache for an entry the next step reads.
  static void prefetch(const HistoryEntry& e) {
#if defined(__GNUC__)
    const char* p = reinterpret_cast<const char*>(&e);
    for (std::size_t off = 0; off < sizeof(HistoryEntry); off += 64) __builtin_prefetch(p + off);
#else
    (void)e;
#endif
  }
  template <typename S, typename Out>
  SmootherStats smooth_in(const HistoryRing& ring, std::uint64_t first, std::uint64_t last,
                          Out& out);
  /// One backward step: from the smoothed k+1 to the smoothed k, with the smoothed covariance
  /// when `Ps` is not null (kSmoothed) and the state alone otherwise. Returns singular pivots.
  template <typename S>
  int step(const HistoryEntry& k, const HistoryEntry& k1, StateVecT<S>& xs, ErrMatT<S>* Ps);

  FilterParams params_;
  SmootherPrecision precision_;
  SmootherCovariance covariance_;
};

template <typename S, typename Out>
SmootherStats RtsSmoother::smooth_in(const HistoryRing& ring, std::uint64_t first,
                                     std::uint64_t last, Out& out) {
  SmootherStats stats;
  if (!ring.holds(first) || !ring.holds(last) || last < first) return stats;
  StateVecT<S> xs;
  ErrMatT<S> Ps;
  StateMatT<S> Pf;
  const HistoryEntry& end = ring.at(last);
  for (int i = 0; i < state::kSize; ++i) xs(i) = static_cast<S>(end.x[i]);
  unpack_upper(end.P_packed, Pf);
  Ps = to_tangent_t<S>(xs, Pf);
  const bool smoothed_cov = covariance_ == SmootherCovariance::kSmoothed;
  SmoothedSample s;
  auto emit = [&](std::uint64_t index, const HistoryEntry& e) {
    s.index = index;
    s.time_ns = e.time_ns;
    s.x = xs.template cast<float>();
    if (smoothed_cov) {
      s.var = full_variance_t<S>(xs, Ps);
    } else {
      for (int i = 0; i < state::kSize; ++i) s.var(i) = e.P_packed[packed_diagonal_index(i)];
    }
    out(static_cast<const SmoothedSample&>(s));
  };
  emit(last, end);
  for (std::uint64_t k = last; k > first; --k) {
    if (k - 1 > first) prefetch(ring.at(k - 2));  // the walk runs backwards through memory
    stats.singular_directions += static_cast<std::size_t>(
        step<S>(ring.at(k - 1), ring.at(k), xs, smoothed_cov ? &Ps : nullptr));
    ++stats.steps;
    emit(k - 1, ring.at(k - 1));
  }
  return stats;
}

}  // namespace jt
