#include "jumptrack/core/smoother.hpp"

#include <cmath>
#include <limits>
#include <utility>  // std::swap

#include "jumptrack/core/model.hpp"

namespace jt {

using namespace state;
using Vec25d = Eigen::Matrix<double, kSize, 1>;
using Mat25d = Eigen::Matrix<double, kSize, kSize>;

RtsSmoother::RtsSmoother(const FilterParams& params) : params_(params) {}

namespace {

constexpr int kErr = RtsSmoother::kErr;
using ErrVec = RtsSmoother::ErrVec;
using ErrMat = RtsSmoother::ErrMat;
using Mat3d = Mat3<double>;
using Mat43d = Mat43<double>;

// P M P^T = L D L^T with symmetric (diagonal) pivoting, M symmetric positive semi-definite.
// Left-looking with the running diagonal of the Schur complement, as LAPACK dpstf2: each step
// takes the largest remaining diagonal as pivot and stops when it is at or below
// `rel_threshold` times the first (the largest of M): the rank-revealing rule of pivoted
// Cholesky. Schur-complement diagonals only shrink, so every later pivot would be below the
// threshold too. (Eigen::LDLT is left-looking and picks pivots from the diagonal of M as
// given, not from the Schur complement: for a unit-diagonal M that is no pivoting at all.)
struct PivotedLdlt {
  ErrMat LD;            ///< strict lower part of columns < rank: L; diagonal: D (rest: scratch)
  int perm[kErr] = {};  ///< row i of the factored matrix is row perm[i] of M
  int rank = 0;
};

// Column k of L and D from the gathered column c = M(perm, perm[k]): the rows from kFrom
// (k rounded down to even, so the fixed-size tail stays vectorised and packet-aligned); the
// row below k that this includes lands in the scratch part.
template <int kFrom>
void ldlt_column(ErrMat& L, ErrVec& diag, int k, ErrVec& c, double limit, bool& ok) {
  constexpr int n = kErr - kFrom;
  auto c_t = c.tail<n>();
  for (int j = 0; j < k; ++j) c_t -= (L(j, j) * L(k, j)) * L.col(j).tail<n>();
  const double pivot = c(k);
  ok = pivot > limit;  // also false for NaN
  if (!ok) return;
  const double inv_pivot = 1.0 / pivot;
  diag.tail<n>() -= inv_pivot * c_t.cwiseAbs2();  // rows <= k: -inf stays -inf
  L.col(k).tail<n>() = inv_pivot * c_t;
  L(k, k) = pivot;
}

using LdltColumnFn = void (*)(ErrMat&, ErrVec&, int, ErrVec&, double, bool&);
// Indexed by k / 2.
constexpr LdltColumnFn kLdltColumn[kErr / 2] = {
    &ldlt_column<0>,  &ldlt_column<2>,  &ldlt_column<4>,  &ldlt_column<6>,
    &ldlt_column<8>,  &ldlt_column<10>, &ldlt_column<12>, &ldlt_column<14>,
    &ldlt_column<16>, &ldlt_column<18>, &ldlt_column<20>, &ldlt_column<22>};
static_assert(kErr == 24, "one kernel per even row offset");

void factor_pivoted_ldlt(const ErrMat& M, double rel_threshold, PivotedLdlt& f) {
  ErrMat& L = f.LD;
  ErrVec diag = M.diagonal();  // Schur-complement diagonal, in pivoted order
  for (int i = 0; i < kErr; ++i) f.perm[i] = i;
  double limit = 0.0;
  f.rank = kErr;
  for (int k = 0; k < kErr; ++k) {
    // Largest remaining diagonal (eliminated rows hold -inf): a vectorised max over the
    // fixed-size vector, then its first index. A compare-and-select loop over the rows would
    // be one long dependency chain.
    const double best = diag.maxCoeff();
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
    diag(k) = -std::numeric_limits<double>::infinity();  // eliminated; stays -inf below
    ErrVec c;
    const double* m_col = M.data() + f.perm[k] * kErr;
    for (int i = 0; i < kErr; ++i) c(i) = m_col[f.perm[i]];
    bool ok = false;
    kLdltColumn[k / 2](L, diag, k, c, limit, ok);
    if (!ok) {
      f.rank = k;
      return;
    }
  }
}

}  // namespace

RtsSmoother::ErrMat RtsSmoother::to_tangent(const Vec25d& x, const Mat25d& P) {
  // T = blockdiag(tangent_map(q), I21): only the attitude rows and columns are transformed.
  constexpr int kRest = kErr - tangent::kAtt.size;
  static_assert(kRest == kSize - kQuat.size, "the blocks after the attitude are the state's");
  const model::Mat34<double> T_att = model::tangent_map<double>(x.segment<4>(kQuat.offset));
  ErrMat Pe;
  Pe.bottomRightCorner<kRest, kRest>() = P.bottomRightCorner<kRest, kRest>();
  const Eigen::Matrix<double, 3, kRest> top = T_att * P.block<4, kRest>(kQuat.offset, kQuat.end());
  Pe.topRightCorner<3, kRest>() = top;
  Pe.bottomLeftCorner<kRest, 3>() = top.transpose();
  const Mat3d att = T_att * P.topLeftCorner<4, 4>() * T_att.transpose();
  Pe.topLeftCorner<3, 3>() = 0.5 * (att + att.transpose());
  return Pe;
}

Eigen::Matrix<float, kSize, 1> RtsSmoother::full_variance(const Vec25d& x, const ErrMat& Ps) {
  // B = blockdiag(tangent_lift(q), I21): diag(B Ps B^T) is diag(Ps) outside the quaternion.
  const Mat43d B_att = model::tangent_lift<double>(x.segment<4>(kQuat.offset));
  const Mat43d B_P = B_att * Ps.topLeftCorner<3, 3>();
  Eigen::Matrix<float, kSize, 1> var;
  for (int i = 0; i < kQuat.size; ++i)
    var(kQuat.offset + i) = static_cast<float>(B_P.row(i).dot(B_att.row(i)));
  for (int i = tangent::kAtt.end(); i < kErr; ++i)
    var(i - tangent::kAtt.end() + kQuat.end()) = static_cast<float>(Ps(i, i));
  return var;
}

void RtsSmoother::predict_tangent(const Vec25d& x_filt, double dt_s, const ProcessNoise& noise,
                                  const ErrMat& P_e, TangentPrediction& out, bool velocity_reset,
                                  double accel_inflation_var) {
  using TL = tangent::Layout;
  // The model's blocks (docs/filter.md#where-the-model-lives); the smoother linearises with the
  // corrected model whatever the forward filter's variant.
  const model::StateTransition<double> F =
      model::state_transition<double>(x_filt, dt_s, ModelVariant::kCorrected, noise);
  out.x_pred = x_filt;
  model::transition_in_place<double>(F, out.x_pred);
  // F_e = T(x_pred) F B(x_filt) and the noise input map T(x_pred) G.
  const model::TangentTransition<double> Fe =
      model::tangent_transition<double>(F, x_filt.segment<4>(kQuat.offset));

  // Column pass PFt = P_e F_e^T, then row pass P_pred = F_e PFt; the passes round differently:
  // the row-pass values for both halves.
  ErrMat& PFt = out.PFt;
  PFt = P_e;
  model::apply_transpose_from_right<TL>(Fe, PFt);
  ErrMat& Pp = out.P_pred;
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
    out.x_pred.segment<3>(kVel.offset).setZero();
    for (int c = 0; c < 3; ++c) {
      const int i = tangent::kVel.offset + c;
      const double var = Pp(i, i);
      PFt.col(i).setZero();
      Pp.row(i).setZero();
      Pp.col(i).setZero();
      Pp(i, i) = var;  // any positive value: nothing couples to it
    }
  }
}

int RtsSmoother::step(const HistoryEntry& k, const HistoryEntry& k1, Vec25d& xs, ErrMat& Ps) {
  // The prediction into k+1, recomputed in double from the stored filtered state.
  Vec25d x_filt;
  for (int i = 0; i < kSize; ++i) x_filt(i) = static_cast<double>(k.x[i]);
  Mat25d P_filt;
  unpack_upper(k.P_packed, P_filt);
  const ErrMat P_e = to_tangent(x_filt, P_filt);
  TangentPrediction pr;
  predict_tangent(x_filt, static_cast<double>(k1.dt_s), params_.process, P_e, pr,
                  (k1.status & kStatusVelocityReset) != 0,
                  static_cast<double>(k1.accel_inflation_var));
  const ErrMat& P_pred = pr.P_pred;

  // Gain C = P_e F_e^T P_pred^-1 = PFt P_pred^-1. In the tangent space P_pred is
  // positive definite but badly scaled (variances from 1e-14 to 1) and, under hard
  // zero-velocity updates, nearly singular: scale it to unit diagonal and factor it with a
  // pivoted LDLT that stops at a relative threshold; directions past the rank carry no
  // information and get no gain.
  ErrVec d_inv;
  for (int i = 0; i < kErr; ++i)
    d_inv(i) = P_pred(i, i) > 0.0 ? 1.0 / std::sqrt(P_pred(i, i)) : 1.0;
  PivotedLdlt f;
  factor_pivoted_ldlt(d_inv.asDiagonal() * P_pred * d_inv.asDiagonal(), kPivotThreshold, f);
  const int r = f.rank;

  // With the pivot permutation Pi (L D L^T = Pi M Pi^T) and Y = C diag(d) Pi^T, the gain
  // solves Y L D L^T = R = PFt diag(d_inv) Pi^T over the first r columns: two substitutions
  // from the right, column by column (contiguous, each accumulated in a local, stored once).
  // Columns past the rank stay zero in C: no gain.
  ErrMat Y;
  for (int i = 0; i < r; ++i) Y.col(i) = d_inv(f.perm[i]) * pr.PFt.col(f.perm[i]);
  for (int i = 1; i < r; ++i) {  // Z L^T = R
    ErrVec acc = Y.col(i);
    for (int j = 0; j < i; ++j) acc -= f.LD(i, j) * Y.col(j);
    Y.col(i) = acc;
  }
  for (int i = 0; i < r; ++i) Y.col(i) /= f.LD(i, i);  // D
  for (int i = r - 2; i >= 0; --i) {                   // Y L = Z D^-1
    ErrVec acc = Y.col(i);
    for (int j = i + 1; j < r; ++j) acc -= f.LD(j, i) * Y.col(j);
    Y.col(i) = acc;
  }
  ErrMat C = ErrMat::Zero();
  for (int i = 0; i < r; ++i) C.col(f.perm[i]) = d_inv(f.perm[i]) * Y.col(i);

  // Difference of the smoothed k+1 from the prediction, in the tangent space.
  Vec4<double> q_s = xs.segment<4>(kQuat.offset);
  const Vec4<double> q_p = pr.x_pred.segment<4>(kQuat.offset);
  if (q_s.dot(q_p) < 0.0) q_s = -q_s;  // same hemisphere: q and -q are one attitude
  ErrVec delta;
  delta.head<3>() = 2.0 * quat_xi<double>(q_p).transpose() * (q_s - q_p);
  delta.tail<kErr - 3>() = xs.tail<kSize - 4>() - pr.x_pred.tail<kSize - 4>();
  const ErrVec correction = C * delta;

  // Apply: attitude multiplicatively (renormalised), the rest additively.
  const Vec4<double> q = quat_multiply<double>(x_filt.segment<4>(kQuat.offset),
                                               quat_from_rotvec<double>(correction.head<3>()));
  xs.segment<4>(kQuat.offset) = q.normalized();
  xs.tail<kSize - 4>() = x_filt.tail<kSize - 4>() + correction.tail<kErr - 3>();
  // P_s = P_e + C (P_s,next - P_pred) C^T: the second product is symmetric, so only its
  // lower triangle is computed, then mirrored.
  const ErrMat CD = C * (Ps - P_pred);
  Ps = P_e;
  Ps.triangularView<Eigen::Lower>() += CD * C.transpose();
  for (int j = 1; j < kErr; ++j)
    for (int i = 0; i < j; ++i) Ps(i, j) = Ps(j, i);
  return kErr - r;
}

}  // namespace jt
