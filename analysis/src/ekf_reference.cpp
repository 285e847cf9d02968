#include "jumptrack/analysis/ekf_reference.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/core/model.hpp"

namespace jt {

using namespace state;
using Eigen::MatrixXd;
using Eigen::VectorXd;

EkfReference::EkfReference(const FilterParams& params) : params_(params) { reset(); }

void EkfReference::reset() {
  model::StateVec<double> x0;
  model::StateMat<double> P0;
  model::initial_state<double>(params_.initial, x0, P0);
  x_ = x0;
  P_ = P0;
  counters_ = FilterCounters();
}

unsigned EkfReference::predict(double dt_s) {
  if (!(dt_s >= 0.0) || !std::isfinite(dt_s) || dt_s > params_.safeguards.max_dt_s) {
    ++counters_.rejected_inputs;
    return kStatusRejectedInput;
  }
  if (dt_s == 0.0) return kStatusOk;
  const model::StateVec<double> x = x_;
  const MatrixXd F = model::J_f_x<double>(x, dt_s, params_.variant, params_.process);
  const MatrixXd Q = model::process_noise<double>(x, dt_s, params_.process);
  x_ = model::transition<double>(x, dt_s, params_.process);
  P_ = F * P_ * F.transpose() + Q;
  return kStatusOk;
}

unsigned EkfReference::update(const VectorXd& innovation, const MatrixXd& H,
                              const VectorXd& r_var) {
  unsigned status = kStatusOk;
  const int m = static_cast<int>(innovation.size());
  VectorXd r = r_var;
  const MatrixXd HPHt = H * P_ * H.transpose();
  for (int i = 0; i < m; ++i) {
    // Conditioning rule shared with Ekf: bound (H P H^T)_ii / R_i by inflating R_i.
    if (HPHt(i, i) > params_.safeguards.max_conditioning_ratio * r(i)) {
      r(i) = HPHt(i, i) / params_.safeguards.max_conditioning_ratio;
      ++counters_.inflated_updates;
      status |= kStatusInflatedNoise;
    }
  }
  const MatrixXd R = r.asDiagonal();
  const MatrixXd S = HPHt + R;
  const MatrixXd K = S.ldlt().solve(H * P_).transpose();  // P H^T S^-1 (S, P symmetric)
  x_ += K * innovation;
  const MatrixXd I_KH = MatrixXd::Identity(kSize, kSize) - K * H;
  P_ = I_KH * P_ * I_KH.transpose() + K * R * K.transpose();

  const double floor = params_.safeguards.variance_floor;
  for (int i = kAccel.offset; i < kSize; ++i) {
    if (!(P_(i, i) >= floor)) {
      P_(i, i) = floor;
      ++counters_.floored_variances;
      status |= kStatusVarianceFloored;
    }
  }
  const Vec4<double> q = x_.segment<4>(kQuat.offset);
  const double norm = q.norm();
  const Vec4<double> qn = q / norm;
  MatrixXd J = MatrixXd::Identity(kSize, kSize);
  J.block<4, 4>(kQuat.offset, kQuat.offset) =
      (Mat4<double>::Identity() - qn * qn.transpose()) / norm;
  x_.segment<4>(kQuat.offset) = qn;
  P_ = J * P_ * J.transpose();
  return status;
}

namespace {
void append_row(VectorXd& y, MatrixXd& H, VectorXd& r, double yi, const Eigen::RowVectorXd& Hi,
                double ri) {
  const Eigen::Index m = y.size();
  y.conservativeResize(m + 1);
  H.conservativeResize(m + 1, kSize);
  r.conservativeResize(m + 1);
  y(m) = yi;
  H.row(m) = Hi;
  r(m) = ri;
}
}  // namespace

void EkfReference::append_imu_rows(const Vec3<double>& accel_sensor_mps2,
                                   const Vec3<double>& rate_sensor_radps, unsigned saturated_axes,
                                   VectorXd& y, MatrixXd& H, VectorXd& r, unsigned& status) {
  const model::StateVec<double> x = x_;
  const Vec3<double> h1 = model::h_accel<double>(x, params_.gravity_mps2);
  const Vec3<double> h2 = model::h_rate<double>(x);
  const Eigen::Matrix<double, 3, kSize> H1 =
      model::J_haccel_x<double>(x, params_.gravity_mps2, params_.variant);
  const Eigen::Matrix<double, 3, kSize> H2 = model::J_hrate_x<double>();
  const MeasurementNoise& n = params_.measurement;
  const double sigma1[3] = {n.accel_xy_mps2, n.accel_xy_mps2, n.accel_z_mps2};
  const double clip = params_.motion.accel_clip_mps2;
  for (int i = 0; i < 3; ++i) {
    // the float filter compares the float sample with the float limit
    const bool clipped = clip > 0.0 && std::abs(static_cast<float>(accel_sensor_mps2(i))) >=
                                           static_cast<float>(clip);
    if ((saturated_axes & (kFlagSaturatedAccelX << i)) || clipped) {
      ++counters_.skipped_saturated;
      status |= kStatusSkippedSaturated;
      continue;
    }
    append_row(y, H, r, accel_sensor_mps2(i) - h1(i), H1.row(i), sigma1[i] * sigma1[i]);
  }
  const double rate_clip = params_.motion.rate_clip_radps;
  for (int i = 0; i < 3; ++i) {
    const bool rate_clipped =
        (saturated_axes & (kFlagSaturatedRateX << i)) ||
        (rate_clip > 0.0 &&
         std::abs(static_cast<float>(rate_sensor_radps(i))) >= static_cast<float>(rate_clip));
    if (rate_clipped) {
      ++counters_.skipped_saturated;
      status |= kStatusSkippedSaturated;
    }
    const double sigma = rate_clipped ? params_.motion.rate_clip_sigma_radps : n.rate_radps;
    append_row(y, H, r, rate_sensor_radps(i) - h2(i), H2.row(i), sigma * sigma);
  }
}

void EkfReference::append_zero_velocity_rows(VectorXd& y, MatrixXd& H, VectorXd& r,
                                             RestKind rest) const {
  const MeasurementNoise& n = params_.measurement;
  const model::StateVec<double> x = x_;
  const Eigen::Matrix<double, 6, 1> h3 = model::h_zero_velocity<double>(x);
  const Eigen::Matrix<double, 6, kSize> H3 = model::J_hzv_x<double>();
  for (int i = 0; i < 6; ++i) {
    const bool body = rest == RestKind::kBody;
    if ((i < 3 && !n.fuse_zero_velocity) || (i >= 3 && (body || !n.fuse_zero_rate))) continue;
    const double s = i >= 3 ? n.zero_rate_radps
                     : body ? n.body_rest_velocity_mps
                            : n.zero_velocity_mps;
    // a rolling rest: the sensor moves at up to lever |w| (MeasurementNoise::zero_velocity_lever_m)
    const double rolling =
        i < 3 && !body ? n.zero_velocity_lever_m * x.segment<3>(kRate.offset).norm() : 0.0;
    append_row(y, H, r, -h3(i), H3.row(i), s * s + rolling * rolling);
  }
}

void EkfReference::append_velocity_bound_rows(double dt_s, VectorXd& y, MatrixXd& H,
                                              VectorXd& r) const {
  const MotionAiding& a = params_.motion;
  if (!(a.velocity_sigma_mps > 0.0) || !(dt_s > 0.0)) return;
  const double r_var = a.velocity_sigma_mps * a.velocity_sigma_mps * a.velocity_time_s / dt_s;
  // h = v_g: the velocity rows of h3, whose Jacobian the Jacobians tests check by finite
  // differences
  const model::StateVec<double> x = x_;
  const Eigen::Matrix<double, 6, 1> h3 = model::h_zero_velocity<double>(x);
  const Eigen::Matrix<double, 6, kSize> H3 = model::J_hzv_x<double>();
  for (int i = 0; i < 3; ++i) append_row(y, H, r, -h3(i), H3.row(i), r_var);
}

unsigned EkfReference::follow_accel_disturbance(const VectorXd& y, const MatrixXd& H,
                                                const VectorXd& r, Eigen::Index accel_rows) {
  const double gate = params_.motion.accel_gate_nis;
  if (!(gate > 0.0)) return kStatusOk;
  // The smallest isotropic a_g variance q with y_i^2 / (H_i (P + q I_a) H_i^T + r_i) <= gate for
  // every accelerometer row.
  double q = 0.0;
  for (Eigen::Index i = 0; i < accel_rows; ++i) {
    const double S = H.row(i) * P_ * H.row(i).transpose() + r(i);
    const double h_a2 = H.row(i).segment<3>(kAccel.offset).squaredNorm();
    const double needed = y(i) * y(i) / gate - S;
    if (needed > 0.0 && h_a2 > 0.0) q = std::max(q, needed / h_a2);
  }
  if (!(q > 0.0)) return kStatusOk;
  P_.block<3, 3>(kAccel.offset, kAccel.offset) += q * Mat3<double>::Identity();
  ++counters_.gated_accel;
  return kStatusGatedAccel;
}

unsigned EkfReference::reset_inconsistent_velocity() {
  const double limit = params_.safeguards.velocity_reset_nis;
  const MeasurementNoise& n = params_.measurement;
  if (!(limit > 0.0) || !n.fuse_zero_velocity) return kStatusOk;
  MatrixXd H_v = MatrixXd::Zero(3, kSize);
  H_v.block<3, 3>(0, kVel.offset).setIdentity();
  const VectorXd y = -H_v * x_;
  const MatrixXd S = H_v * P_ * H_v.transpose() +
                     n.zero_velocity_mps * n.zero_velocity_mps * MatrixXd::Identity(3, 3);
  if (!(y.dot(S.ldlt().solve(y)) > limit)) return kStatusOk;
  // v becomes a fresh variable: x_v = 0, P_vv = diag(P_vv + v^2), no covariance with the rest.
  // As a linear map: x <- A x, P <- A P A^T + D, with A = I except zero on the v diagonal.
  MatrixXd A = MatrixXd::Identity(kSize, kSize);
  MatrixXd D = MatrixXd::Zero(kSize, kSize);
  for (int i = 0; i < 3; ++i) {
    const int r = kVel.offset + i;
    A(r, r) = 0.0;
    D(r, r) = P_(r, r) + x_(r) * x_(r);
  }
  x_ = A * x_;
  P_ = A * P_ * A.transpose() + D;
  ++counters_.velocity_resets;
  return kStatusVelocityReset;
}

unsigned EkfReference::fuse_imu(const Vec3<double>& accel_sensor_mps2,
                                const Vec3<double>& rate_sensor_radps, unsigned saturated_axes) {
  if (!accel_sensor_mps2.allFinite() || !rate_sensor_radps.allFinite()) {
    ++counters_.rejected_inputs;
    return kStatusRejectedInput;
  }
  VectorXd y, r;
  MatrixXd H;
  unsigned status = kStatusOk;
  append_imu_rows(accel_sensor_mps2, rate_sensor_radps, saturated_axes, y, H, r, status);
  status |= follow_accel_disturbance(y, H, r, y.size() - 3);
  return status | update(y, H, r);
}

unsigned EkfReference::fuse_zero_velocity() {
  const unsigned status = reset_inconsistent_velocity();
  VectorXd y, r;
  MatrixXd H;
  append_zero_velocity_rows(y, H, r);
  if (y.size() == 0) return status;
  return status | kStatusZeroVelocity | update(y, H, r);
}

unsigned EkfReference::step(double dt_s, const Vec3<double>& accel_sensor_mps2,
                            const Vec3<double>& rate_sensor_radps, RestKind rest,
                            unsigned saturated_axes) {
  const bool at_rest = rest != RestKind::kMoving;
  if (!accel_sensor_mps2.allFinite() || !rate_sensor_radps.allFinite() || !(dt_s >= 0.0) ||
      !std::isfinite(dt_s) || dt_s > params_.safeguards.max_dt_s) {
    ++counters_.rejected_inputs;
    return kStatusRejectedInput;
  }
  unsigned status = predict(dt_s);
  if (rest == RestKind::kStill) status |= reset_inconsistent_velocity();
  VectorXd y, r;
  MatrixXd H;
  append_imu_rows(accel_sensor_mps2, rate_sensor_radps, saturated_axes, y, H, r, status);
  status |= follow_accel_disturbance(y, H, r, y.size() - 3);
  const Eigen::Index before = y.size();
  if (at_rest) {
    append_zero_velocity_rows(y, H, r, rest);
    if (y.size() > before)
      status |= kStatusZeroVelocity | (rest == RestKind::kBody ? kStatusBodyRest : 0u);
  } else {
    append_velocity_bound_rows(dt_s, y, H, r);
    if (y.size() > before) status |= kStatusVelocityBound;
  }
  return status | update(y, H, r);
}

void EkfReference::align_from_rest(const Vec3<double>& mean_accel_sensor_mps2) {
  const Vec3<double> corrected = (mean_accel_sensor_mps2 - x_.segment<3>(kBiasAccel.offset))
                                     .cwiseQuotient(x_.segment<3>(kScaleAccel.offset));
  x_.segment<4>(kQuat.offset) = model::quat_from_gravity<double>(corrected);
}

}  // namespace jt
