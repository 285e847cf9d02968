#include "jumptrack/host_sim/trajectory.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "jumptrack/core/quaternion.hpp"

namespace jt::sim {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

jt::TruthSample to_truth_sample(const MotionState& state, std::int64_t time_ns) {
  jt::TruthSample out;
  out.time_ns = time_ns;
  for (int i = 0; i < 4; ++i) out.quat[i] = state.quat(i);
  for (int i = 0; i < 3; ++i) {
    out.pos_global_m[i] = state.pos_global_m(i);
    out.vel_global_mps[i] = state.vel_global_mps(i);
    out.accel_global_mps2[i] = state.accel_global_mps2(i);
    out.rate_sensor_radps[i] = state.rate_sensor_radps(i);
  }
  out.at_rest = state.at_rest;
  return out;
}

Blend minimum_jerk(double u) {
  if (u <= 0.0) return Blend{0.0, 0.0, 0.0};
  if (u >= 1.0) return Blend{1.0, 0.0, 0.0};
  const double w = 1.0 - u;
  return Blend{u * u * u * (10.0 - 15.0 * u + 6.0 * u * u), 30.0 * u * u * w * w,
               60.0 * u * w * (1.0 - 2.0 * u)};
}

PolySegment PolySegment::hermite(double t0_s, double duration_s, double z0, double v0, double a0,
                                 double z1, double v1, double a1) {
  const double T = duration_s;
  const double dz = z1 - z0;
  PolySegment s;
  s.t0_s = t0_s;
  s.duration_s = T;
  s.c[0] = z0;
  s.c[1] = v0;
  s.c[2] = 0.5 * a0;
  s.c[3] = (20.0 * dz - (8.0 * v1 + 12.0 * v0) * T - (3.0 * a0 - a1) * T * T) / (2.0 * T * T * T);
  s.c[4] = (-30.0 * dz + (14.0 * v1 + 16.0 * v0) * T + (3.0 * a0 - 2.0 * a1) * T * T) /
           (2.0 * T * T * T * T);
  s.c[5] = (12.0 * dz - 6.0 * (v1 + v0) * T - (a0 - a1) * T * T) / (2.0 * T * T * T * T * T);
  s.z_end = z1;
  return s;
}

PolySegment PolySegment::constant_jerk(double t0_s, double duration_s, double z0, double v0,
                                       double a0, double jerk) {
  PolySegment s;
  s.t0_s = t0_s;
  s.duration_s = duration_s;
  s.c[0] = z0;
  s.c[1] = v0;
  s.c[2] = 0.5 * a0;
  s.c[3] = jerk / 6.0;
  double v = 0.0, a = 0.0;
  s.evaluate(duration_s, s.z_end, v, a);
  return s;
}

void PolySegment::evaluate(double tau, double& z, double& v, double& a) const {
  z = c[0] + tau * (c[1] + tau * (c[2] + tau * (c[3] + tau * (c[4] + tau * c[5]))));
  v = c[1] + tau * (2.0 * c[2] + tau * (3.0 * c[3] + tau * (4.0 * c[4] + tau * 5.0 * c[5])));
  a = 2.0 * c[2] + tau * (6.0 * c[3] + tau * (12.0 * c[4] + tau * 20.0 * c[5]));
}

Trajectory::Trajectory(const Vec4d& q0, const Vec3d& p0) : q0_(q0.normalized()), p0_(p0) {}

const Vec4d& Trajectory::final_quat() const {
  return rotations_.empty() ? q0_ : rotations_.back().q_end;
}

void Trajectory::add_rotation(double t0_s, double duration_s, const Vec3d& axis_global,
                              double angle_rad) {
  assert(duration_s > 0.0);
  // One rotation at a time; a rotation that starts where the last ends may compute that instant
  // a rounding error earlier (t0 + (t1 - t0) != t1 in floating point): 1 ns of slack.
  assert(rotations_.empty() ||
         t0_s >= rotations_.back().t0_s + rotations_.back().duration_s - 1e-9);
  Rotation r;
  r.t0_s = t0_s;
  r.duration_s = duration_s;
  r.angle_rad = angle_rad;
  r.q_start = final_quat();
  // The axis fixed in space is fixed in the body too while rotating about it:
  // q_start (x) exp(theta a_s / 2) = exp(theta a_g / 2) (x) q_start with a_g = R(q_start) a_s.
  r.axis_sensor = jt::rotation_sensor_to_global(r.q_start).transpose() * axis_global.normalized();
  const double half = 0.5 * angle_rad;
  Vec4d e;
  e << std::cos(half), std::sin(half) * r.axis_sensor;
  r.q_end = jt::quat_multiply(r.q_start, e).normalized();
  rotations_.push_back(r);
}

void Trajectory::add_move(double t0_s, double duration_s, const Vec3d& delta_global_m) {
  assert(duration_s > 0.0);
  moves_.push_back(Move{t0_s, duration_s, delta_global_m});
}

void Trajectory::vertical_end(double& z, double& v, double& a) const {
  if (vertical_.empty()) {
    z = v = a = 0.0;
    return;
  }
  const PolySegment& last = vertical_.back();
  last.evaluate(last.duration_s, z, v, a);
  z = last.z_end;
}

void Trajectory::add_vertical(const PolySegment& segment) {
  assert(segment.duration_s > 0.0);
  assert(vertical_.empty() || segment.t0_s >= vertical_.back().end_s());
  vertical_.push_back(segment);
}

double Trajectory::activity_end_s() const {
  double end = 0.0;
  for (const Rotation& r : rotations_) end = std::max(end, r.t0_s + r.duration_s);
  for (const Move& m : moves_) end = std::max(end, m.t0_s + m.duration_s);
  for (const PolySegment& s : vertical_) end = std::max(end, s.end_s());
  return end;
}

void Trajectory::finalize(double min_rest_s) {
  std::vector<Interval> active;
  for (const Rotation& r : rotations_) active.push_back({r.t0_s, r.t0_s + r.duration_s});
  for (const Move& m : moves_) active.push_back({m.t0_s, m.t0_s + m.duration_s});
  for (const PolySegment& s : vertical_) active.push_back({s.t0_s, s.end_s()});
  std::sort(active.begin(), active.end(),
            [](const Interval& x, const Interval& y) { return x.begin_s < y.begin_s; });
  rests_.clear();
  double idle_from = -kInf;
  for (const Interval& iv : active) {
    if (iv.begin_s > idle_from) {
      if (iv.begin_s - idle_from >= min_rest_s) rests_.push_back({idle_from, iv.begin_s});
      idle_from = iv.end_s;
    } else {
      idle_from = std::max(idle_from, iv.end_s);
    }
  }
  rests_.push_back({idle_from, kInf});
}

std::vector<double> Trajectory::breakpoints() const {
  std::vector<double> t;
  for (const Rotation& r : rotations_) {
    t.push_back(r.t0_s);
    t.push_back(r.t0_s + r.duration_s);
  }
  for (const Move& m : moves_) {
    t.push_back(m.t0_s);
    t.push_back(m.t0_s + m.duration_s);
  }
  for (const PolySegment& s : vertical_) {
    t.push_back(s.t0_s);
    t.push_back(s.end_s());
  }
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

void Trajectory::angular_global(double t_s, Vec3d& w, Vec3d& alpha) const {
  w = alpha = Vec3d::Zero();
  const auto it = std::upper_bound(rotations_.begin(), rotations_.end(), t_s,
                                   [](double t, const Rotation& r) { return t < r.t0_s; });
  if (it == rotations_.begin()) return;
  const Rotation& r = *(it - 1);
  if (t_s >= r.t0_s + r.duration_s) return;
  const Blend b = minimum_jerk((t_s - r.t0_s) / r.duration_s);
  const Vec3d axis_global = jt::rotation_sensor_to_global(r.q_start) * r.axis_sensor;
  w = (r.angle_rad * b.ds / r.duration_s) * axis_global;
  alpha = (r.angle_rad * b.d2s / (r.duration_s * r.duration_s)) * axis_global;
}

MotionState Trajectory::evaluate(double t_s) const {
  MotionState out;

  // Orientation: the last rotation that has started.
  const auto rot_it = std::upper_bound(rotations_.begin(), rotations_.end(), t_s,
                                       [](double t, const Rotation& r) { return t < r.t0_s; });
  if (rot_it == rotations_.begin()) {
    out.quat = q0_;
  } else {
    const Rotation& r = *(rot_it - 1);
    if (t_s < r.t0_s + r.duration_s) {
      const Blend b = minimum_jerk((t_s - r.t0_s) / r.duration_s);
      const double theta = r.angle_rad * b.s;
      Vec4d e;
      e << std::cos(0.5 * theta), std::sin(0.5 * theta) * r.axis_sensor;
      out.quat = jt::quat_multiply(r.q_start, e);
      out.rate_sensor_radps = (r.angle_rad * b.ds / r.duration_s) * r.axis_sensor;
    } else {
      out.quat = r.q_end;
    }
  }

  // Position: sum of the blends plus the vertical chain.
  out.pos_global_m = p0_;
  for (const Move& m : moves_) {
    const Blend b = minimum_jerk((t_s - m.t0_s) / m.duration_s);
    out.pos_global_m += b.s * m.delta_m;
    out.vel_global_mps += (b.ds / m.duration_s) * m.delta_m;
    out.accel_global_mps2 += (b.d2s / (m.duration_s * m.duration_s)) * m.delta_m;
  }
  const auto v_it = std::upper_bound(vertical_.begin(), vertical_.end(), t_s,
                                     [](double t, const PolySegment& s) { return t < s.t0_s; });
  if (v_it != vertical_.begin()) {
    const PolySegment& s = *(v_it - 1);
    if (t_s < s.end_s()) {
      double z = 0.0, v = 0.0, a = 0.0;
      s.evaluate(t_s - s.t0_s, z, v, a);
      out.pos_global_m(2) += z;
      out.vel_global_mps(2) += v;
      out.accel_global_mps2(2) += a;
    } else {
      out.pos_global_m(2) += s.z_end;
    }
  }

  for (const Interval& rest : rests_) {
    if (rest.contains(t_s)) {
      out.at_rest = true;
      break;
    }
  }
  return out;
}

}  // namespace jt::sim
