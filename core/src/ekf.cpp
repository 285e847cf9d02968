#include "jumptrack/core/ekf.hpp"

#include "jumptrack/core/downdate.hpp"
#include "jumptrack/core/imu_sample.hpp"

#include <algorithm>
#include <cmath>

namespace jt {

using namespace state;

namespace {

bool all_finite(const Vec3<float>& v) { return v.allFinite(); }

}  // namespace

Ekf::Ekf(const FilterParams& params) : downdate_(downdate::six_for_this_cpu()) {
  set_params(params);
  reset();
}

void Ekf::set_params(const FilterParams& params) {
  params_ = params;
  const MeasurementNoise& m = params.measurement;
  auto sq = [](double s) { return static_cast<float>(s * s); };
  r_imu_var_ << sq(m.accel_xy_mps2), sq(m.accel_xy_mps2), sq(m.accel_z_mps2), sq(m.rate_radps),
      sq(m.rate_radps), sq(m.rate_radps);
  r_zv_var_ << sq(m.zero_velocity_mps), sq(m.zero_velocity_mps), sq(m.zero_velocity_mps),
      sq(m.zero_rate_radps), sq(m.zero_rate_radps), sq(m.zero_rate_radps);
  r_body_var_ = sq(m.body_rest_velocity_mps);
  rate_clip_var_ = sq(params.motion.rate_clip_sigma_radps);
  zv_lever_sq_m2_ = sq(m.zero_velocity_lever_m);
  max_ratio_ = static_cast<float>(params.safeguards.max_conditioning_ratio);
  accel_gate_ = static_cast<float>(params.motion.accel_gate_nis);
  variance_floor_ = static_cast<float>(params.safeguards.variance_floor);
}

void Ekf::reset() {
  model::initial_state<float>(params_.initial, x_, P_);
  counters_ = FilterCounters();
}

unsigned Ekf::predict(float dt_s) {
  if (!(dt_s >= 0.0f) || !std::isfinite(dt_s) ||
      dt_s > static_cast<float>(params_.safeguards.max_dt_s)) {
    ++counters_.rejected_inputs;
    return kStatusRejectedInput;
  }
  if (dt_s == 0.0f) return kStatusOk;

  // The model's blocks (docs/filter.md#where-the-model-lives), built at the prior state.
  const model::StateTransition<float> F =
      model::state_transition<float>(x_, dt_s, params_.variant, params_.process);
  model::transition_in_place<float>(F, x_);
  // P = F P F^T: row pass (F P) then column pass ((F P) F^T), touching only the rows and
  // columns F changes; the two passes round differently: the column-pass values for both halves.
  model::apply_from_left<Layout>(F, P_);
  model::apply_transpose_from_right<Layout>(F, P_);
  model::mirror_changed<Layout>(F, model::KeepPass::kColumns, P_);
  model::add_process_noise<Layout>(F, params_.process, P_);
  return kStatusOk;
}

// Sequential scalar updates (R is diagonal), all linearised at the prior state: row i's
// innovation is z_i - h_i(x-) - H_i dx, so the sequence equals the batch update at one
// linearisation point. Each update is the symmetric rank-1 downdate P -= u u^T with
// u = P H^T / sqrt(S). The u of later rows are computed against P less the earlier
// downdates (kept in U), and P is touched once, by P -= U U^T: the same arithmetic as six
// passes over P, at the memory traffic of one. The conditioning ratio uses the prior
// (H P H^T)_ii, as the batch reference does.
unsigned Ekf::fuse_rows(const ScalarRow* rows, int count) {
  unsigned status = kStatusOk;
  static_assert(kMaxRows % 6 == 0, "the downdate below works in groups of six rows");
  Eigen::Matrix<float, kSize, kMaxRows> U = Eigen::Matrix<float, kSize, kMaxRows>::Zero();
  StateVec dx = StateVec::Zero();
  StateVec diag = P_.diagonal();
  int used = 0;
  for (int r = 0; r < count; ++r) {
    const ScalarRow& row = rows[r];
    StateVec c = P_.col(row.cols[0]) * row.h[0];
    for (int k = 1; k < row.nnz; ++k) c.noalias() += P_.col(row.cols[k]) * row.h[k];
    float prior_hph = 0.0f;
    for (int k = 0; k < row.nnz; ++k) prior_hph += row.h[k] * c(row.cols[k]);
    for (int m = 0; m < used; ++m) {
      float uh = 0.0f;
      for (int k = 0; k < row.nnz; ++k) uh += U(row.cols[k], m) * row.h[k];
      c.noalias() -= U.col(m) * uh;
    }
    float hph = 0.0f, h_dx = 0.0f;
    for (int k = 0; k < row.nnz; ++k) {
      hph += row.h[k] * c(row.cols[k]);
      h_dx += row.h[k] * dx(row.cols[k]);
    }
    float r_eff = row.r_var;
    if (prior_hph > max_ratio_ * row.r_var) {
      r_eff = prior_hph / max_ratio_;
      ++counters_.inflated_updates;
      status |= kStatusInflatedNoise;
    }
    const float S = hph + r_eff;
    if (!(S > 0.0f) || !std::isfinite(S)) {
      ++counters_.rejected_updates;
      status |= kStatusRejectedUpdate;
      continue;
    }
    const StateVec u = c / std::sqrt(S);
    // Reject an update that would make a variance negative beyond rounding.
    StateVec diag_after;
    int negative = 0;  // a plain loop: the compiler vectorises it with an OR reduction
    for (int i = 0; i < kSize; ++i) {
      diag_after(i) = diag(i) - u(i) * u(i);
      negative |= diag_after(i) < -1e-5f * diag(i);
    }
    if (negative) {
      ++counters_.rejected_updates;
      status |= kStatusRejectedUpdate;
      continue;
    }
    diag = diag_after;
    dx.noalias() += c * ((row.innovation - h_dx) / S);
    U.col(used++) = u;
  }
  // P -= U U^T, six columns of U at a time (unused ones are zero): P touched once per six rows
  for (int first = 0; first < used; first += 6) downdate_(P_.data(), U.data() + first * kSize);
  x_ += dx;
  return status;
}

void Ekf::finish_update(unsigned& status) {
  // Variance floors: adding to the diagonal keeps P positive semi-definite. The quaternion
  // block is left to the projection below, which sets its norm direction to zero on purpose.
  for (int i = kAccel.offset; i < kSize; ++i) {
    if (!(P_(i, i) >= variance_floor_)) {
      P_(i, i) = variance_floor_;
      ++counters_.floored_variances;
      status |= kStatusVarianceFloored;
    }
  }
  for (int i = kQuat.offset; i < kQuat.end(); ++i) P_(i, i) = std::max(P_(i, i), 0.0f);

  // q <- q / |q|, P <- J P J^T with J = (I - qn qn^T) / |q| (docs/filter.md#correction-7).
  const Vec4<float> q = x_.segment<4>(kQuat.offset);
  const float norm = q.norm();
  const Vec4<float> qn = q / norm;
  // J is a scaled rank-1 correction of I: P J^T = (P - (P qn) qn^T) / |q| for the q columns.
  x_.segment<4>(kQuat.offset) = qn;
  const float inv_norm = 1.0f / norm;
  {
    const StateVec p_qn = P_.middleCols<4>(kQuat.offset) * qn;
    P_.middleCols<4>(kQuat.offset) =
        inv_norm * (P_.middleCols<4>(kQuat.offset) - p_qn * qn.transpose());
  }
  // The same from the left on the q rows; only the 4x4 block needs it again (the rest of
  // the q rows mirrors the q columns just computed).
  Mat4<float> P_qq = P_.block<4, 4>(kQuat.offset, kQuat.offset);
  P_qq = inv_norm * (P_qq - qn * (qn.transpose() * P_qq));
  P_.block<4, 4>(kQuat.offset, kQuat.offset) = 0.5f * (P_qq + P_qq.transpose());
  P_.block<4, kSize - 4>(kQuat.offset, 4) = P_.block<kSize - 4, 4>(4, kQuat.offset).transpose();
}

int Ekf::imu_rows(const Vec3<float>& accel_sensor_mps2, const Vec3<float>& rate_sensor_radps,
                  unsigned saturated_axes, ScalarRow* rows, unsigned& status) {
  const Vec4<float> q = x_.segment<4>(kQuat.offset);
  const Vec3<float> scale = x_.segment<3>(kScaleAccel.offset);
  const model::SpecificForce<float> sf = model::specific_force<float>(
      q, x_.segment<3>(kAccel.offset), static_cast<float>(params_.gravity_mps2), params_.variant);
  const Vec3<float> h_accel =
      scale.cwiseProduct(sf.force_sensor) + x_.segment<3>(kBiasAccel.offset);
  const Vec3<float> h_rate = x_.segment<3>(kRate.offset) + x_.segment<3>(kBiasRate.offset);

  // Sparse rows of H1 (q, a_g, b_a,i, s_a,i) and H2 (w_i, b_w,i), all at the prior state.
  const float clip = static_cast<float>(params_.motion.accel_clip_mps2);
  int count = 0;
  for (int i = 0; i < 3; ++i) {
    const bool clipped = clip > 0.0f && std::abs(accel_sensor_mps2(i)) >= clip;
    if ((saturated_axes & (kFlagSaturatedAccelX << i)) || clipped) {
      ++counters_.skipped_saturated;
      status |= kStatusSkippedSaturated;
      continue;
    }
    ScalarRow& row = rows[count++];
    for (int k = 0; k < 4; ++k) {
      row.cols[k] = kQuat.offset + k;
      row.h[k] = scale(i) * sf.J_r_q(i, k);
    }
    for (int k = 0; k < 3; ++k) {
      row.cols[4 + k] = kAccel.offset + k;
      row.h[4 + k] = scale(i) * sf.R_sensor_global(i, k);
    }
    row.cols[7] = kBiasAccel.offset + i;
    row.h[7] = 1.0f;
    row.cols[8] = kScaleAccel.offset + i;
    row.h[8] = sf.J_h_scale(i);
    row.nnz = 9;
    row.innovation = accel_sensor_mps2(i) - h_accel(i);
    row.r_var = r_imu_var_(i);
    row.is_accel = true;
  }
  const float rate_clip = static_cast<float>(params_.motion.rate_clip_radps);
  for (int i = 0; i < 3; ++i) {
    const bool rate_clipped = (saturated_axes & (kFlagSaturatedRateX << i)) ||
                              (rate_clip > 0.0f && std::abs(rate_sensor_radps(i)) >= rate_clip);
    if (rate_clipped) {  // a lower bound of the rate: fused with the clip's wide σ
      ++counters_.skipped_saturated;
      status |= kStatusSkippedSaturated;
    }
    ScalarRow& row = rows[count++];
    row.cols[0] = kRate.offset + i;
    row.h[0] = 1.0f;
    row.cols[1] = kBiasRate.offset + i;
    row.h[1] = 1.0f;
    row.nnz = 2;
    row.innovation = rate_sensor_radps(i) - h_rate(i);
    row.r_var = rate_clipped ? rate_clip_var_ : r_imu_var_(3 + i);
    row.is_accel = false;
  }
  return count;
}

int Ekf::zero_velocity_rows(ScalarRow* rows, RestKind rest) const {
  const MeasurementNoise& m = params_.measurement;
  const bool body = rest == RestKind::kBody;
  int count = 0;
  for (int i = 0; i < 6; ++i) {
    const bool is_vel = i < 3;
    if ((is_vel && !m.fuse_zero_velocity) || (!is_vel && (body || !m.fuse_zero_rate))) continue;
    ScalarRow& row = rows[count++];
    row.cols[0] = is_vel ? kVel.offset + i : kRate.offset + (i - 3);
    row.h[0] = 1.0f;
    row.nnz = 1;
    row.innovation = -x_(row.cols[0]);
    row.r_var = body ? r_body_var_ : r_zv_var_(i);
    if (is_vel && !body && zv_lever_sq_m2_ > 0.0f)  // a rolling rest (MeasurementNoise)
      row.r_var += zv_lever_sq_m2_ * x_.segment<3>(kRate.offset).squaredNorm();
    row.is_accel = false;
  }
  return count;
}

unsigned Ekf::follow_accel_disturbance(const ScalarRow* rows, int count) {
  // An accelerometer innovation beyond the gate is an acceleration the a_g model did not expect
  // (a tap, a landing): raise a_g's variance, isotropically, until every row's nu^2 / S is within
  // the gate, so that a_g follows it and the attitude is not dragged. It is process noise of
  // this step: the history keeps it for the smoother (HistoryEntry::accel_inflation_var).
  accel_inflation_var_ = 0.0f;
  if (!(accel_gate_ > 0.0f)) return kStatusOk;
  float extra_var = 0.0f;
  for (int r = 0; r < count; ++r) {
    const ScalarRow& row = rows[r];
    if (!row.is_accel) continue;
    float hph = 0.0f;
    for (int a = 0; a < row.nnz; ++a) {
      float pa = 0.0f;
      for (int b = 0; b < row.nnz; ++b) pa += P_(row.cols[a], row.cols[b]) * row.h[b];
      hph += row.h[a] * pa;
    }
    const float S = hph + row.r_var;
    const float needed = row.innovation * row.innovation / accel_gate_ - S;
    // entries 4..6 of an accelerometer row are its a_g columns (imu_rows): s_i times a unit row
    // of R_q, which maps an isotropic variance q to s_i^2 q
    float h_a2 = 0.0f;
    for (int k = 4; k < 4 + kAccel.size; ++k) h_a2 += row.h[k] * row.h[k];
    if (needed > 0.0f && h_a2 > 0.0f) extra_var = std::max(extra_var, needed / h_a2);
  }
  if (!(extra_var > 0.0f)) return kStatusOk;
  for (int k = kAccel.offset; k < kAccel.end(); ++k) P_(k, k) += extra_var;
  accel_inflation_var_ = extra_var;
  ++counters_.gated_accel;
  return kStatusGatedAccel;
}

int Ekf::velocity_bound_rows(float dt_s, ScalarRow* rows) const {
  const MotionAiding& a = params_.motion;
  if (!(a.velocity_sigma_mps > 0.0) || !(dt_s > 0.0f)) return 0;
  // sigma^2 T / dt per sample: the bound's information per second does not depend on the rate.
  const float r_var = static_cast<float>(a.velocity_sigma_mps * a.velocity_sigma_mps *
                                         a.velocity_time_s / static_cast<double>(dt_s));
  for (int i = 0; i < 3; ++i) {
    ScalarRow& row = rows[i];
    row.cols[0] = kVel.offset + i;
    row.h[0] = 1.0f;
    row.nnz = 1;
    row.innovation = -x_(row.cols[0]);
    row.r_var = r_var;
    row.is_accel = false;
  }
  return 3;
}

unsigned Ekf::fuse_imu(const Vec3<float>& accel_sensor_mps2, const Vec3<float>& rate_sensor_radps,
                       unsigned saturated_axes) {
  if (!all_finite(accel_sensor_mps2) || !all_finite(rate_sensor_radps)) {
    ++counters_.rejected_inputs;
    return kStatusRejectedInput;
  }
  unsigned status = kStatusOk;
  ScalarRow rows[kMaxRows];
  const int count = imu_rows(accel_sensor_mps2, rate_sensor_radps, saturated_axes, rows, status);
  status |= follow_accel_disturbance(rows, count);
  status |= fuse_rows(rows, count);
  finish_update(status);
  return status;
}

unsigned Ekf::reset_inconsistent_velocity() {
  const double limit = params_.safeguards.velocity_reset_nis;
  if (!(limit > 0.0) || !params_.measurement.fuse_zero_velocity) return kStatusOk;
  // NIS of the velocity innovation -v against P_vv + R_v, in double (3x3, fixed size: no heap).
  const Vec3<double> v = x_.segment<3>(kVel.offset).cast<double>();
  Mat3<double> S = P_.block<3, 3>(kVel.offset, kVel.offset).cast<double>();
  for (int i = 0; i < 3; ++i) S(i, i) += static_cast<double>(r_zv_var_(i));
  const double nis = v.dot(S.ldlt().solve(v));
  if (!(nis > limit)) return kStatusOk;  // NaN: no reset either
  // Forget v: the error it carries is not what P says, so it must not reach other states.
  for (int i = 0; i < 3; ++i) {
    const int r = kVel.offset + i;
    const float var = P_(r, r) + x_(r) * x_(r);
    P_.row(r).setZero();
    P_.col(r).setZero();
    P_(r, r) = var;
    x_(r) = 0.0f;
  }
  ++counters_.velocity_resets;
  return kStatusVelocityReset;
}

unsigned Ekf::fuse_zero_velocity() {
  ScalarRow rows[kMaxRows];
  unsigned status = reset_inconsistent_velocity();  // before the rows: their innovations see it
  const int count = zero_velocity_rows(rows);
  if (count == 0) return status;
  status |= kStatusZeroVelocity | fuse_rows(rows, count);
  finish_update(status);
  return status;
}

unsigned Ekf::step(float dt_s, const Vec3<float>& accel_sensor_mps2,
                   const Vec3<float>& rate_sensor_radps, RestKind rest, unsigned saturated_axes) {
  accel_inflation_var_ = 0.0f;  // also for a rejected sample: the history records this step's 0
  const bool at_rest = rest != RestKind::kMoving;
  // Validate everything first so that a rejected sample leaves the state untouched.
  if (!all_finite(accel_sensor_mps2) || !all_finite(rate_sensor_radps) || !(dt_s >= 0.0f) ||
      !std::isfinite(dt_s) || dt_s > static_cast<float>(params_.safeguards.max_dt_s)) {
    ++counters_.rejected_inputs;
    return kStatusRejectedInput;
  }
  unsigned status = predict(dt_s);
  // The velocity reset judges v against the hard zero; a standing body's sway is not hard.
  if (rest == RestKind::kStill) status |= reset_inconsistent_velocity();
  ScalarRow rows[kMaxRows];
  int count = imu_rows(accel_sensor_mps2, rate_sensor_radps, saturated_axes, rows, status);
  status |= follow_accel_disturbance(rows, count);
  if (at_rest) {
    const int zv = zero_velocity_rows(rows + count, rest);
    if (zv > 0) status |= kStatusZeroVelocity | (rest == RestKind::kBody ? kStatusBodyRest : 0u);
    count += zv;
  } else {
    const int vb = velocity_bound_rows(dt_s, rows + count);
    if (vb > 0) status |= kStatusVelocityBound;
    count += vb;
  }
  status |= fuse_rows(rows, count);
  finish_update(status);
  return status;
}

void Ekf::align_from_rest(const Vec3<float>& mean_accel_sensor_mps2) {
  const Vec3<float> corrected = (mean_accel_sensor_mps2 - x_.segment<3>(kBiasAccel.offset))
                                    .cwiseQuotient(x_.segment<3>(kScaleAccel.offset));
  x_.segment<4>(kQuat.offset) = model::quat_from_gravity<float>(corrected);
}

}  // namespace jt
