#include "jumptrack/core/smoother.hpp"

#include <cmath>
#include <limits>
#include <utility>  // std::swap

#include "jumptrack/core/model.hpp"

namespace jt {

using namespace state;

RtsSmoother::RtsSmoother(const FilterParams& params, SmootherPrecision precision,
                         SmootherCovariance covariance)
    : params_(params), precision_(precision), covariance_(covariance) {}

namespace {

constexpr int kErr = RtsSmoother::kErr;
template <typename S>
using ErrVecS = RtsSmoother::ErrVecT<S>;
template <typename S>
using ErrMatS = RtsSmoother::ErrMatT<S>;
template <typename S>
using Vec25S = RtsSmoother::StateVecT<S>;
template <typename S>
using Mat25S = RtsSmoother::StateMatT<S>;

// P M P^T = L D L^T with symmetric (diagonal) pivoting, M symmetric positive semi-definite.
// Left-looking with the running diagonal of the Schur complement, as LAPACK dpstf2: each step
// takes the largest remaining diagonal as pivot and stops when it is at or below
// `rel_threshold` times the first (the largest of M): the rank-revealing rule of pivoted
// Cholesky. Schur-complement diagonals only shrink, so every later pivot would be below the
// threshold too. (Eigen::LDLT is left-looking and picks pivots from the diagonal of M as
// given, not from the Schur complement: for a unit-diagonal M that is no pivoting at all.)
template <typename S>
struct PivotedLdlt {
  ErrMatS<S> LD;        ///< strict lower part of columns < rank: L; diagonal: D (rest: scratch)
  int perm[kErr] = {};  ///< row i of the factored matrix is row perm[i] of M
  int rank = 0;
};

// Column k of L and D from the gathered column c = M(perm, perm[k]): the rows from kFrom
// (k rounded down to even, so the fixed-size tail stays vectorised and packet-aligned); the
// row below k that this includes lands in the scratch part.
template <typename S, int kFrom>
void ldlt_column(ErrMatS<S>& L, ErrVecS<S>& diag, int k, ErrVecS<S>& c, S limit, bool& ok) {
  constexpr int n = kErr - kFrom;
  auto c_t = c.template tail<n>();
  for (int j = 0; j < k; ++j) c_t -= (L(j, j) * L(k, j)) * L.col(j).template tail<n>();
  const S pivot = c(k);
  ok = pivot > limit;  // also false for NaN
  if (!ok) return;
  const S inv_pivot = S(1) / pivot;
  diag.template tail<n>() -= inv_pivot * c_t.cwiseAbs2();  // rows <= k: -inf stays -inf
  L.col(k).template tail<n>() = inv_pivot * c_t;
  L(k, k) = pivot;
}

template <typename S>
using LdltColumnFn = void (*)(ErrMatS<S>&, ErrVecS<S>&, int, ErrVecS<S>&, S, bool&);
// Indexed by k / 2.
template <typename S>
constexpr LdltColumnFn<S> kLdltColumn[kErr / 2] = {
    &ldlt_column<S, 0>,  &ldlt_column<S, 2>,  &ldlt_column<S, 4>,  &ldlt_column<S, 6>,
    &ldlt_column<S, 8>,  &ldlt_column<S, 10>, &ldlt_column<S, 12>, &ldlt_column<S, 14>,
    &ldlt_column<S, 16>, &ldlt_column<S, 18>, &ldlt_column<S, 20>, &ldlt_column<S, 22>};
static_assert(kErr == 24, "one kernel per even row offset");

template <typename S>
void factor_pivoted_ldlt(const ErrMatS<S>& M, S rel_threshold, PivotedLdlt<S>& f) {
  ErrMatS<S>& L = f.LD;
  ErrVecS<S> diag = M.diagonal();  // Schur-complement diagonal, in pivoted order
  for (int i = 0; i < kErr; ++i) f.perm[i] = i;
  S limit = 0;
  f.rank = kErr;
  for (int k = 0; k < kErr; ++k) {
    // Largest remaining diagonal (eliminated rows hold -inf): a vectorised max over the
    // fixed-size vector, then its first index. A compare-and-select loop over the rows would
    // be one long dependency chain.
    const S best = diag.maxCoeff();
    if (k == 0) limit = rel_threshold * best;
    if (!(best > limit)) {  // also catches pivot <= 0 and NaN
      f.rank = k;
      return;
    }
    int p = k;
    while (p < kErr - 1 && !(diag(p) == best)) ++p;
    if (p != k) {
      std::swap(f.perm[k], f.perm[p]);
      std::swap(diag(k), diag(p));
      L.row(k).head(k).swap(L.row(p).head(k));
    }
    diag(k) = -std::numeric_limits<S>::infinity();  // eliminated; stays -inf below
    ErrVecS<S> c;
    const S* m_col = M.data() + f.perm[k] * kErr;
    for (int i = 0; i < kErr; ++i) c(i) = m_col[f.perm[i]];
    bool ok = false;
    kLdltColumn<S>[k / 2](L, diag, k, c, limit, ok);
    if (!ok) {
      f.rank = k;
      return;
    }
  }
}

}  // namespace

template <typename S>
RtsSmoother::ErrMatT<S> RtsSmoother::to_tangent_t(const StateVecT<S>& x, const StateMatT<S>& P) {
  // T = blockdiag(tangent_map(q), I21): only the attitude rows and columns are transformed.
  constexpr int kRest = kErr - tangent::kAtt.size;
  static_assert(kRest == kSize - kQuat.size, "the blocks after the attitude are the state's");
  const model::Mat34<S> T_att = model::tangent_map<S>(x.template segment<4>(kQuat.offset));
  ErrMatS<S> Pe;
  Pe.template bottomRightCorner<kRest, kRest>() = P.template bottomRightCorner<kRest, kRest>();
  const Eigen::Matrix<S, 3, kRest> top =
      T_att * P.template block<4, kRest>(kQuat.offset, kQuat.end());
  Pe.template topRightCorner<3, kRest>() = top;
  Pe.template bottomLeftCorner<kRest, 3>() = top.transpose();
  const Mat3<S> att = T_att * P.template topLeftCorner<4, 4>() * T_att.transpose();
  Pe.template topLeftCorner<3, 3>() = S(0.5) * (att + att.transpose());
  return Pe;
}

template <typename S>
Eigen::Matrix<float, kSize, 1> RtsSmoother::full_variance_t(const StateVecT<S>& x,
                                                            const ErrMatT<S>& Ps) {
  // B = blockdiag(tangent_lift(q), I21): diag(B Ps B^T) is diag(Ps) outside the quaternion.
  const Mat43<S> B_att = model::tangent_lift<S>(x.template segment<4>(kQuat.offset));
  const Mat43<S> B_P = B_att * Ps.template topLeftCorner<3, 3>();
  Eigen::Matrix<float, kSize, 1> var;
  for (int i = 0; i < kQuat.size; ++i)
    var(kQuat.offset + i) = static_cast<float>(B_P.row(i).dot(B_att.row(i)));
  for (int i = tangent::kAtt.end(); i < kErr; ++i)
    var(i - tangent::kAtt.end() + kQuat.end()) = static_cast<float>(Ps(i, i));
  return var;
}

template <typename S>
void RtsSmoother::predict_tangent_t(const StateVecT<S>& x_filt, S dt_s, const ProcessNoise& noise,
                                    const ErrMatT<S>& P_e, TangentPredictionT<S>& out,
                                    bool velocity_reset, S accel_inflation_var) {
  using TL = tangent::Layout;
  // The model's blocks (docs/filter.md#where-the-model-lives); the smoother linearises with the
  // corrected model whatever the forward filter's variant.
  const model::StateTransition<S> F =
      model::state_transition<S>(x_filt, dt_s, ModelVariant::kCorrected, noise);
  out.x_pred = x_filt;
  model::transition_in_place<S>(F, out.x_pred);
  // F_e = T(x_pred) F B(x_filt) and the noise input map T(x_pred) G.
  const model::TangentTransition<S> Fe =
      model::tangent_transition<S>(F, x_filt.template segment<4>(kQuat.offset));

  // Column pass PFt = P_e F_e^T, then row pass P_pred = F_e PFt; the passes round differently:
  // the row-pass values for both halves.
  ErrMatT<S>& PFt = out.PFt;
  PFt = P_e;
  model::apply_transpose_from_right<TL>(Fe, PFt);
  ErrMatT<S>& Pp = out.P_pred;
  Pp = PFt;
  model::apply_from_left<TL>(Fe, Pp);
  model::mirror_changed<TL>(Fe, model::KeepPass::kRows, Pp);
  // + T_p Q T_p^T, the blocks of Q in the tangent space.
  model::add_process_noise<TL>(Fe, noise, Pp);
  // The disturbance gate's a_g variance of this step (MotionAiding::accel_gate_nis) is process
  // noise the forward filter added after its predict: without it the gain would read the
  // followed tap as a model violation and move a_g by it.
  for (int c = 0; c < tangent::kAccel.size; ++c)
    Pp(tangent::kAccel.offset + c, tangent::kAccel.offset + c) += accel_inflation_var;
  if (velocity_reset) {
    // The forward filter re-initialised v at this step (Safeguards::velocity_reset_nis): v is a
    // new variable, independent of x_k. As a transition, v's rows of F are zero and its process
    // noise is its new variance: v's columns of P_e F_e^T vanish, and v's rows and columns of
    // P_pred are zero but for the diagonal. The gain then has no v column: the v = 0 of the
    // reset step does not reach the states before it (they still follow the other states).
    out.x_pred.template segment<3>(kVel.offset).setZero();
    for (int c = 0; c < 3; ++c) {
      const int i = tangent::kVel.offset + c;
      const S var = Pp(i, i);
      PFt.col(i).setZero();
      Pp.row(i).setZero();
      Pp.col(i).setZero();
      Pp(i, i) = var;  // any positive value: nothing couples to it
    }
  }
}

template <typename S>
int RtsSmoother::step(const HistoryEntry& k, const HistoryEntry& k1, StateVecT<S>& xs,
                      ErrMatT<S>* Ps) {
  // The prediction into k+1, recomputed in S from the stored filtered state.
  Vec25S<S> x_filt;
  for (int i = 0; i < kSize; ++i) x_filt(i) = static_cast<S>(k.x[i]);
  Mat25S<S> P_filt;
  unpack_upper(k.P_packed, P_filt);
  const ErrMatS<S> P_e = to_tangent_t<S>(x_filt, P_filt);
  TangentPredictionT<S> pr;
  predict_tangent_t<S>(x_filt, static_cast<S>(k1.dt_s), params_.process, P_e, pr,
                       (k1.status & kStatusVelocityReset) != 0,
                       static_cast<S>(k1.accel_inflation_var));
  const ErrMatS<S>& P_pred = pr.P_pred;

  // Gain C = P_e F_e^T P_pred^-1 = PFt P_pred^-1. In the tangent space P_pred is
  // positive definite but badly scaled (variances from 1e-14 to 1) and, under hard
  // zero-velocity updates, nearly singular: scale it to unit diagonal and factor it with a
  // pivoted LDLT that stops at a relative threshold; directions past the rank carry no
  // information and get no gain.
  ErrVecS<S> d_inv;
  for (int i = 0; i < kErr; ++i)
    d_inv(i) = P_pred(i, i) > S(0) ? S(1) / std::sqrt(P_pred(i, i)) : S(1);
  PivotedLdlt<S> f;
  factor_pivoted_ldlt<S>(d_inv.asDiagonal() * P_pred * d_inv.asDiagonal(), pivot_threshold<S>(), f);
  const int r = f.rank;

  // Difference of the smoothed k+1 from the prediction, in the tangent space.
  Vec4<S> q_s = xs.template segment<4>(kQuat.offset);
  const Vec4<S> q_p = pr.x_pred.template segment<4>(kQuat.offset);
  if (q_s.dot(q_p) < S(0)) q_s = -q_s;  // same hemisphere: q and -q are one attitude
  ErrVecS<S> delta;
  delta.template head<3>() = S(2) * quat_xi<S>(q_p).transpose() * (q_s - q_p);
  delta.template tail<kErr - 3>() =
      xs.template tail<kSize - 4>() - pr.x_pred.template tail<kSize - 4>();

  // With the pivot permutation Pi (L D L^T = Pi M Pi^T), R = PFt diag(d_inv) Pi^T (its first r
  // columns) and the gain C = R (L D L^T)^-1 Pi diag(d_inv) over the first r pivots; columns
  // past the rank stay zero in C: no gain.
  ErrVecS<S> correction;
  ErrMatS<S> C;  // formed only for the covariance recursion
  if (Ps) {
    // Y = C diag(d) Pi^T solves Y L D L^T = R: two substitutions from the right, column by
    // column (contiguous, each accumulated in a local, stored once).
    ErrMatS<S> Y;
    for (int i = 0; i < r; ++i) Y.col(i) = d_inv(f.perm[i]) * pr.PFt.col(f.perm[i]);
    for (int i = 1; i < r; ++i) {  // Z L^T = R
      ErrVecS<S> acc = Y.col(i);
      for (int j = 0; j < i; ++j) acc -= f.LD(i, j) * Y.col(j);
      Y.col(i) = acc;
    }
    for (int i = 0; i < r; ++i) Y.col(i) /= f.LD(i, i);  // D
    for (int i = r - 2; i >= 0; --i) {                   // Y L = Z D^-1
      ErrVecS<S> acc = Y.col(i);
      for (int j = i + 1; j < r; ++j) acc -= f.LD(j, i) * Y.col(j);
      Y.col(i) = acc;
    }
    C.setZero();
    for (int i = 0; i < r; ++i) C.col(f.perm[i]) = d_inv(f.perm[i]) * Y.col(i);
    correction = C * delta;
  } else {
    // The state alone needs C delta, not C: three substitutions on one vector instead of two
    // on 24 columns, and no covariance products (SmootherCovariance::kFiltered).
    ErrVecS<S> w;
    for (int i = 0; i < r; ++i) w(i) = d_inv(f.perm[i]) * delta(f.perm[i]);
    // On L's contiguous columns: the forward pass as updates of the rows below, the backward
    // one as dot products (a row-by-row recurrence would be one scalar dependency chain).
    for (int j = 0; j + 1 < r; ++j)  // L u = z
      w.segment(j + 1, r - j - 1) -= w(j) * f.LD.col(j).segment(j + 1, r - j - 1);
    for (int i = 0; i < r; ++i) w(i) /= f.LD(i, i);  // D
    for (int i = r - 2; i >= 0; --i)                 // L^T w = u
      w(i) -= f.LD.col(i).segment(i + 1, r - i - 1).dot(w.segment(i + 1, r - i - 1));
    correction.setZero();
    for (int i = 0; i < r; ++i) correction += (w(i) * d_inv(f.perm[i])) * pr.PFt.col(f.perm[i]);
  }

  // Apply: attitude multiplicatively (renormalised), the rest additively.
  const Vec4<S> q = quat_multiply<S>(x_filt.template segment<4>(kQuat.offset),
                                     quat_from_rotvec<S>(correction.template head<3>()));
  xs.template segment<4>(kQuat.offset) = q.normalized();
  xs.template tail<kSize - 4>() =
      x_filt.template tail<kSize - 4>() + correction.template tail<kErr - 3>();
  if (!Ps) return kErr - r;
  // P_s = P_e + C (P_s,next - P_pred) C^T: the second product is symmetric, so only its
  // lower triangle is computed, then mirrored.
  const ErrMatS<S> CD = C * (*Ps - P_pred);
  *Ps = P_e;
  Ps->template triangularView<Eigen::Lower>() += CD * C.transpose();
  for (int j = 1; j < kErr; ++j)
    for (int i = 0; i < j; ++i) (*Ps)(i, j) = (*Ps)(j, i);
  return kErr - r;
}

#define JT_SMOOTHER_INSTANCES(S)                                                                   \
  template RtsSmoother::ErrMatT<S> RtsSmoother::to_tangent_t<S>(const StateVecT<S>&,               \
                                                                const StateMatT<S>&);              \
  template Eigen::Matrix<float, kSize, 1> RtsSmoother::full_variance_t<S>(const StateVecT<S>&,     \
                                                                          const ErrMatT<S>&);      \
  template void RtsSmoother::predict_tangent_t<S>(const StateVecT<S>&, S, const ProcessNoise&,     \
                                                  const ErrMatT<S>&, TangentPredictionT<S>&, bool, \
                                                  S);                                              \
  template int RtsSmoother::step<S>(const HistoryEntry&, const HistoryEntry&, StateVecT<S>&,       \
                                    ErrMatT<S>*);
JT_SMOOTHER_INSTANCES(float)
JT_SMOOTHER_INSTANCES(double)
#undef JT_SMOOTHER_INSTANCES

}  // namespace jt
