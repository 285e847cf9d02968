// Calibration from static poses (issue 5): find the rests of a recording, average each, and fit
// the accelerometer model so that every corrected static mean has the magnitude of gravity.
//
// The model is the simulator's and the filter's (host_sim/imu_model.hpp, core/model.hpp h_accel):
//   accel = s_a o (M f) + b_a,   rate = s_w o w + b_w,
// f the specific force in the sensor frame, o the per-axis product, M = I + N with N symmetric
// (N_yz = m_yz / 2, N_zx = m_zx / 2, N_xy = m_xy / 2). The inverse a calibration applies is
//   f = M^-1 ((accel - b_a) / s_a),
// and the fit minimises sum_k (|f_k| - g)^2 over the static means with Eigen's
// Levenberg-Marquardt. A result converts to jt::SensorErrors one to one.
//
// Offline code: allocates (std::vector, dynamic Eigen), no exceptions. docs/calibration.md.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "jumptrack/core/rest_detector.hpp"
#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/core/result.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::calib {

/// jt::Status and jt::Result (core/result.hpp).
using jt::Result;
using jt::Status;

/// Parameter order of the fit (and of CalibrationResult::estimated / sigma).
enum Param : int {
  kBiasAccelX,
  kBiasAccelY,
  kBiasAccelZ,
  kScaleAccelX,
  kScaleAccelY,
  kScaleAccelZ,
  kMisalignYZ,
  kMisalignZX,
  kMisalignXY,
  kBiasRateX,
  kBiasRateY,
  kBiasRateZ,
  kParamCount
};
/// "bias_accel_x_mps2", ..., "misalignment_accel_xy_rad", "bias_rate_z_radps".
const char* param_name(int param);

/// One of the six faces: the sensor axis (0 = x, 1 = y, 2 = z) that points up, and its sign.
struct Face {
  int axis = 2;
  int sign = 1;
  /// "+z up", "-y up", ...
  std::string label() const;
  bool operator==(const Face& o) const { return axis == o.axis && sign == o.sign; }
};
/// The six faces in the order +x, -x, +y, -y, +z, -z.
std::array<Face, 6> all_faces();

/// The mean of one static interval.
struct StaticPose {
  std::int64_t begin_ns = 0, end_ns = 0;
  int samples = 0;
  Eigen::Vector3d accel_mean_sensor_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_mean_sensor_radps = Eigen::Vector3d::Zero();
  /// Sample scatter (standard deviation) of each axis: the noise of the mean is this / sqrt(n).
  Eigen::Vector3d accel_std_mps2 = Eigen::Vector3d::Zero();
  Eigen::Vector3d rate_std_radps = Eigen::Vector3d::Zero();
};

struct CalibrationOptions {
  double gravity_mps2 = kStandardGravity_mps2;
  /// A rest shorter than this is not a pose (the rest detector's minimum duration).
  double min_static_s = 1.0;
  /// Time dropped at both ends of every rest (the detector reacts a window late).
  double edge_trim_s = 0.05;
  /// The same for the first pass: its loose accelerometer sigma misses the slow start and end
  /// of a put-down (measured on the simulated cube: rests found up to 0.56 s too long).
  double coarse_edge_trim_s = 0.6;
  /// Detector for the first pass, on uncalibrated samples: loose sigmas, because a 3 % scale or
  /// 5 deg/s gyro bias error is far above the noise (rotations still exceed it by far).
  RestDetectorParams coarse_rest{10, 2.0, 0.5, 3.0, 1.2, 1.0, kStandardGravity_mps2};
  /// Detectors of the later passes, each on samples corrected by the fit of the pass before:
  /// a step between, then the pipeline's own sigmas.
  RestDetectorParams medium_rest{10, 0.3, 0.05, 3.0, 1.2, 1.0, kStandardGravity_mps2};
  RestDetectorParams fine_rest{10, 0.1, 0.02, 3.0, 1.2, 1.0, kStandardGravity_mps2};
  bool fit_misalignment = false;
  /// When some parameters cannot be determined: fit the others, keep these at `nominal`.
  bool observable_only = false;
  /// Values of the parameters that are not fitted (and the start of bias and scale when the
  /// poses do not give a better one).
  SensorErrors nominal;
  /// A pose counts as a face when gravity is within this angle of the axis.
  double face_tolerance_deg = 30.0;
  /// Largest accepted condition number of the (parameter-scaled) J^T J.
  double max_condition = 1e8;
};

/// Per pose, after the fit.
struct PoseInfo {
  StaticPose pose;
  /// Unit gravity direction ("up") in the sensor frame, from the corrected mean.
  Eigen::Vector3d up_sensor = Eigen::Vector3d::UnitZ();
  bool is_face = false;        ///< within face_tolerance_deg of an axis
  Face face;                   ///< the nearest face
  double residual_mps2 = 0.0;  ///< |corrected mean| - g
};

struct Observability {
  std::vector<Face> faces_seen;
  std::vector<Face> faces_missing;
  int rank = 0;                   ///< of J^T J over the parameters asked for
  int parameters = 0;             ///< how many were asked for
  double condition = 0.0;         ///< of the parameter-scaled J^T J
  std::vector<int> unobservable;  ///< Param values that the poses cannot determine
};

struct CalibrationResult {
  /// The fitted errors, in the simulator's form (scale_rate stays at nominal: not estimated).
  SensorErrors errors;
  std::array<double, kParamCount> sigma{};    ///< 1 sigma; 0 when not estimated
  std::array<bool, kParamCount> estimated{};  ///< false: held at nominal
  int poses = 0;
  int rest_samples = 0;
  double residual_rms_mps2 = 0.0;
  double gravity_mps2 = kStandardGravity_mps2;
  /// Residual sigma used for the parameter sigmas: max(RSS / dof, noise of the means).
  double sigma_residual_mps2 = 0.0;
  int lm_iterations = 0;
  Observability observability;
  std::vector<PoseInfo> pose_info;
  /// Mean of the samples that carry a temperature; has_temperature false when none does.
  bool has_temperature = false;
  double temperature_c = 0.0;
};

/// The rest intervals of a recording (samples in time order), averaged. Runs the detector
/// `rest` with min_rest_s = options.min_static_s on the samples corrected by `correction`.
std::vector<StaticPose> find_static_poses(const std::vector<ImuSample>& imu,
                                          const RestDetectorParams& rest,
                                          const CalibrationOptions& options,
                                          const SensorErrors& correction, double edge_trim_s);

/// Which faces the poses cover (gravity within face_tolerance_deg of an axis).
std::vector<Face> faces_of(const std::vector<StaticPose>& poses, const CalibrationOptions& options);
/// The face nearest to an "up" direction, and whether it lies within the tolerance.
Face nearest_face(const Eigen::Vector3d& up_sensor, double tolerance_deg, bool& within);

/// Fits the model to the pose means: observability check, then Levenberg-Marquardt.
Result<CalibrationResult> fit_calibration(const std::vector<StaticPose>& poses,
                                          const CalibrationOptions& options);

/// find_static_poses and fit_calibration in three passes (coarse, medium, fine detector), each
/// pass on the samples corrected by the fit before; a pass that loses a face is not used.
Result<CalibrationResult> calibrate(const std::vector<ImuSample>& imu,
                                    const CalibrationOptions& options);

/// Corrects one accelerometer reading for misalignment only (bias and scale stay in it, for
/// the filter's states): s o M^-1 ((a - b) / s) + b. The identity when M = I.
Eigen::Vector3d correct_misalignment(const Eigen::Vector3d& accel_sensor_mps2,
                                     const SensorErrors& errors);
/// Corrects one gyro reading for sensitivity only (bias stays in it): (w - b) / s + b.
Eigen::Vector3d correct_rate_scale(const Eigen::Vector3d& rate_sensor_radps,
                                   const SensorErrors& errors);
/// Full inverse of the accelerometer model: M^-1 ((a - b) / s).
Eigen::Vector3d corrected_accel(const Eigen::Vector3d& accel_sensor_mps2,
                                const SensorErrors& errors);

/// M = I + N of the errors (the same matrix as jt::sim::misalignment_matrix).
Eigen::Matrix3d misalignment_matrix(const SensorErrors& errors);

}  // namespace jt::calib
