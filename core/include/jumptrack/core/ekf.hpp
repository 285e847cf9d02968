// The 25-state float EKF: static storage, no heap, no exceptions.
//
// Per sample: predict(dt_s), then fuse_imu() (accelerometer h1 + gyroscope h2 as six scalar
// updates at one linearisation point), and while at rest fuse_zero_velocity() (h3). Each
// fusion call ends by normalising q and projecting P onto the unit-norm tangent space
// (docs/filter.md#correction-7). The structure of F and of the H rows is exploited; the plain dense
// equations live in EkfReference, which the tests hold this class against.
#pragma once

#include <cstdint>

#include "jumptrack/core/model.hpp"
#include "jumptrack/core/params.hpp"

namespace jt {

class Ekf {
 public:
  using Scalar = float;
  using StateVec = model::StateVec<float>;
  using StateMat = model::StateMat<float>;

  explicit Ekf(const FilterParams& params = FilterParams());

  /// Back to the configured x0 and P0; counters cleared.
  void reset();
  /// Replace the parameters (noise, safeguards); the state is kept.
  void set_params(const FilterParams& params);

  /// Propagate over dt_s. dt = 0 is a no-op (duplicate timestamps); NaN, negative or
  /// dt > max_dt_s is rejected with kStatusRejectedInput and the state is left untouched.
  unsigned predict(float dt_s);

  /// Fuse one accelerometer + gyroscope sample. saturated_axes has the bits of the sample flags
  /// (kFlagSaturatedAccelX << i, kFlagSaturatedRateX << i): a flagged accelerometer axis is not
  /// fused, a flagged gyroscope axis is fused as a clipped one
  /// (MotionAiding::rate_clip_sigma_radps).
  unsigned fuse_imu(const Vec3<float>& accel_sensor_mps2, const Vec3<float>& rate_sensor_radps,
                    unsigned saturated_axes = 0);

  /// Fuse the pseudo-measurement v_g = 0 and/or w_s = 0 (as configured).
  unsigned fuse_zero_velocity();

  /// predict + fuse_imu (+ fuse_zero_velocity when at_rest): one sample. At rest the
  /// twelve rows of h1, h2, h3 are fused as one update at one linearisation point.
  unsigned step(float dt_s, const Vec3<float>& accel_sensor_mps2,
                const Vec3<float>& rate_sensor_radps, bool at_rest, unsigned saturated_axes = 0) {
    return step(dt_s, accel_sensor_mps2, rate_sensor_radps,
                at_rest ? RestKind::kStill : RestKind::kMoving, saturated_axes);
  }
  /// The same with the kind of rest: kBody fuses the soft v = 0 of a standing body
  /// (MeasurementNoise::body_rest_velocity_mps) and no w = 0; status kStatusZeroVelocity |
  /// kStatusBodyRest.
  unsigned step(float dt_s, const Vec3<float>& accel_sensor_mps2,
                const Vec3<float>& rate_sensor_radps, RestKind rest, unsigned saturated_axes = 0);

  /// Initial alignment from a rest period: tilt from the mean accelerometer reading
  /// (corrected by the current b_a and s_a), heading zero. The rest of the state is kept.
  void align_from_rest(const Vec3<float>& mean_accel_sensor_mps2);

  const StateVec& x() const { return x_; }
  const StateMat& P() const { return P_; }
  void set_state(const StateVec& x, const StateMat& P) {
    x_ = x;
    P_ = P;
  }
  const FilterCounters& counters() const { return counters_; }
  /// The variance added to each a_g entry by the disturbance gate at the last step (0: none):
  /// process noise of that step, which the smoother must add too (HistoryEntry).
  float accel_inflation_var() const { return accel_inflation_var_; }
  const FilterParams& params() const { return params_; }

 private:
  /// One scalar measurement z_i = h_i(x) + noise with a sparse H row.
  struct ScalarRow {
    static constexpr int kMaxNnz = 9;
    int cols[kMaxNnz];
    float h[kMaxNnz];
    int nnz;
    float innovation;  ///< z_i - h_i(x-) at the prior state
    float r_var;
    bool is_accel;  ///< an accelerometer row (the disturbance gate looks at these)
  };
  static constexpr int kMaxRows = 12;  // h1, h2 and h3 of one sample at rest
  int imu_rows(const Vec3<float>& accel_sensor_mps2, const Vec3<float>& rate_sensor_radps,
               unsigned saturated_axes, ScalarRow* rows, unsigned& status);
  int zero_velocity_rows(ScalarRow* rows, RestKind rest = RestKind::kStill) const;
  /// MotionAiding::accel_gate_nis: a_g's variance raised so that the rows' NIS is within the gate.
  unsigned follow_accel_disturbance(const ScalarRow* rows, int count);
  /// The moving velocity bound of MotionAiding (3 rows, or 0 when off).
  int velocity_bound_rows(float dt_s, ScalarRow* rows) const;
  unsigned fuse_rows(const ScalarRow* rows, int count);
  /// The velocity re-initialisation of Safeguards::velocity_reset_nis, before a zero-velocity
  /// update; returns kStatusVelocityReset when it fired.
  unsigned reset_inconsistent_velocity();
  void finish_update(unsigned& status);

  FilterParams params_;
  StateVec x_;
  StateMat P_;
  // Per-sample constants derived from params_ once.
  Eigen::Matrix<float, 6, 1> r_imu_var_;
  Eigen::Matrix<float, 6, 1> r_zv_var_;
  float rate_clip_var_ = 0.0f;   ///< MotionAiding::rate_clip_sigma_radps squared
  float zv_lever_sq_m2_ = 0.0f;  ///< MeasurementNoise::zero_velocity_lever_m squared
  float r_body_var_ = 0.0f;      ///< body_rest_velocity_mps squared
  float max_ratio_ = 0.0f;   // set_params() sets these; initialised so no constructor leaves them
  float accel_gate_ = 0.0f;  ///< MotionAiding::accel_gate_nis
  float accel_inflation_var_ = 0.0f;
  float variance_floor_ = 0.0f;
  FilterCounters counters_;
  void (*downdate_)(float* P, const float* U);  ///< downdate::six_for_this_cpu()
};

}  // namespace jt
