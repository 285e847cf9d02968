// The process and measurement model of the seed, with the corrections of
// docs/filter.md#corrections-to-the-seed. Templated on the scalar so the float filter, the double
// reference and the finite-difference tests share one definition of the equations.
// Jacobians are named J_<output>_<wrt>.
#pragma once

#include <cmath>

#include "jumptrack/core/params.hpp"
#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/state.hpp"

namespace jt::model {

template <typename T>
using StateVec = Eigen::Matrix<T, state::kSize, 1>;
template <typename T>
using StateMat = Eigen::Matrix<T, state::kSize, state::kSize>;
template <typename T>
using Mat34 = Eigen::Matrix<T, 3, 4>;

template <typename T>
Vec4<T> quat_of(const StateVec<T>& x) {
  return x.template segment<4>(state::kQuat.offset);
}
template <typename T>
Vec3<T> block3(const StateVec<T>& x, state::Block b) {
  return x.template segment<3>(b.offset);
}

/// (theta cos theta - sin theta) / theta^3, with its series where the quotient cancels.
template <typename T>
T dsinc_kernel(T theta) {
  const T t2 = theta * theta;
  if (std::abs(theta) < T(0.5)) {
    return T(-1) / T(3) +
           t2 * (T(1) / T(30) - t2 * (T(1) / T(840) - t2 * (T(1) / T(45360) - t2 / T(3991680))));
  }
  return (theta * std::cos(theta) - std::sin(theta)) / (t2 * theta);
}

/// f1 and its Jacobians: exact integration of a constant sensor-frame rate over dt,
///   q+ = cos(|w|dt/2) q + sin(|w|dt/2)/|w| Xi(q) w.
/// Written with sinc so that |w| -> 0 needs no division (docs/filter.md#correction-2).
template <typename T>
struct QuatPropagation {
  Vec4<T> q_next;
  Mat4<T> J_q_q;   ///< F11 = dq+/dq
  Mat43<T> J_q_w;  ///< F12 = dq+/dw, including the derivative of the cos/sin factors (item 1)
};

template <typename T>
QuatPropagation<T> propagate_quat(const Vec4<T>& q, const Vec3<T>& w, T dt_s,
                                  ModelVariant variant = ModelVariant::kCorrected) {
  const T half_dt = T(0.5) * dt_s;
  const T theta = w.norm() * half_dt;
  const T c = std::cos(theta);
  const T k = half_dt * sinc(theta);  // sin(theta) / |w|
  const Mat43<T> xi = quat_xi(q);
  const Vec4<T> xi_w = xi * w;
  QuatPropagation<T> out;
  out.q_next = c * q + k * xi_w;
  out.J_q_q = c * Mat4<T>::Identity() + k * omega_matrix(w);
  if (variant == ModelVariant::kOriginalDerivation) {
    // docs/filter.md#correction-1, as printed: F12 = sin(|w|dt/2)/|w| Xi(q), the cos/sin factors
    // taken as constants (kept with sinc, so w = 0 stays finite: item 2 is not part of the
    // comparison).
    out.J_q_w = k * xi;
    return out;
  }
  // dc/dw = -(dt/2)^2 sinc(theta) w ;  dk/dw = (dt/2)^3 dsinc_kernel(theta) w
  const T dc = -half_dt * half_dt * sinc(theta);
  const T dk = half_dt * half_dt * half_dt * dsinc_kernel(theta);
  out.J_q_w = k * xi + (dc * q + dk * xi_w) * w.transpose();
  return out;
}

/// The accelerometer's view of the state: r = R_q(q) (a_g + [0, 0, +g]) in the sensor frame,
/// with R_q global -> sensor, quadratic in q (not normalised, so |q| and s_a trade: item 7).
template <typename T>
struct SpecificForce {
  Vec3<T> force_sensor;     ///< r
  Mat3<T> R_sensor_global;  ///< R_q(q) = dr/da_g
  Mat34<T> J_r_q;           ///< dr/dq (H11 / s_a)
  Vec3<T> J_h_scale;        ///< dh1_i/ds_a,i: the diagonal of H13 (= r, except as printed)
};

template <typename T>
SpecificForce<T> specific_force(const Vec4<T>& q, const Vec3<T>& accel_global_mps2, T gravity_mps2,
                                ModelVariant variant = ModelVariant::kCorrected) {
  // docs/filter.md#correction-6: gravity enters with +g on z, so an axis pointing up reads +g.
  Vec3<T> u = accel_global_mps2;
  u(2) += gravity_mps2;
  const T w = q(0);
  const Vec3<T> v = q.template tail<3>();
  SpecificForce<T> out;
  out.R_sensor_global = rotation_global_to_sensor(q);
  out.force_sensor = out.R_sensor_global * u;
  out.J_h_scale = out.force_sensor;
  if (variant == ModelVariant::kOriginalDerivation) {
    // docs/filter.md#correction-4, as printed: H11 and H13 use (alpha, beta, gamma) = (a_x + g, a_y
    // + g, a_z + g) with the seed's g_vec = [0, 0, -g]. Our h1 is the seed's with g -> -g (item 6),
    // so the printed vector is a_g - g (1, 1, 1): gravity on x and y, and the wrong sign on z.
    u = accel_global_mps2 - gravity_mps2 * Vec3<T>::Ones();
    out.J_h_scale = out.R_sensor_global * u;
  }
  // R_q(q) u = (w^2 - v.v) u + 2 (v.u) v - 2 w (v x u)
  out.J_r_q.col(0) = T(2) * (w * u - v.cross(u));
  out.J_r_q.template rightCols<3>() =
      T(2) * (v.dot(u) * Mat3<T>::Identity() + v * u.transpose() - u * v.transpose() + w * skew(u));
  return out;
}

// ---- the prediction: f, F by blocks, Q, written once (docs/filter.md#where-the-model-lives) ----
// Used by the float Ekf (full state), the smoother (tangent space, double), the double reference
// and the Jacobian tests (dense F and Q: the same functions applied to I and to 0).

/// a_g's factor over one step: 1 for the seed's random walk, exp(-dt / tau) for the
/// mean-reverting option (ProcessNoise::accel_time_constant_s > 0).
template <typename T>
T accel_decay(const ProcessNoise& n, T dt_s) {
  if (!(n.accel_time_constant_s > 0.0)) return T(1);
  return static_cast<T>(std::exp(-static_cast<double>(dt_s) / n.accel_time_constant_s));
}

/// What F = df/dx consists of, for a layout L with an attitude block of kAttDim entries (the
/// quaternion, state::Layout, or the attitude error, tangent::Layout). F is the identity except
///   attitude rows: J_att_att in the attitude columns, J_att_rate in the rate columns;
///   velocity rows: + dt in the a_g columns;
///   position rows: + dt in the velocity columns, + pos_accel in the a_g columns;
///   a_g rows: x decay (mean-reverting option).
/// G_att is the attitude block's input map of the rate noise (for Q), q_next is f1(x).
template <typename T, int kAttDim>
struct TransitionBlocks {
  Eigen::Matrix<T, kAttDim, kAttDim> J_att_att;
  Eigen::Matrix<T, kAttDim, 3> J_att_rate;
  Eigen::Matrix<T, kAttDim, 3> G_att;
  Vec4<T> q_next;
  T dt_s = T(0);
  T pos_accel = T(0);  ///< dt^2/2, or the seed's printed dt^2 for kOriginalDerivation
                       ///< (docs/filter.md#correction-3)
  T decay = T(1);      ///< accel_decay()
  T rate_norm = T(0);  ///< |w_s| at the state F was built at (the rate-dependent b_w walk)
};
template <typename T>
using StateTransition = TransitionBlocks<T, state::kQuat.size>;
template <typename T>
using TangentTransition = TransitionBlocks<T, tangent::kAtt.size>;

/// The blocks of F for the full state at x: F11, F12 corrected (docs/filter.md#correction-1,
/// #correction-2, #correction-3) or as printed; G_att = (dt/2) Xi(q).
template <typename T>
StateTransition<T> state_transition(const StateVec<T>& x, T dt_s, ModelVariant variant,
                                    const ProcessNoise& n) {
  const Vec4<T> q = quat_of(x);
  const QuatPropagation<T> qp = propagate_quat<T>(q, block3(x, state::kRate), dt_s, variant);
  StateTransition<T> F;
  F.J_att_att = qp.J_q_q;
  F.J_att_rate = qp.J_q_w;
  F.G_att = (T(0.5) * dt_s) * quat_xi(q);
  F.q_next = qp.q_next;
  F.dt_s = dt_s;
  const T half_dt2 = T(0.5) * dt_s * dt_s;
  F.pos_accel = variant == ModelVariant::kOriginalDerivation ? dt_s * dt_s : half_dt2;
  F.decay = accel_decay<T>(n, dt_s);
  F.rate_norm = block3(x, state::kRate).norm();
  return F;
}

/// The tangent map of the attitude, T(q) = 2 Xi(q)^T: quaternion differences at q to attitude
/// errors (rad). The full map is blockdiag(T(q), I).
template <typename T>
Mat34<T> tangent_map(const Vec4<T>& q) {
  return T(2) * quat_xi<T>(q).transpose();
}
/// Its right inverse B(q) = Xi(q) / 2: attitude errors to quaternion differences at q.
template <typename T>
Mat43<T> tangent_lift(const Vec4<T>& q) {
  return T(0.5) * quat_xi<T>(q);
}

/// F_e = T(q_next) F B(q) in the tangent space: attitude blocks Xi(q_next)^T F11 Xi(q) (the
/// 2 and 1/2 cancel) and 2 Xi(q_next)^T F12, noise input map 2 Xi(q_next)^T (dt/2) Xi(q); the
/// other blocks as in the full state. `q` is the quaternion F was built at.
template <typename T>
TangentTransition<T> tangent_transition(const StateTransition<T>& F, const Vec4<T>& q) {
  const Mat43<T> xi_k = quat_xi<T>(q), xi_p = quat_xi<T>(F.q_next);
  TangentTransition<T> Fe;
  Fe.J_att_att = xi_p.transpose() * F.J_att_att * xi_k;
  Fe.J_att_rate = T(2) * xi_p.transpose() * F.J_att_rate;
  Fe.G_att = T(2) * xi_p.transpose() * F.G_att;
  Fe.q_next = F.q_next;
  Fe.dt_s = F.dt_s;
  Fe.pos_accel = F.pos_accel;
  Fe.decay = F.decay;
  Fe.rate_norm = F.rate_norm;
  return Fe;
}

/// x = f(x): the seed's constant-rate, constant-acceleration, constant-bias transition; with
/// decay < 1, a_g decays by that factor (v and p integrate the a_g of the interval's start).
template <typename T>
void transition_in_place(const StateTransition<T>& F, StateVec<T>& x) {
  using namespace state;
  const Vec3<T> a = block3(x, kAccel), v = block3(x, kVel);
  const T half_dt2 = T(0.5) * F.dt_s * F.dt_s;
  x.template segment<4>(kQuat.offset) = F.q_next;
  x.template segment<3>(kAccel.offset) = F.decay * a;
  x.template segment<3>(kVel.offset) = v + F.dt_s * a;
  x.template segment<3>(kPos.offset) += F.dt_s * v + half_dt2 * a;
}

template <typename T>
StateVec<T> transition(const StateVec<T>& x, T dt_s, const ProcessNoise& n = ProcessNoise()) {
  StateVec<T> xn = x;
  transition_in_place<T>(state_transition<T>(x, dt_s, ModelVariant::kCorrected, n), xn);
  return xn;
}

/// M <- F M, touching only the rows F changes (position before velocity: both read the old
/// a_g rows, and v's old rows; a_g's own rows last).
template <typename L, typename T, int kAttDim, typename Mat>
void apply_from_left(const TransitionBlocks<T, kAttDim>& F, Mat& M) {
  static_assert(L::kAtt.size == kAttDim, "the blocks belong to this layout");
  const Eigen::Matrix<T, kAttDim, Mat::ColsAtCompileTime> rows_att =
      F.J_att_att * M.template middleRows<kAttDim>(L::kAtt.offset) +
      F.J_att_rate * M.template middleRows<3>(L::kRate.offset);
  M.template middleRows<3>(L::kPos.offset) +=
      F.dt_s * M.template middleRows<3>(L::kVel.offset) +
      F.pos_accel * M.template middleRows<3>(L::kAccel.offset);
  M.template middleRows<3>(L::kVel.offset) += F.dt_s * M.template middleRows<3>(L::kAccel.offset);
  M.template middleRows<kAttDim>(L::kAtt.offset) = rows_att;
  if (F.decay != T(1)) M.template middleRows<3>(L::kAccel.offset) *= F.decay;
}

/// M <- M F^T, touching only the columns F changes (the transpose of apply_from_left).
template <typename L, typename T, int kAttDim, typename Mat>
void apply_transpose_from_right(const TransitionBlocks<T, kAttDim>& F, Mat& M) {
  static_assert(L::kAtt.size == kAttDim, "the blocks belong to this layout");
  const Eigen::Matrix<T, Mat::RowsAtCompileTime, kAttDim> cols_att =
      M.template middleCols<kAttDim>(L::kAtt.offset) * F.J_att_att.transpose() +
      M.template middleCols<3>(L::kRate.offset) * F.J_att_rate.transpose();
  M.template middleCols<3>(L::kPos.offset) +=
      F.dt_s * M.template middleCols<3>(L::kVel.offset) +
      F.pos_accel * M.template middleCols<3>(L::kAccel.offset);
  M.template middleCols<3>(L::kVel.offset) += F.dt_s * M.template middleCols<3>(L::kAccel.offset);
  M.template middleCols<kAttDim>(L::kAtt.offset) = cols_att;
  if (F.decay != T(1)) M.template middleCols<3>(L::kAccel.offset) *= F.decay;
}

/// F P F^T as a row pass and a column pass rounds the two halves of P differently: copy the
/// values of one pass onto the other half, for the rows and columns F changed.
enum class KeepPass { kColumns, kRows };
template <typename L, typename T, int kAttDim, typename Mat>
void mirror_changed(const TransitionBlocks<T, kAttDim>& F, KeepPass keep, Mat& P) {
  auto mirror = [&P, keep](state::Block b) {
    for (int i = b.offset; i < b.end(); ++i) {
      if (keep == KeepPass::kColumns)
        P.row(i) = P.col(i).transpose();
      else
        P.col(i) = P.row(i).transpose();
    }
  };
  mirror(L::kAtt);
  mirror(L::kVel);
  mirror(L::kPos);
  if (F.decay != T(1)) mirror(L::kAccel);
}

/// Per-step variances of the process noise (density^2 * dt).
template <typename T>
struct StepNoise {
  T rate, accel, bias_accel, bias_rate, scale_accel;
  bool cross_term;
  T vel;  ///< velocity noise density^2 (not times dt: its v, p blocks need dt, dt^2/2, dt^3/3)
};

template <typename T>
StepNoise<T> step_noise(const ProcessNoise& n, T dt_s) {
  auto var = [dt_s](double density) { return T(density * density) * dt_s; };
  return {var(n.rate_walk_radps_per_sqrts),
          var(n.accel_walk_mps2_per_sqrts),
          var(n.bias_accel_walk_mps2_per_sqrts),
          var(n.bias_rate_walk_radps_per_sqrts),
          var(n.scale_accel_walk_per_sqrts),
          n.quat_rate_cross_term,
          T(n.vel_walk_mps_per_sqrts * n.vel_walk_mps_per_sqrts)};
}

/// The [v, p] block of Q from a white noise of spectral density q_vel on v (the exact
/// discretisation: v gains q dt, p gains q dt^3/3, their covariance q dt^2/2).
template <typename T>
struct VelocityNoise {
  T vv, vp, pp;
};
template <typename T>
VelocityNoise<T> velocity_noise(T q_vel, T dt_s) {
  return {q_vel * dt_s, q_vel * dt_s * dt_s / T(2), q_vel * dt_s * dt_s * dt_s / T(3)};
}

/// P += Q of the seed, by blocks: [att, w] driven by one rate noise through [G_att; I3] (the
/// off-diagonal block is the cross term of docs/filter.md#correction-8), [a, v, p] through
/// [I; dt I; dt^2/2 I], biases and scale as random walks; with vel_walk, a noise on v.
/// Each symmetric pair gets the same value, so a symmetric P stays exactly symmetric.
template <typename L, typename T, int kAttDim, typename Mat>
void add_process_noise(const TransitionBlocks<T, kAttDim>& F, const ProcessNoise& n, Mat& P) {
  static_assert(L::kAtt.size == kAttDim, "the blocks belong to this layout");
  const T dt_s = F.dt_s;
  const StepNoise<T> s = step_noise<T>(n, dt_s);
  // Over the step (noise_over_step) a white noise's integral has covariance dt^2/2 with the
  // state it drives and its double integral dt^3/3 (of dt, dt^2 for an impulse at the start).
  const bool over = n.noise_over_step;
  const T c_att = over ? T(1) / T(3) : T(1), c_cross = over ? T(0.5) : T(1);
  const Eigen::Matrix<T, kAttDim, kAttDim> Q_att = (c_att * s.rate) * F.G_att * F.G_att.transpose();
  P.template block<kAttDim, kAttDim>(L::kAtt.offset, L::kAtt.offset) +=
      T(0.5) * (Q_att + Q_att.transpose());
  if (s.cross_term) {
    P.template block<kAttDim, 3>(L::kAtt.offset, L::kRate.offset) += (c_cross * s.rate) * F.G_att;
    P.template block<3, kAttDim>(L::kRate.offset, L::kAtt.offset) +=
        (c_cross * s.rate) * F.G_att.transpose();
  }
  // b_w's walk, plus the part that follows the rate
  // (ProcessNoise::bias_rate_walk_per_rate_per_sqrts)
  const T rate_walk = static_cast<T>(n.bias_rate_walk_per_rate_per_sqrts) * F.rate_norm;
  const T bias_rate_var = s.bias_rate + rate_walk * rate_walk * dt_s;
  const T gains[3] = {T(1), dt_s, T(0.5) * dt_s * dt_s};
  // Continuous white jerk over the step: E[a v] = q dt^2/2, E[v v] = q dt^3/3, E[a p] = q dt^3/6,
  // E[v p] = q dt^4/8, E[p p] = q dt^5/20, i.e. the impulse's g_i g_j times these factors.
  const T over_factor[3][3] = {
      {T(1), T(0.5), T(1) / T(3)}, {T(0.5), T(1) / T(3), T(0.25)}, {T(1) / T(3), T(0.25), T(0.2)}};
  const int offs[3] = {L::kAccel.offset, L::kVel.offset, L::kPos.offset};
  for (int i = 0; i < 3; ++i) {
    for (int j = i; j < 3; ++j) {
      const T qij = s.accel * gains[i] * gains[j] * (over ? over_factor[i][j] : T(1));
      for (int k = 0; k < 3; ++k) {
        P(offs[i] + k, offs[j] + k) += qij;
        if (j != i) P(offs[j] + k, offs[i] + k) += qij;
      }
    }
  }
  if (s.vel >
      T(0)) {  // velocity noise option: off by default, so the default arithmetic is unchanged
    const VelocityNoise<T> qv = velocity_noise<T>(s.vel, dt_s);
    for (int k = 0; k < 3; ++k) {
      P(L::kVel.offset + k, L::kVel.offset + k) += qv.vv;
      P(L::kVel.offset + k, L::kPos.offset + k) += qv.vp;
      P(L::kPos.offset + k, L::kVel.offset + k) += qv.vp;
      P(L::kPos.offset + k, L::kPos.offset + k) += qv.pp;
    }
  }
  for (int k = 0; k < 3; ++k) {
    P(L::kRate.offset + k, L::kRate.offset + k) += s.rate;
    P(L::kBiasAccel.offset + k, L::kBiasAccel.offset + k) += s.bias_accel;
    P(L::kBiasRate.offset + k, L::kBiasRate.offset + k) += bias_rate_var;
    P(L::kScaleAccel.offset + k, L::kScaleAccel.offset + k) += s.scale_accel;
  }
}

/// Dense F = df/dx of the full state (for the double reference and the tests): F applied to I.
template <typename T>
StateMat<T> J_f_x(const StateVec<T>& x, T dt_s, ModelVariant variant = ModelVariant::kCorrected,
                  const ProcessNoise& n = ProcessNoise()) {
  StateMat<T> F = StateMat<T>::Identity();
  apply_from_left<state::Layout>(state_transition<T>(x, dt_s, variant, n), F);
  return F;
}

/// Dense Q of the full state: add_process_noise applied to 0.
template <typename T>
StateMat<T> process_noise(const StateVec<T>& x, T dt_s, const ProcessNoise& n) {
  StateMat<T> Q = StateMat<T>::Zero();
  add_process_noise<state::Layout>(state_transition<T>(x, dt_s, ModelVariant::kCorrected, n), n, Q);
  return Q;
}

/// x0 and P0 = diag(sigma^2) from the initial state, each block at its place in the layout.
/// The sigma is cast to T before it is squared (the float filter's P0 is float(sigma)^2).
template <typename T>
void initial_state(const InitialState& init, StateVec<T>& x0, StateMat<T>& P0) {
  P0.setZero();
  init.for_each_block([&x0, &P0](state::Block b, const double* value, const double* sigma) {
    for (int i = 0; i < b.size; ++i) {
      x0(b.offset + i) = static_cast<T>(value[i]);
      const T s = static_cast<T>(sigma[i]);
      P0(b.offset + i, b.offset + i) = s * s;
    }
  });
}

/// h1 = s_a o (R_q(q) (a_g + [0, 0, g])) + b_a   (docs/filter.md#correction-4, #correction-6).
template <typename T>
Vec3<T> h_accel(const StateVec<T>& x, T gravity_mps2) {
  using namespace state;
  const SpecificForce<T> sf = specific_force<T>(quat_of(x), block3(x, kAccel), gravity_mps2);
  return block3(x, kScaleAccel).cwiseProduct(sf.force_sensor) + block3(x, kBiasAccel);
}

/// H1 = dh1/dx: [s o dr/dq | s o R_q | 0 | I3 (b_a) | 0 | diag(r) (s_a)] (or as printed).
template <typename T>
Eigen::Matrix<T, 3, state::kSize> J_haccel_x(const StateVec<T>& x, T gravity_mps2,
                                             ModelVariant variant = ModelVariant::kCorrected) {
  using namespace state;
  const SpecificForce<T> sf =
      specific_force<T>(quat_of(x), block3(x, kAccel), gravity_mps2, variant);
  const Vec3<T> s = block3(x, kScaleAccel);
  Eigen::Matrix<T, 3, kSize> H = Eigen::Matrix<T, 3, kSize>::Zero();
  H.template block<3, 4>(0, kQuat.offset) = s.asDiagonal() * sf.J_r_q;
  H.template block<3, 3>(0, kAccel.offset) = s.asDiagonal() * sf.R_sensor_global;
  H.template block<3, 3>(0, kBiasAccel.offset) = Mat3<T>::Identity();
  H.template block<3, 3>(0, kScaleAccel.offset) = sf.J_h_scale.asDiagonal();
  return H;
}

/// h2 = w_s + b_w.
template <typename T>
Vec3<T> h_rate(const StateVec<T>& x) {
  return block3(x, state::kRate) + block3(x, state::kBiasRate);
}

template <typename T>
Eigen::Matrix<T, 3, state::kSize> J_hrate_x() {
  using namespace state;
  Eigen::Matrix<T, 3, kSize> H = Eigen::Matrix<T, 3, kSize>::Zero();
  H.template block<3, 3>(0, kRate.offset) = Mat3<T>::Identity();
  H.template block<3, 3>(0, kBiasRate.offset) = Mat3<T>::Identity();
  return H;
}

/// h3 = [v_g; w_s], the zero-velocity pseudo-measurement.
template <typename T>
Eigen::Matrix<T, 6, 1> h_zero_velocity(const StateVec<T>& x) {
  Eigen::Matrix<T, 6, 1> h;
  h << block3(x, state::kVel), block3(x, state::kRate);
  return h;
}

template <typename T>
Eigen::Matrix<T, 6, state::kSize> J_hzv_x() {
  using namespace state;
  Eigen::Matrix<T, 6, kSize> H = Eigen::Matrix<T, 6, kSize>::Zero();
  H.template block<3, 3>(0, kVel.offset) = Mat3<T>::Identity();
  H.template block<3, 3>(3, kRate.offset) = Mat3<T>::Identity();
  return H;
}

/// Tilt from a mean accelerometer reading at rest (an up axis reads +g), heading zero.
/// Solves R_q(q) [0, 0, 1] = f / |f| for q with yaw = 0.
template <typename T>
Vec4<T> quat_from_gravity(const Vec3<T>& force_sensor) {
  const T roll = std::atan2(force_sensor(1), force_sensor(2));
  const T pitch = std::atan2(-force_sensor(0), std::hypot(force_sensor(1), force_sensor(2)));
  return quat_from_euler_zyx<T>(T(0), pitch, roll);
}

}  // namespace jt::model
