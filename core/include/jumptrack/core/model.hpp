// The process and measurement model of the seed, with the corrections of
// ../shared/notes/seed-errata.md. Templated on the scalar so the float filter, the double
// reference and the finite-difference tests share one definition of the equations.
// Jacobians are named J_<output>_<wrt>.
#pragma once

#include <cmath>

#include "jumptrack/core/params.hpp"
#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/state.hpp"

namespace jt::model {

template <typename T> using StateVec = Eigen::Matrix<T, state::kSize, 1>;
template <typename T> using StateMat = Eigen::Matrix<T, state::kSize, state::kSize>;
template <typename T> using Mat34 = Eigen::Matrix<T, 3, 4>;

template <typename T> Vec4<T> quat_of(const StateVec<T>& x) {
  return x.template segment<4>(state::kQuat.offset);
}
template <typename T> Vec3<T> block3(const StateVec<T>& x, state::Block b) {
  return x.template segment<3>(b.offset);
}

/// (theta cos theta - sin theta) / theta^3, with its series where the quotient cancels.
template <typename T> T dsinc_kernel(T theta) {
  const T t2 = theta * theta;
  if (std::abs(theta) < T(0.5)) {
    return T(-1) / T(3) +
           t2 * (T(1) / T(30) - t2 * (T(1) / T(840) - t2 * (T(1) / T(45360) - t2 / T(3991680))));
  }
  return (theta * std::cos(theta) - std::sin(theta)) / (t2 * theta);
}

/// f1 and its Jacobians: exact integration of a constant sensor-frame rate over dt,
///   q+ = cos(|w|dt/2) q + sin(|w|dt/2)/|w| Xi(q) w.
/// Written with sinc so that |w| -> 0 needs no division (errata item 2).
template <typename T> struct QuatPropagation {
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
    // Errata item 1, as printed: F12 = sin(|w|dt/2)/|w| Xi(q), the cos/sin factors taken as
    // constants (kept with sinc, so w = 0 stays finite: item 2 is not part of the comparison).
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
template <typename T> struct SpecificForce {
  Vec3<T> force_sensor;     ///< r
  Mat3<T> R_sensor_global;  ///< R_q(q) = dr/da_g
  Mat34<T> J_r_q;           ///< dr/dq (H11 / s_a)
  Vec3<T> J_h_scale;        ///< dh1_i/ds_a,i: the diagonal of H13 (= r, except as printed)
};

template <typename T>
SpecificForce<T> specific_force(const Vec4<T>& q, const Vec3<T>& accel_global_mps2,
                                T gravity_mps2, ModelVariant variant = ModelVariant::kCorrected) {
  // Errata item 6: gravity enters with +g on z, so an axis pointing up reads +g.
  Vec3<T> u = accel_global_mps2;
  u(2) += gravity_mps2;
  const T w = q(0);
  const Vec3<T> v = q.template tail<3>();
  SpecificForce<T> out;
  out.R_sensor_global = rotation_global_to_sensor(q);
  out.force_sensor = out.R_sensor_global * u;
  out.J_h_scale = out.force_sensor;
  if (variant == ModelVariant::kOriginalDerivation) {
    // Errata item 4, as printed: H11 and H13 use (alpha, beta, gamma) = (a_x + g, a_y + g, a_z + g)
    // with the seed's g_vec = [0, 0, -g]. Our h1 is the seed's with g -> -g (item 6), so the
    // printed vector is a_g - g (1, 1, 1): gravity on x and y, and the wrong sign on z.
    u = accel_global_mps2 - gravity_mps2 * Vec3<T>::Ones();
    out.J_h_scale = out.R_sensor_global * u;
  }
  // R_q(q) u = (w^2 - v.v) u + 2 (v.u) v - 2 w (v x u)
  out.J_r_q.col(0) = T(2) * (w * u - v.cross(u));
  out.J_r_q.template rightCols<3>() =
      T(2) * (v.dot(u) * Mat3<T>::Identity() + v * u.transpose() - u * v.transpose() +
              w * skew(u));
  return out;
}

// ---- whole-state forms: used by the double reference and by the Jacobian tests ----

/// a_g's factor over one step: 1 for the seed's random walk, exp(-dt / tau) for the
/// mean-reverting option (ProcessNoise::accel_time_constant_s > 0).
template <typename T> T accel_decay(const ProcessNoise& n, T dt_s) {
  if (!(n.accel_time_constant_s > 0.0)) return T(1);
  return static_cast<T>(std::exp(-static_cast<double>(dt_s) / n.accel_time_constant_s));
}

/// f(x): the seed's constant-rate, constant-acceleration, constant-bias transition; with
/// `decay` < 1, a_g decays by that factor (v and p integrate the a_g of the interval's start).
template <typename T> StateVec<T> transition(const StateVec<T>& x, T dt_s, T decay = T(1)) {
  using namespace state;
  StateVec<T> xn = x;
  xn.template segment<4>(kQuat.offset) =
      propagate_quat<T>(quat_of(x), block3(x, kRate), dt_s).q_next;
  const Vec3<T> a = block3(x, kAccel), v = block3(x, kVel);
  xn.template segment<3>(kAccel.offset) = decay * a;
  xn.template segment<3>(kVel.offset) = v + dt_s * a;
  xn.template segment<3>(kPos.offset) = block3(x, kPos) + dt_s * v + T(0.5) * dt_s * dt_s * a;
  return xn;
}

/// F = df/dx (F11, F12 corrected, F21 with dt^2/2: errata items 1-3; or as printed).
template <typename T>
StateMat<T> J_f_x(const StateVec<T>& x, T dt_s, ModelVariant variant = ModelVariant::kCorrected,
                  T decay = T(1)) {
  using namespace state;
  StateMat<T> F = StateMat<T>::Identity();
  F.template block<3, 3>(kAccel.offset, kAccel.offset) = decay * Mat3<T>::Identity();
  const QuatPropagation<T> qp = propagate_quat<T>(quat_of(x), block3(x, kRate), dt_s, variant);
  F.template block<4, 4>(kQuat.offset, kQuat.offset) = qp.J_q_q;
  F.template block<4, 3>(kQuat.offset, kRate.offset) = qp.J_q_w;
  F.template block<3, 3>(kVel.offset, kAccel.offset) = dt_s * Mat3<T>::Identity();
  F.template block<3, 3>(kPos.offset, kVel.offset) = dt_s * Mat3<T>::Identity();
  // Errata item 3: the seed prints dt^2 here; f2 integrates with dt^2/2.
  const T pos_accel = variant == ModelVariant::kOriginalDerivation ? dt_s * dt_s : T(0.5) * dt_s * dt_s;
  F.template block<3, 3>(kPos.offset, kAccel.offset) = pos_accel * Mat3<T>::Identity();
  return F;
}

/// Per-step variances of the process noise (density^2 * dt).
template <typename T> struct StepNoise {
  T rate, accel, bias_accel, bias_rate, scale_accel;
  bool cross_term;
  T vel;  ///< velocity noise density^2 (not times dt: its v, p blocks need dt, dt^2/2, dt^3/3)
};

template <typename T> StepNoise<T> step_noise(const ProcessNoise& n, T dt_s) {
  auto var = [dt_s](double density) { return T(density * density) * dt_s; };
  return {var(n.rate_walk_radps_per_sqrts), var(n.accel_walk_mps2_per_sqrts),
          var(n.bias_accel_walk_mps2_per_sqrts), var(n.bias_rate_walk_radps_per_sqrts),
          var(n.scale_accel_walk_per_sqrts), n.quat_rate_cross_term,
          T(n.vel_walk_mps_per_sqrts * n.vel_walk_mps_per_sqrts)};
}

/// The [v, p] block of Q from a white noise of spectral density q_vel on v (the exact
/// discretisation: v gains q dt, p gains q dt^3/3, their covariance q dt^2/2).
template <typename T> struct VelocityNoise {
  T vv, vp, pp;
};
template <typename T> VelocityNoise<T> velocity_noise(T q_vel, T dt_s) {
  return {q_vel * dt_s, q_vel * dt_s * dt_s / T(2), q_vel * dt_s * dt_s * dt_s / T(3)};
}

/// Q of the seed: [q, w] driven by one rate noise through G = [(dt/2) Xi(q); I3] (the
/// off-diagonal block is the cross term of errata item 8), [a, v, p] through
/// G = [I; dt I; dt^2/2 I], biases and scale as random walks.
template <typename T> StateMat<T> process_noise(const StateVec<T>& x, T dt_s, const ProcessNoise& n) {
  using namespace state;
  const StepNoise<T> s = step_noise<T>(n, dt_s);
  StateMat<T> Q = StateMat<T>::Zero();
  const Mat43<T> G_q = T(0.5) * dt_s * quat_xi(quat_of(x));
  Q.template block<4, 4>(kQuat.offset, kQuat.offset) = s.rate * G_q * G_q.transpose();
  if (s.cross_term) {
    Q.template block<4, 3>(kQuat.offset, kRate.offset) = s.rate * G_q;
    Q.template block<3, 4>(kRate.offset, kQuat.offset) = s.rate * G_q.transpose();
  }
  Q.template block<3, 3>(kRate.offset, kRate.offset) = s.rate * Mat3<T>::Identity();
  const T g_v = dt_s, g_p = T(0.5) * dt_s * dt_s;
  const T gains[3] = {T(1), g_v, g_p};
  const int rows[3] = {kAccel.offset, kVel.offset, kPos.offset};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      Q.template block<3, 3>(rows[i], rows[j]) = s.accel * gains[i] * gains[j] * Mat3<T>::Identity();
  if (s.vel > T(0)) {
    const VelocityNoise<T> qv = velocity_noise<T>(s.vel, dt_s);
    for (int i = 0; i < 3; ++i) {
      Q(kVel.offset + i, kVel.offset + i) += qv.vv;
      Q(kVel.offset + i, kPos.offset + i) += qv.vp;
      Q(kPos.offset + i, kVel.offset + i) += qv.vp;
      Q(kPos.offset + i, kPos.offset + i) += qv.pp;
    }
  }
  for (int i = 0; i < 3; ++i) {
    Q(kBiasAccel.offset + i, kBiasAccel.offset + i) = s.bias_accel;
    Q(kBiasRate.offset + i, kBiasRate.offset + i) = s.bias_rate;
    Q(kScaleAccel.offset + i, kScaleAccel.offset + i) = s.scale_accel;
  }
  return Q;
}

/// h1 = s_a o (R_q(q) (a_g + [0, 0, g])) + b_a   (errata items 4 and 6).
template <typename T> Vec3<T> h_accel(const StateVec<T>& x, T gravity_mps2) {
  using namespace state;
  const SpecificForce<T> sf = specific_force<T>(quat_of(x), block3(x, kAccel), gravity_mps2);
  return block3(x, kScaleAccel).cwiseProduct(sf.force_sensor) + block3(x, kBiasAccel);
}

/// H1 = dh1/dx: [s o dr/dq | s o R_q | 0 | I3 (b_a) | 0 | diag(r) (s_a)] (or as printed).
template <typename T>
Eigen::Matrix<T, 3, state::kSize> J_haccel_x(const StateVec<T>& x, T gravity_mps2,
                                             ModelVariant variant = ModelVariant::kCorrected) {
  using namespace state;
  const SpecificForce<T> sf = specific_force<T>(quat_of(x), block3(x, kAccel), gravity_mps2, variant);
  const Vec3<T> s = block3(x, kScaleAccel);
  Eigen::Matrix<T, 3, kSize> H = Eigen::Matrix<T, 3, kSize>::Zero();
  H.template block<3, 4>(0, kQuat.offset) = s.asDiagonal() * sf.J_r_q;
  H.template block<3, 3>(0, kAccel.offset) = s.asDiagonal() * sf.R_sensor_global;
  H.template block<3, 3>(0, kBiasAccel.offset) = Mat3<T>::Identity();
  H.template block<3, 3>(0, kScaleAccel.offset) = sf.J_h_scale.asDiagonal();
  return H;
}

/// h2 = w_s + b_w.
template <typename T> Vec3<T> h_rate(const StateVec<T>& x) {
  return block3(x, state::kRate) + block3(x, state::kBiasRate);
}

template <typename T> Eigen::Matrix<T, 3, state::kSize> J_hrate_x() {
  using namespace state;
  Eigen::Matrix<T, 3, kSize> H = Eigen::Matrix<T, 3, kSize>::Zero();
  H.template block<3, 3>(0, kRate.offset) = Mat3<T>::Identity();
  H.template block<3, 3>(0, kBiasRate.offset) = Mat3<T>::Identity();
  return H;
}

/// h3 = [v_g; w_s], the zero-velocity pseudo-measurement.
template <typename T> Eigen::Matrix<T, 6, 1> h_zero_velocity(const StateVec<T>& x) {
  Eigen::Matrix<T, 6, 1> h;
  h << block3(x, state::kVel), block3(x, state::kRate);
  return h;
}

template <typename T> Eigen::Matrix<T, 6, state::kSize> J_hzv_x() {
  using namespace state;
  Eigen::Matrix<T, 6, kSize> H = Eigen::Matrix<T, 6, kSize>::Zero();
  H.template block<3, 3>(0, kVel.offset) = Mat3<T>::Identity();
  H.template block<3, 3>(3, kRate.offset) = Mat3<T>::Identity();
  return H;
}

/// Tilt from a mean accelerometer reading at rest (an up axis reads +g), heading zero.
/// Solves R_q(q) [0, 0, 1] = f / |f| for q with yaw = 0.
template <typename T> Vec4<T> quat_from_gravity(const Vec3<T>& force_sensor) {
  const T roll = std::atan2(force_sensor(1), force_sensor(2));
  const T pitch = std::atan2(-force_sensor(0), std::hypot(force_sensor(1), force_sensor(2)));
  return quat_from_euler_zyx<T>(T(0), pitch, roll);
}

}  // namespace jt::model
