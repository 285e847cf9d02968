// The double-precision reference filter: dynamic-size matrices, written plainly from the
// equations (dense F, full-matrix K = P H^T (H P H^T + R)^-1, Joseph-form covariance update).
// Same model and same steps as Ekf (linearisation point, conditioning rule, variance floors,
// quaternion normalisation and covariance projection); it differs only in precision, matrix
// sizes and update form, so agreement with it tests the float implementation. It allocates:
// offline use only (test oracle, performance baseline).
#pragma once

#include <Eigen/Core>

#include "jumptrack/core/params.hpp"
#include "jumptrack/core/quaternion.hpp"

namespace jt {

class EkfReference {
 public:
  explicit EkfReference(const FilterParams& params = FilterParams());

  void reset();
  unsigned predict(double dt_s);
  unsigned fuse_imu(const Vec3<double>& accel_sensor_mps2, const Vec3<double>& rate_sensor_radps,
                    unsigned saturated_axes = 0);
  unsigned fuse_zero_velocity();
  unsigned step(double dt_s, const Vec3<double>& accel_sensor_mps2,
                const Vec3<double>& rate_sensor_radps, bool at_rest, unsigned saturated_axes = 0) {
    return step(dt_s, accel_sensor_mps2, rate_sensor_radps,
                at_rest ? RestKind::kStill : RestKind::kMoving, saturated_axes);
  }
  /// kBody: the soft v = 0 of a standing body (body_rest_velocity_mps), no w = 0, no reset.
  unsigned step(double dt_s, const Vec3<double>& accel_sensor_mps2,
                const Vec3<double>& rate_sensor_radps, RestKind rest, unsigned saturated_axes = 0);
  void align_from_rest(const Vec3<double>& mean_accel_sensor_mps2);

  const Eigen::VectorXd& x() const { return x_; }
  const Eigen::MatrixXd& P() const { return P_; }
  void set_state(const Eigen::VectorXd& x, const Eigen::MatrixXd& P) {
    x_ = x;
    P_ = P;
  }
  const FilterCounters& counters() const { return counters_; }

 private:
  /// Rows of h1, h2 (imu) and h3 (zero velocity) at the current state, appended to y, H, r.
  void append_imu_rows(const Vec3<double>& accel_sensor_mps2, const Vec3<double>& rate_sensor_radps,
                       unsigned saturated_axes, Eigen::VectorXd& y, Eigen::MatrixXd& H,
                       Eigen::VectorXd& r, unsigned& status);
  void append_zero_velocity_rows(Eigen::VectorXd& y, Eigen::MatrixXd& H, Eigen::VectorXd& r,
                                 RestKind rest = RestKind::kStill) const;
  /// Safeguards::velocity_reset_nis, written from its definition (dense H_v, S, NIS).
  unsigned reset_inconsistent_velocity();
  /// MotionAiding: the v = 0 bound while moving, and the disturbance gate's a_g variance over the
  /// first `accel_rows` rows (the accelerometer's).
  void append_velocity_bound_rows(double dt_s, Eigen::VectorXd& y, Eigen::MatrixXd& H,
                                  Eigen::VectorXd& r) const;
  unsigned follow_accel_disturbance(const Eigen::VectorXd& y, const Eigen::MatrixXd& H,
                                    const Eigen::VectorXd& r, Eigen::Index accel_rows);
  /// Dense update z = h + H dx + noise with diagonal R; then floors and normalisation.
  unsigned update(const Eigen::VectorXd& innovation, const Eigen::MatrixXd& H,
                  const Eigen::VectorXd& r_var);

  FilterParams params_;
  Eigen::VectorXd x_;
  Eigen::MatrixXd P_;
  FilterCounters counters_;
};

}  // namespace jt
