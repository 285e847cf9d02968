// Allan deviation of a static IMU recording (issue 5, "Noise analysis"): the overlapping
// estimator at log-spaced cluster times, its confidence interval, and the noise terms read off
// the curve (white noise at tau = 1 s, bias instability at the flat minimum, bias random walk).
//
// Estimator (IEEE Std 952 / NIST SP 1065): the samples y_k (rate or specific force) are
// integrated over their real timestamps, theta(t) = integral of y, and theta is read on a uniform
// grid t_0 + j tau0 (tau0 = mean step). For a cluster time tau = m tau0,
//   sigma^2(tau) = 1 / (2 tau^2 (N - 2m)) sum_{j=0}^{N-2m-1} (theta_{j+2m} - 2 theta_{j+m} +
//   theta_j)^2,
// N grid points (every overlapping cluster pair, not only the disjoint ones).
// Confidence: chi-square with the equivalent degrees of freedom of white frequency noise
// (Howe's formula, NIST SP 1065 table 5), quantiles by the Wilson-Hilferty approximation.
//
// Offline code: allocates (std::vector), no exceptions. docs/noise.md.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/core/result.hpp"

namespace jt::allan {

/// jt::Status and jt::Result (core/result.hpp).
using jt::Result;
using jt::Status;

/// One point of an Allan deviation curve.
struct AllanPoint {
  double tau_s = 0.0;
  std::int64_t cluster_samples = 0;  ///< m
  double adev = 0.0;                 ///< sigma(tau), in the unit of the samples
  double edf = 0.0;                  ///< equivalent degrees of freedom (white FM)
  double adev_low = 0.0;             ///< 68.3 % confidence interval (+-1 sigma equivalent)
  double adev_high = 0.0;
};

struct CurveOptions {
  int points_per_decade = 10;
  /// The longest cluster time is the record length / this (at least this many disjoint clusters).
  double min_clusters = 8.0;
};

/// Log-spaced cluster sizes m = 1 .. (N - 1) / min_clusters, unique.
std::vector<std::int64_t> cluster_sizes(std::int64_t grid_points,
                                        const CurveOptions& options = CurveOptions());

/// The overlapping Allan deviation of the integrated signal `theta` (on a uniform grid of step
/// tau0_s) at the given cluster sizes (default: cluster_sizes()).
std::vector<AllanPoint> overlapping_adev(const std::vector<double>& theta, double tau0_s,
                                         const CurveOptions& options = CurveOptions());
std::vector<AllanPoint> overlapping_adev(const std::vector<double>& theta, double tau0_s,
                                         const std::vector<std::int64_t>& cluster_sizes);

/// Integrates regularly sampled values y_k (step tau0_s): theta_0 = 0, theta_{k+1} = theta_k + y_k
/// tau0.
std::vector<double> integrate_uniform(const std::vector<double>& y, double tau0_s);
/// Integrates values held over their real time steps (y_k over [t_k, t_k+1]; the last over the
/// mean step) after removing their mean, and reads theta on the grid t_0 + j tau0 by linear
/// interpolation. `times_ns` must be strictly increasing.
std::vector<double> integrate_on_grid(const std::vector<std::int64_t>& times_ns,
                                      const std::vector<double>& y, double tau0_s);

/// Equivalent degrees of freedom of the overlapping Allan variance for white frequency noise
/// (white rate noise here): [3(N-1)/(2m) - 2(N-2)/N] * 4m^2 / (4m^2 + 5), N phase points.
double edf_white_fm(std::int64_t grid_points, std::int64_t m);
/// Wilson-Hilferty approximation of the chi-square quantile with nu degrees of freedom at the
/// standard-normal quantile z (z = -1, +1: the 15.9 % and 84.1 % quantiles).
double chi2_quantile(double nu, double z);
/// Confidence interval of an Allan deviation with edf degrees of freedom at normal quantile z:
/// [adev sqrt(edf / chi2(+z)), adev sqrt(edf / chi2(-z))].
std::pair<double, double> adev_interval(double adev, double edf, double z);

/// Noise terms read off one curve.
struct NoiseFit {
  /// White noise: N = sigma(1 s) of the slope -1/2 line fitted where the local slope is within
  /// +-0.1 of -1/2 (before the minimum), in unit/sqrt(s) (angle / velocity random walk).
  double white_at_1s = 0.0;
  double white_relative_sigma = 0.0;  ///< 1 sigma of N / N (from the fitted points' edf)
  double white_fit_tau_min_s = 0.0, white_fit_tau_max_s = 0.0;
  int white_fit_points = 0;
  bool white_found = false;  ///< false: no point with a slope near -1/2; N from the closest one
  /// Bias instability B = (minimum of the curve) / 0.664 (flicker floor sigma = B sqrt(2 ln 2 /
  /// pi)).
  double bias_instability = 0.0;
  double bias_instability_tau_s = 0.0;
  /// The curve still falls at its last point: no floor reached, B is only an upper bound.
  bool bias_instability_is_upper_bound = false;
  /// Bias random walk K (sigma^2 = K^2 tau / 3 on the slope +1/2 line), unit/sqrt(s): from the
  /// points after the minimum that rise (slope >= 1/4 over a decade) and lie 2 sigma above the
  /// white line, K^2 = 3 (sigma^2 - N^2 / tau) / tau; when there are fewer than two, the upper
  /// bound min over tau of sigma_high(tau) sqrt(3 / tau).
  double bias_walk_per_sqrts = 0.0;
  bool bias_walk_is_upper_bound = false;
};

NoiseFit fit_noise(const std::vector<AllanPoint>& curve);

/// Sampling of a recording, and the limits beyond which the Allan deviation is refused.
struct SamplingLimits {
  double max_step_deviation = 0.25;      ///< a step is irregular when |dt - median| > this * median
  double max_irregular_fraction = 0.01;  ///< refused above this fraction of irregular steps
  double max_gap_steps = 5.0;            ///< refused when any step exceeds this many median steps
};
struct Sampling {
  double tau0_s = 0.0;   ///< mean step (duration / (samples - 1))
  double rate_hz = 0.0;  ///< 1 / tau0
  double dt_min_s = 0.0, dt_median_s = 0.0, dt_max_s = 0.0;
  std::int64_t irregular_steps = 0;
  double duration_s = 0.0;
};
Result<Sampling> check_sampling(const std::vector<std::int64_t>& times_ns,
                                const SamplingLimits& limits = SamplingLimits());

/// Static check: the recording is cut into windows; a window moves when an axis's standard
/// deviation exceeds `std_factor` x the median window's plus a floor, or its mean leaves the
/// first window's mean (the start pose) by more than the mean tolerance.
struct StaticLimits {
  double window_s = 1.0;
  double std_factor = 3.0;
  double accel_std_floor_mps2 = 0.02;
  double rate_std_floor_radps = 0.005;
  double accel_mean_tolerance_mps2 = 0.1;   ///< about 0.6 deg of tilt
  double rate_mean_tolerance_radps = 0.02;  ///< about 1.1 deg/s
};
struct MovingPart {
  std::string axis;                   ///< "accel_z", "gyro_x"
  double begin_s = 0.0, end_s = 0.0;  ///< the first moving window of this axis (from the start)
  int windows = 0;                    ///< moving windows of this axis
  std::string why;  ///< "std 1.3 m/s^2 (typical 0.07)" or "mean moved by 4.2 m/s^2"
};
struct StaticCheck {
  bool is_static = true;
  int windows = 0;
  std::vector<MovingPart> moving;
  /// One message naming the moving axes and windows and the fix (empty when static).
  std::string message;
};
StaticCheck check_static(const std::vector<jt::ImuSample>& samples,
                         const StaticLimits& limits = StaticLimits());

/// The six series, in this order: accel_x, accel_y, accel_z, gyro_x, gyro_y, gyro_z.
constexpr int kAxisCount = 6;
const char* axis_name(int axis);  ///< "accel_x", ..., "gyro_z"
bool axis_is_gyro(int axis);

struct AxisResult {
  int axis = 0;
  std::vector<AllanPoint> curve;
  NoiseFit fit;
  double sample_std = 0.0;  ///< plain standard deviation of the samples
};

struct AnalysisOptions {
  std::array<bool, kAxisCount> axes = {true, true, true, true, true, true};
  CurveOptions curve;
  SamplingLimits sampling;
  StaticLimits still;
  bool check_static = true;
};

struct Analysis {
  Sampling sampling;
  std::int64_t samples = 0;
  std::vector<AxisResult> axes;  ///< the selected axes, in axis order
};

/// Checks the samples (finite, unsaturated, regular, static) and computes every selected curve
/// and its fit. Errors name the problem and the fix.
Result<Analysis> analyse(const std::vector<jt::ImuSample>& samples,
                         const AnalysisOptions& options = AnalysisOptions());

/// White-noise conversions. N = sigma(1 s) (unit/sqrt(s) = unit/sqrt(Hz)):
///  - per-sample sigma at rate f: N sqrt(f);
///  - one-sided noise density (the datasheet and jt::sim::SensorProfile convention,
///    sigma = density sqrt(f / 2)): sqrt(2) N.
double sigma_per_sample(double white_at_1s, double rate_hz);
double one_sided_density(double white_at_1s);

}  // namespace jt::allan
