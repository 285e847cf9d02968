// Smooth analytic trajectories: the building blocks of every simulated motion.
//
// A trajectory is
//   q(t) = q_k (x) exp(theta_k(t) * axis_k / 2)   during rotation segment k (one at a time),
//   p(t) = p0 + sum_i d_i * s((t - t_i) / T_i) + e_z * z(t),
// with s the minimum-jerk blend 10u^3 - 15u^4 + 6u^5 (C2: s' = s'' = 0 at both ends) and z(t) a
// chain of quintic polynomial pieces that join with equal position, velocity and acceleration.
// Everything returned is an exact analytic derivative of p and q: velocity = dp/dt,
// acceleration = d2p/dt2, rate_sensor = 2 vec(q* (x) dq/dt) = theta_k'(t) * axis_k, where axis_k
// is the rotation axis in the sensor frame (it is the same before and after the rotation about it).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <vector>

#include "jumptrack/core/truth.hpp"

namespace jt::sim {

using Vec3d = Eigen::Vector3d;
using Vec4d = Eigen::Vector4d;

/// The truth of one instant, in double precision.
struct MotionState {
  Vec4d quat = Vec4d(1.0, 0.0, 0.0, 0.0);  ///< (w, x, y, z), sensor -> global
  Vec3d pos_global_m = Vec3d::Zero();
  Vec3d vel_global_mps = Vec3d::Zero();
  Vec3d accel_global_mps2 = Vec3d::Zero();  ///< kinematic, without gravity
  Vec3d rate_sensor_radps = Vec3d::Zero();
  bool at_rest = false;  ///< inside a rest: velocity, acceleration and rate exactly zero
};

/// The recording's plain-array form of a state.
jt::TruthSample to_truth_sample(const MotionState& state, std::int64_t time_ns);

/// A closed time interval [begin_s, end_s]; the ends may be -inf / +inf.
struct Interval {
  double begin_s = 0.0;
  double end_s = 0.0;
  double length_s() const { return end_s - begin_s; }
  bool contains(double t_s) const { return t_s >= begin_s && t_s <= end_s; }
};

/// Minimum-jerk blend s(u) = 10u^3 - 15u^4 + 6u^5 and its first two derivatives in u;
/// exactly (0, 0, 0) for u <= 0 and (1, 0, 0) for u >= 1.
struct Blend {
  double s = 0.0;
  double ds = 0.0;
  double d2s = 0.0;
};
Blend minimum_jerk(double u);

/// z(tau) = c0 + c1 tau + ... + c5 tau^5 for tau = t - t0 in [0, duration].
struct PolySegment {
  double t0_s = 0.0;
  double duration_s = 0.0;
  double c[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  /// Position held after the end: z1 of hermite() exactly (so a return to standing ends at
  /// exactly 0), z(duration) of constant_jerk().
  double z_end = 0.0;

  /// The quintic with the given position, velocity and acceleration at both ends. It reproduces
  /// any polynomial of degree <= 5 that has these end values, e.g. a ballistic parabola.
  static PolySegment hermite(double t0_s, double duration_s, double z0, double v0, double a0,
                             double z1, double v1, double a1);
  /// z0 + v0 tau + a0 tau^2 / 2 + jerk tau^3 / 6: constant jerk (linear acceleration); with
  /// jerk = 0 the acceleration is exactly a0 (ballistic flight: a0 = -g, bit for bit).
  static PolySegment constant_jerk(double t0_s, double duration_s, double z0, double v0, double a0,
                                   double jerk);

  double end_s() const { return t0_s + duration_s; }
  /// Position, velocity, acceleration at tau (not clamped to the segment).
  void evaluate(double tau, double& z, double& v, double& a) const;
};

/// Builder and evaluator of one trajectory (see the file comment).
class Trajectory {
 public:
  explicit Trajectory(const Vec4d& q0 = Vec4d(1.0, 0.0, 0.0, 0.0), const Vec3d& p0 = Vec3d::Zero());

  /// Rotation by angle_rad about a fixed axis given in the global frame, with a minimum-jerk
  /// angle profile over [t0, t0 + duration]. Rotations come in time order and do not overlap.
  void add_rotation(double t0_s, double duration_s, const Vec3d& axis_global, double angle_rad);
  /// Minimum-jerk displacement by delta over [t0, t0 + duration]; moves may overlap anything.
  void add_move(double t0_s, double duration_s, const Vec3d& delta_global_m);
  /// Next vertical piece: starts at or after the end of the previous one, with the previous
  /// piece's end position; between pieces the vertical offset holds still.
  void add_vertical(const PolySegment& segment);
  /// Position, velocity and acceleration at the end of the last vertical piece (0 if none).
  void vertical_end(double& z, double& v, double& a) const;
  /// Orientation after all rotations added so far.
  const Vec4d& final_quat() const;
  /// End of the last activity (rotation, move, vertical piece).
  double activity_end_s() const;

  /// Computes the rest intervals: the gaps between activities at least min_rest_s long, plus
  /// the time before the first and after the last activity. Call once, after building.
  void finalize(double min_rest_s);

  MotionState evaluate(double t_s) const;
  /// Angular velocity and acceleration in the global frame (rotations are about fixed axes:
  /// theta' a_g and theta'' a_g); zero outside the rotations.
  void angular_global(double t_s, Vec3d& rate_global_radps, Vec3d& accel_global_radps2) const;
  const std::vector<Interval>& rest_intervals() const { return rests_; }
  /// Start and end times of all pieces, sorted, unique: where derivatives above the second
  /// may jump (finite differences should not straddle them).
  std::vector<double> breakpoints() const;

 private:
  struct Rotation {
    double t0_s;
    double duration_s;
    double angle_rad;
    Vec3d axis_sensor;  ///< unit axis in the sensor frame (constant during the rotation)
    Vec4d q_start;
    Vec4d q_end;
  };
  struct Move {
    double t0_s;
    double duration_s;
    Vec3d delta_m;
  };

  Vec4d q0_;
  Vec3d p0_;
  std::vector<Rotation> rotations_;
  std::vector<Move> moves_;
  std::vector<PolySegment> vertical_;
  std::vector<Interval> rests_;
};

}  // namespace jt::sim
