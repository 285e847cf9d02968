#include "jumptrack/core/smoother.hpp"

#include <Eigen/Cholesky>
#include <cmath>

#include "jumptrack/core/model.hpp"

namespace jt {

using namespace state;
using Vec25d = Eigen::Matrix<double, kSize, 1>;
using Mat25d = Eigen::Matrix<double, kSize, kSize>;

void pack_upper(const Ekf::StateMat& P, float* packed) {
  int n = 0;
  for (int i = 0; i < kSize; ++i)
    for (int j = i; j < kSize; ++j) packed[n++] = P(i, j);
}

void unpack_upper(const float* packed, Ekf::StateMat& P) {
  int n = 0;
  for (int i = 0; i < kSize; ++i)
    for (int j = i; j < kSize; ++j) {
      P(i, j) = packed[n];
      P(j, i) = packed[n++];
    }
}

HistoryRing::HistoryRing(std::size_t capacity)
    : buf_(std::make_unique<HistoryEntry[]>(capacity > 0 ? capacity : 1)),
      capacity_(capacity > 0 ? capacity : 1) {}

void HistoryRing::push(std::int64_t time_ns, float dt_s, const Ekf::StateVec& x, const Ekf::StateMat& P) {
  HistoryEntry& e = buf_[static_cast<std::size_t>(total_ % capacity_)];
  e.time_ns = time_ns;
  e.dt_s = dt_s;
  for (int i = 0; i < kSize; ++i) e.x[i] = x(i);
  pack_upper(P, e.P_packed);
  ++total_;
  if (size_ < capacity_) ++size_;
}

RtsSmoother::RtsSmoother(const FilterParams& params) : params_(params) {}

namespace {
// T(q) = blockdiag(2 Xi(q)^T, I21): state difference -> tangent difference (24 x 25).
// B(q) = blockdiag(Xi(q) / 2, I21): tangent -> state (25 x 24). T B = I for unit q.
using TMat = Eigen::Matrix<double, RtsSmoother::kErr, kSize>;
using BMat = Eigen::Matrix<double, kSize, RtsSmoother::kErr>;
TMat tangent_map(const Vec25d& x) {
  TMat T = TMat::Zero();
  T.block<3, 4>(0, 0) = 2.0 * quat_xi<double>(x.segment<4>(kQuat.offset)).transpose();
  T.block<kSize - 4, kSize - 4>(3, 4).setIdentity();
  return T;
}
BMat state_map(const Vec25d& x) {
  BMat B = BMat::Zero();
  B.block<4, 3>(0, 0) = 0.5 * quat_xi<double>(x.segment<4>(kQuat.offset));
  B.block<kSize - 4, kSize - 4>(4, 3).setIdentity();
  return B;
}
}  // namespace

RtsSmoother::ErrMat RtsSmoother::to_tangent(const Vec25d& x, const Mat25d& P) {
  const TMat T = tangent_map(x);
  return T * P * T.transpose();
}

Eigen::Matrix<float, kSize, 1> RtsSmoother::full_variance(const Vec25d& x, const ErrMat& Ps) {
  const BMat B = state_map(x);
  return (B * Ps * B.transpose()).diagonal().cast<float>();
}

int RtsSmoother::step(const HistoryEntry& k, const HistoryEntry& k1, Vec25d& xs, ErrMat& Ps) {
  Ekf::StateVec xf;
  Ekf::StateMat Pf;
  for (int i = 0; i < kSize; ++i) xf(i) = k.x[i];
  unpack_upper(k.P_packed, Pf);
  // The prediction into k+1, recomputed in double from the stored filtered state.
  const Vec25d x_filt = xf.cast<double>();
  const Mat25d P_filt = Pf.cast<double>();
  const double dt = static_cast<double>(k1.dt_s);
  const Mat25d F = model::J_f_x<double>(x_filt, dt);
  const Vec25d x_pred = model::transition<double>(x_filt, dt);
  const Mat25d Q = model::process_noise<double>(x_filt, dt, params_.process);

  // Tangent-space forms: P_e = T P T^T, F_e = T(x_pred) F B(x_filt), P_pred,e.
  const TMat T_k = tangent_map(x_filt), T_p = tangent_map(x_pred);
  const ErrMat P_e = T_k * P_filt * T_k.transpose();
  const ErrMat F_e = T_p * F * state_map(x_filt);
  const ErrMat P_pred = F_e * P_e * F_e.transpose() + T_p * Q * T_p.transpose();

  // Gain C = P_e F_e^T P_pred^-1. In the tangent space P_pred is positive definite but badly
  // scaled (variances from 1e-14 to 1) and, under hard zero-velocity updates, nearly singular:
  // scale it to unit diagonal and factor it with a pivoted LDLT; a pivot below a relative
  // threshold (a direction carrying no information) gets no gain.
  ErrVec d;
  for (int i = 0; i < kErr; ++i) d(i) = P_pred(i, i) > 0.0 ? std::sqrt(P_pred(i, i)) : 1.0;
  const ErrVec d_inv = d.cwiseInverse();
  const ErrMat M = d_inv.asDiagonal() * P_pred * d_inv.asDiagonal();
  const Eigen::LDLT<ErrMat> ldlt(M);
  ErrMat X = ldlt.transpositionsP() * (d_inv.asDiagonal() * F_e * P_e);  // (P_e F_e^T)^T, scaled
  ldlt.matrixL().solveInPlace(X);
  const ErrVec D = ldlt.vectorD();
  const double limit = kPivotThreshold * D.cwiseAbs().maxCoeff();
  int singular = 0;
  for (int i = 0; i < kErr; ++i) {
    if (D(i) > limit) {
      X.row(i) /= D(i);
    } else {
      X.row(i).setZero();
      ++singular;
    }
  }
  ldlt.matrixU().solveInPlace(X);
  X = ldlt.transpositionsP().transpose() * X;
  const ErrMat C = (d_inv.asDiagonal() * X).transpose();

  // Difference of the smoothed k+1 from the prediction, in the tangent space.
  Vec4<double> q_s = xs.segment<4>(kQuat.offset);
  const Vec4<double> q_p = x_pred.segment<4>(kQuat.offset);
  if (q_s.dot(q_p) < 0.0) q_s = -q_s;  // same hemisphere: q and -q are one attitude
  ErrVec delta;
  delta.head<3>() = 2.0 * quat_xi<double>(q_p).transpose() * (q_s - q_p);
  delta.tail<kErr - 3>() = xs.tail<kSize - 4>() - x_pred.tail<kSize - 4>();
  const ErrVec correction = C * delta;

  // Apply: attitude multiplicatively (renormalised), the rest additively.
  const Vec4<double> q = quat_multiply<double>(x_filt.segment<4>(kQuat.offset),
                                               quat_from_rotvec<double>(correction.head<3>()));
  xs.segment<4>(kQuat.offset) = q.normalized();
  xs.tail<kSize - 4>() = x_filt.tail<kSize - 4>() + correction.tail<kErr - 3>();
  const ErrMat P_new = P_e + C * (Ps - P_pred) * C.transpose();
  Ps = 0.5 * (P_new + P_new.transpose());
  return singular;
}

}  // namespace jt
