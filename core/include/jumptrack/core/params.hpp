// Filter parameters: process noise as rate-independent densities, measurement noise per
// sample, the initial state and the numerical safeguards. Defaults are explained in
// docs/filter.md.
#pragma once

#include "jumptrack/core/state.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt {

/// Process noise. Each entry is the density of a white noise driving a random walk, so the
/// per-step standard deviation is density * sqrt(dt_s) and one configuration serves any rate.
struct ProcessNoise {
  /// sigma_w of the seed: angular-acceleration noise driving w_s (rad/s per sqrt(s)).
  double rate_walk_radps_per_sqrts = 5.0;
  /// sigma_a of the seed: jerk noise driving a_g (m/s^2 per sqrt(s)).
  double accel_walk_mps2_per_sqrts = 30.0;
  /// 0: a_g is the seed's random walk. > 0: a_g decays to zero with this time constant (a
  /// first-order Gauss-Markov process, stationary sigma = accel_walk * sqrt(tau / 2)), so that
  /// through long motion the accelerometer keeps observing tilt (issue 6, docs/filter.md).
  double accel_time_constant_s = 0.0;
  /// 0: off (the seed). > 0: a white noise of this density drives v_g directly (and p_g through
  /// its integral), modelling the velocity error that grows through long unaided motion from
  /// what the model lacks (gyro scale, lever arm, a_g's model error); docs/filter.md.
  double vel_walk_mps_per_sqrts = 0.0;
  double bias_accel_walk_mps2_per_sqrts = 1e-4;
  double bias_rate_walk_radps_per_sqrts = 1e-5;
  /// 0: off. > 0: b_w's walk gains a density of this times |w_s| (1/sqrt(s)): the 25 states have
  /// no gyroscope scale or misalignment, whose error reads as a bias that changes with the rate
  /// (issue 17, docs/filter.md#gravity-aiding-while-moving).
  double bias_rate_walk_per_rate_per_sqrts = 0.0;
  double scale_accel_walk_per_sqrts = 1e-5;
  /// The q-w cross covariance (dt/2) sigma_w^2 Xi(q) that the seed leaves out
  /// (docs/filter.md#correction-8).
  bool quat_rate_cross_term = true;
  /// false: the seed's Q, the noise of a step acting at its start (Q = G q G^T with G =
  /// [I; dt I; dt^2/2 I]), so an update's change of a_g or w_s reaches v_g or q in full: the
  /// estimate integrates the rate and the acceleration as a right sum. true: the exact
  /// discretisation of a white noise over the step (v-a, q-w blocks halved, v-v a third), so the
  /// change reaches them by half: a trapezoid (docs/filter.md#process-noise-over-the-step).
  bool noise_over_step = false;
};

/// Measurement noise, one standard deviation per sample (docs/filter.md#correction-5: R is 12x12
/// diagonal).
struct MeasurementNoise {
  double accel_xy_mps2 = 0.045;
  double accel_z_mps2 = 0.07;
  double rate_radps = 0.055 * kDegToRad;
  /// Zero-velocity pseudo-measurement. The seed's 1e-9 is not representable against the
  /// variances of P in float (docs/filter.md#correction-11); 1e-4 costs nothing in accuracy.
  double zero_velocity_mps = 1e-4;
  /// A rolling rest: a foot in stance rolls from heel to toe about its contact point, so the
  /// sensor, this far from it, moves at |w x r| <= lever |w|. Each v = 0 row's variance adds
  /// (lever |w|)^2, w the filter's body rate; 0 = off (docs/filter.md#rest-that-rolls).
  double zero_velocity_lever_m = 0.0;
  double zero_rate_radps = 1e-4;
  /// The soft v = 0 of a body at rest (quiet standing, BodyRestDetector): postural sway moves
  /// the trunk at about 1 cm/s, so v = 0 holds to this sigma, and w = 0 is not claimed at all
  /// (docs/jumps.md#standing).
  double body_rest_velocity_mps = 0.02;
  /// Which parts of h3 are fused at rest (docs/filter.md#correction-10: on a foot only v = 0
  /// holds).
  bool fuse_zero_velocity = true;
  bool fuse_zero_rate = true;
};

/// One block of the initial state: value and 1-sigma uncertainty of each entry.
template <int N>
struct InitialBlock {
  static constexpr int kSize = N;
  double value[N];
  double sigma[N];
};

/// Every entry of a block the same value and sigma (no entry can be left out).
template <int N>
constexpr InitialBlock<N> uniform_block(double value, double sigma) {
  InitialBlock<N> b{};
  for (int i = 0; i < N; ++i) {
    b.value[i] = value;
    b.sigma[i] = sigma;
  }
  return b;
}

/// Initial state and 1-sigma uncertainty (x0 and a diagonal P0), one member per block of
/// state.hpp; defaults are the seed's x0 and P0 (docs/filter.md#state). model::initial_state
/// writes x0 and P0 from it through the layout.
struct InitialState {
  InitialBlock<4> quat = {{1, 0, 0, 0}, {1e-6, 1e-6, 1e-6, 1e-6}};
  InitialBlock<3> accel_global_mps2 = uniform_block<3>(0.0, 1e-6);
  InitialBlock<3> vel_global_mps = uniform_block<3>(0.0, 1e-6);
  InitialBlock<3> pos_global_m = uniform_block<3>(0.0, 1e-6);
  InitialBlock<3> rate_sensor_radps = uniform_block<3>(0.0, 1e-6);
  InitialBlock<3> bias_accel_mps2 = {{0, 0, 0}, {0.6, 0.6, 0.8}};
  InitialBlock<3> bias_rate_radps = uniform_block<3>(0.0, 5.0 * kDegToRad);
  InitialBlock<3> scale_accel = uniform_block<3>(1.0, 0.03);

  /// Calls fn(block, value, sigma) for every block, with its place in the state layout, in the
  /// layout's order (value and sigma point to block.size entries).
  template <typename Fn>
  void for_each_block(Fn&& fn) {
    visit(*this, fn);
  }
  template <typename Fn>
  void for_each_block(Fn&& fn) const {
    visit(*this, fn);
  }

 private:
  template <typename Self, typename Fn>
  static void visit(Self& s, Fn& fn) {
    static_assert(decltype(s.quat)::kSize == state::kQuat.size &&
                      decltype(s.accel_global_mps2)::kSize == state::kAccel.size &&
                      decltype(s.vel_global_mps)::kSize == state::kVel.size &&
                      decltype(s.pos_global_m)::kSize == state::kPos.size &&
                      decltype(s.rate_sensor_radps)::kSize == state::kRate.size &&
                      decltype(s.bias_accel_mps2)::kSize == state::kBiasAccel.size &&
                      decltype(s.bias_rate_radps)::kSize == state::kBiasRate.size &&
                      decltype(s.scale_accel)::kSize == state::kScaleAccel.size,
                  "InitialState's blocks have the layout's sizes");
    fn(state::kQuat, s.quat.value, s.quat.sigma);
    fn(state::kAccel, s.accel_global_mps2.value, s.accel_global_mps2.sigma);
    fn(state::kVel, s.vel_global_mps.value, s.vel_global_mps.sigma);
    fn(state::kPos, s.pos_global_m.value, s.pos_global_m.sigma);
    fn(state::kRate, s.rate_sensor_radps.value, s.rate_sensor_radps.sigma);
    fn(state::kBiasAccel, s.bias_accel_mps2.value, s.bias_accel_mps2.sigma);
    fn(state::kBiasRate, s.bias_rate_radps.value, s.bias_rate_radps.sigma);
    fn(state::kScaleAccel, s.scale_accel.value, s.scale_accel.sigma);
  }
};

/// Numerical safeguards of the float filter (docs/filter.md#correction-9, #correction-11).
struct Safeguards {
  /// Largest accepted (H P H^T)_ii / R_i of a scalar update; above it R_i is inflated to
  /// (H P H^T)_ii / limit. float resolves about 8e6; 1e6 keeps a margin.
  double max_conditioning_ratio = 1e6;
  /// Smallest variance kept on the diagonal of P (added, which keeps P positive semi-definite).
  double variance_floor = 1e-14;
  /// Time steps outside (0, max_dt_s] are rejected; dt = 0 fuses without predicting.
  double max_dt_s = 1.0;
  /// 0: off. > 0: before a zero-velocity update, if the velocity innovation's NIS
  /// v^T (P_vv + R_v)^-1 v exceeds this, the forward velocity is inconsistent with its
  /// covariance (long unaided motion): v is re-initialised (set to 0, its variance raised by
  /// the innovation squared, its covariances with every other state cleared) so that the update
  /// does not push that error into attitude and sensor errors. kStatusVelocityReset; the
  /// smoother cuts its gain for v at that step (docs/filter.md).
  double velocity_reset_nis = 0.0;
};

/// Aiding while moving, for motion without rests (hand-held, trunk; issue 17,
/// docs/filter.md#gravity-aiding-while-moving). All off by default: the seed fuses nothing but the
/// IMU while moving.
struct MotionAiding {
  /// 0: off. > 0: while moving, the pseudo-measurement v_g = 0 with this sigma, spread over
  /// velocity_time_s: each sample fuses it with variance sigma^2 * velocity_time_s / dt_s, so the
  /// information per second is 1 / (sigma^2 * time), whatever the rate. A hand or a trunk does not
  /// travel: its velocity stays within about this sigma, so the low-frequency part of the
  /// specific force is gravity and tilt stays observable.
  double velocity_sigma_mps = 0.0;
  /// How long a velocity of velocity_sigma_mps may last (s): the bound's correlation time.
  double velocity_time_s = 1.0;
  /// 0: off. > 0: when an accelerometer row's normalised innovation nu^2 / S exceeds this bound
  /// (chi^2 with 1 degree of freedom: 10.83 is its 99.9 % point), a_g's variance is raised
  /// isotropically until every row is within it (kStatusGatedAccel): a tap, a landing or a
  /// vibration spike is followed by a_g instead of dragging the attitude.
  double accel_gate_nis = 0.0;
  /// 0: off. > 0: an accelerometer axis reading at least this magnitude is taken as clipped
  /// (the chip's range) and not fused, as a sample flagged saturated.
  double accel_clip_mps2 = 0.0;
  /// 0: off. > 0: a gyroscope axis reading at least this magnitude (rad/s) is taken as clipped
  /// and its row fused with rate_clip_sigma_radps instead of MeasurementNoise::rate_radps: the
  /// true rate is beyond the limit by an unknown amount, and the smoother can give the rotation
  /// the next rest reveals to that interval (docs/filter.md#gravity-aiding-while-moving).
  double rate_clip_radps = 0.0;
  /// σ of a clipped rate row (rad/s, > 0). Not fusing it at all leaves w to its walk: over
  /// several samples the whole attitude, heading included, then hangs on the accelerometer's
  /// rows, and the float filter and the double reference part (139° within three turns in a
  /// test: docs/filter.md#gravity-aiding-while-moving).
  double rate_clip_sigma_radps = 1.0;
};

/// Which Jacobians the filter linearises with (f and h themselves are the same in both).
enum class ModelVariant {
  kCorrected,  ///< every correction of docs/filter.md#corrections-to-the-seed (the default)
  /// The seed's printed F12, F21, H11 and H13 (docs/filter.md#correction-1, #correction-3,
  /// #correction-4), to reproduce its result (docs/seed-vs-calibrated.md). Everything else as
  /// kCorrected, so that it runs.
  kOriginalDerivation,
};

/// The arithmetic of the RTS smoother's backward pass (RtsSmoother). The forward filter and its
/// stored history are float in both cases; kFloat runs the recomputed prediction, the gain and
/// the covariance recursion in float (twice the SIMD width), kDouble in double
/// (docs/filter.md#smoother-precision).
enum class SmootherPrecision { kDouble, kFloat };

/// What the RTS smoother's rows carry as variance. kSmoothed runs the covariance recursion
/// (P_s = P + C (P_s,next - P_pred) C^T, most of the backward step's arithmetic); kFiltered runs
/// the state recursion alone and reports the filtered variance, an upper bound of the smoothed
/// one (docs/filter.md#smoother-covariance).
enum class SmootherCovariance { kSmoothed, kFiltered };

struct FilterParams {
  ModelVariant variant = ModelVariant::kCorrected;
  ProcessNoise process;
  MeasurementNoise measurement;
  InitialState initial;
  Safeguards safeguards;
  MotionAiding motion;
  double gravity_mps2 = kStandardGravity_mps2;
};

/// Status bits of one filter call; also stored per sample in the recording's estimate table.
enum FilterStatus : unsigned {
  kStatusOk = 0,
  kStatusRejectedInput = 1u << 0,     ///< NaN/Inf sample or bad dt: state untouched
  kStatusInflatedNoise = 1u << 1,     ///< a scalar update exceeded the conditioning ratio
  kStatusRejectedUpdate = 1u << 2,    ///< a scalar update would make a variance negative
  kStatusVarianceFloored = 1u << 3,   ///< a variance was lifted to the floor
  kStatusSkippedSaturated = 1u << 4,  ///< a saturated accelerometer axis was not fused, or a
                                      ///< clipped gyroscope axis fused with its wide σ
  kStatusZeroVelocity = 1u << 5,      ///< zero-velocity pseudo-measurement fused
  kStatusVelocityReset = 1u << 6,  ///< v re-initialised before it (Safeguards::velocity_reset_nis)
  kStatusBodyRest = 1u << 7,       ///< the zero-velocity update was the soft one of a body at rest
  kStatusGatedAccel = 1u << 8,     ///< the disturbance gate raised a_g's variance (MotionAiding)
  kStatusVelocityBound = 1u << 9,  ///< the moving velocity bound was fused (MotionAiding)
};

/// What the rest detection says of one sample: moving, still (v = 0 and w = 0, RestDetector) or
/// a body at rest (quiet standing: a soft v = 0 only, BodyRestDetector).
enum class RestKind : unsigned char { kMoving, kStill, kBody };

/// Running counts of the events above, for logs and tests.
struct FilterCounters {
  unsigned long rejected_inputs = 0;
  unsigned long inflated_updates = 0;
  unsigned long rejected_updates = 0;
  unsigned long floored_variances = 0;
  unsigned long skipped_saturated = 0;
  unsigned long velocity_resets = 0;
  /// steps at which MotionAiding::accel_gate_nis raised a_g's variance
  unsigned long gated_accel = 0;
};

}  // namespace jt
