#include "jumptrack/host_sim/motion.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/constants.hpp"
#include "jumptrack/host_sim/random.hpp"

namespace jt::sim {

namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

Status check_range(const char* name, double value, double lo, double hi) {
  if (std::isfinite(value) && value >= lo && value <= hi) return Status::success();
  return Status::failure(std::string(name) + " = " + fmt(value) + " is out of range; expected " +
                         fmt(lo) + " to " + fmt(hi));
}

Result<Vec4d> unit_quat(const char* name, const std::array<double, 4>& q) {
  const Vec4d v(q[0], q[1], q[2], q[3]);
  const double n = v.norm();
  if (!std::isfinite(n) || n < 1e-6) {
    return Status::failure(std::string(name) +
                           " must be a non-zero (w, x, y, z) quaternion; it is normalised");
  }
  return Vec4d(v / n);
}

// The six tips of the cube, about axes of the holder's heading frame (x, y horizontal); the
// axis pointing up goes +z, +y, -x, -z, -y, +x, +z. All by +90 deg.
struct CubeTip {
  int axis;  // 0 = x, 1 = y
  double duration_factor;
  double lift_factor;
  double shift_x_m;  // holder moved on the table during the tip (heading frame)
  double shift_y_m;
};
constexpr CubeTip kCubeTips[6] = {
    {0, 0.86, 1.0, 0.04, 0.01},     {1, 1.07, 0.75, -0.02, 0.03}, {0, 0.93, 1.125, 0.03, -0.02},
    {1, 1.14, 0.875, -0.04, -0.03}, {0, 1.0, 1.0, 0.01, 0.02},    {1, 0.86, 1.125, -0.02, -0.01},
};

// A value and its first two time derivatives; products follow the product rule, so every
// overlay below stays an exact analytic function with exact derivatives.
struct D2 {
  double v = 0.0;
  double d = 0.0;
  double dd = 0.0;
};
D2 operator*(const D2& a, const D2& b) {
  return D2{a.v * b.v, a.d * b.v + a.v * b.d, a.dd * b.v + 2.0 * a.d * b.d + a.v * b.dd};
}
// Minimum-jerk ramp from 0 (t <= t0) to 1 (t >= t0 + T) as a function of t.
D2 ramp_up(double t_s, double t0_s, double T_s) {
  const Blend b = minimum_jerk((t_s - t0_s) / T_s);
  return D2{b.s, b.ds / T_s, b.d2s / (T_s * T_s)};
}
D2 ramp_down(double t_s, double t0_s, double T_s) {
  const D2 u = ramp_up(t_s, t0_s, T_s);
  return D2{1.0 - u.v, -u.d, -u.dd};
}

// Postural sway: five channels (x, y, z displacement, tilt about global x, tilt about global y),
// each amp * sum_i k_i sin(2 pi f_i t + phase), RMS = amp.
constexpr int kSwayChannels = 5;
constexpr int kSwayTones = 4;
constexpr double kSwayHz[kSwayTones] = {0.13, 0.27, 0.48, 0.83};

struct Wobble {
  double t0_s;       // touchdown
  double ramp_s;     // ramp-in length (one period)
  double fade_at_s;  // fade-out start
  double fade_s;     // fade-out length (ends at the end of the recovery)
};

struct Overlay {
  bool sway = false;
  double amp[kSwayChannels] = {0.0, 0.0, 0.0, 0.0, 0.0};
  double k[kSwayTones] = {0.0, 0.0, 0.0, 0.0};
  double phase[kSwayChannels][kSwayTones] = {};
  double fade_s = 0.4;
  std::vector<Interval> moving;  // [start, end] of each jump: no sway inside, faded at both ends
  bool wobble = false;
  double wobble_omega = 0.0;
  double wobble_amp_m = 0.0;
  double wobble_decay_s = 0.1;
  Vec3d wobble_dir = Vec3d(0.6, 0.0, 0.8);
  std::vector<Wobble> wobbles;
  std::vector<Interval> walks;  // steps at 2 Hz: 2 cm vertical, 2 cm lateral at 1 Hz
  // The mount: the sensor at lever_m from the body point (standing, global frame), turning
  // with the segment (the base trajectory's rotation since standing: R(q(t)) R(q0)^T).
  Vec3d lever_m = Vec3d::Zero();
  Eigen::Matrix3d R0T = Eigen::Matrix3d::Identity();
};

constexpr double kWalkFade_s = 0.5;
constexpr double kWalkVertical_m = 0.02;
constexpr double kWalkLateral_m = 0.02;
constexpr double kStepHz = 2.0;

// The sway weight: 1 while standing, 0 during a jump, C2 fades in between.
D2 sway_window(const Overlay& o, double t_s) {
  for (const Interval& m : o.moving) {
    if (t_s <= m.begin_s - o.fade_s) return D2{1.0, 0.0, 0.0};
    if (t_s < m.begin_s) return ramp_down(t_s, m.begin_s - o.fade_s, o.fade_s);
    if (t_s <= m.end_s) return D2{0.0, 0.0, 0.0};
    if (t_s < m.end_s + o.fade_s) return ramp_up(t_s, m.end_s, o.fade_s);
  }
  return D2{1.0, 0.0, 0.0};
}

D2 sway_channel(const Overlay& o, int c, double t_s) {
  D2 out;
  for (int i = 0; i < kSwayTones; ++i) {
    const double w = 2.0 * kPi * kSwayHz[i];
    const double a = o.amp[c] * o.k[i];
    const double th = w * t_s + o.phase[c][i];
    out.v += a * std::sin(th);
    out.d += a * w * std::cos(th);
    out.dd -= a * w * w * std::sin(th);
  }
  return out;
}

// The strap / soft-tissue wobble after each landing (docs/simulator.md), added to out.
void add_wobble(const Overlay& o, double t_s, MotionState& out) {
  if (!o.wobble) return;
  for (const Wobble& wb : o.wobbles) {
    if (t_s <= wb.t0_s || t_s >= wb.fade_at_s + wb.fade_s) continue;
    const double tau = t_s - wb.t0_s;
    const double e = std::exp(-tau / o.wobble_decay_s);
    const D2 env = D2{o.wobble_amp_m, 0.0, 0.0} * ramp_up(t_s, wb.t0_s, wb.ramp_s) *
                   ramp_down(t_s, wb.fade_at_s, wb.fade_s) *
                   D2{e, -e / o.wobble_decay_s, e / (o.wobble_decay_s * o.wobble_decay_s)};
    const double th = o.wobble_omega * tau;
    const D2 osc{std::sin(th), o.wobble_omega * std::cos(th),
                 -o.wobble_omega * o.wobble_omega * std::sin(th)};
    const D2 x = env * osc;
    out.pos_global_m += x.v * o.wobble_dir;
    out.vel_global_mps += x.d * o.wobble_dir;
    out.accel_global_mps2 += x.dd * o.wobble_dir;
  }
}

// Shape check of a piece: the sign of v must not change inside (no overshoot).
bool monotone(const PolySegment& s, double sign) {
  for (int i = 1; i < 200; ++i) {
    double z = 0.0, v = 0.0, a = 0.0;
    s.evaluate(s.duration_s * i / 200.0, z, v, a);
    if (sign * v < -1e-9) return false;
  }
  return true;
}

// t plus the overlay's own breakpoints (the sway's fades, the walks', the wobbles' ramps),
// sorted, without repeats.
std::vector<double> with_overlay_breakpoints(std::vector<double> t, const Overlay& o) {
  if (o.sway) {
    for (const Interval& m : o.moving) {
      t.push_back(m.begin_s - o.fade_s);
      t.push_back(m.end_s + o.fade_s);
    }
  }
  for (const Interval& wk : o.walks) {
    for (double b : {wk.begin_s, wk.begin_s + kWalkFade_s, wk.end_s - kWalkFade_s, wk.end_s})
      t.push_back(b);
  }
  if (o.wobble) {
    for (const Wobble& w : o.wobbles) {
      t.push_back(w.t0_s + w.ramp_s);
      t.push_back(w.fade_at_s);
      t.push_back(w.fade_at_s + w.fade_s);
    }
  }
  std::sort(t.begin(), t.end());
  t.erase(std::unique(t.begin(), t.end()), t.end());
  return t;
}

// A jump motion: the base trajectory plus the sway and the wobble (docs/simulator.md).
class JumpMotion final : public Motion {
 public:
  JumpMotion(Trajectory base, double duration_s, Overlay overlay)
      : base_(std::move(base)), duration_s_(duration_s), overlay_(std::move(overlay)) {}
  void set_jumps(std::vector<JumpEvent> jumps) { jumps_ = std::move(jumps); }
  const std::string& name() const override { return name_; }
  double duration_s() const override { return duration_s_; }
  std::vector<Interval> rest_intervals() const override { return base_.rest_intervals(); }
  std::vector<JumpEvent> jumps() const override { return jumps_; }
  std::vector<double> breakpoints() const override {
    return with_overlay_breakpoints(base_.breakpoints(), overlay_);
  }

  MotionState evaluate(double t_s) const override {
    MotionState out = base_.evaluate(t_s);
    const Overlay& o = overlay_;
    if (o.lever_m.squaredNorm() > 0.0) {
      const Vec3d r = jt::rotation_sensor_to_global(out.quat) * o.R0T * o.lever_m;
      Vec3d w, al;
      base_.angular_global(t_s, w, al);
      out.pos_global_m += r;
      out.vel_global_mps += w.cross(r);
      out.accel_global_mps2 += al.cross(r) + w.cross(w.cross(r));
    }
    if (o.sway) {
      const D2 w = sway_window(o, t_s);
      if (w.v != 0.0 || w.d != 0.0 || w.dd != 0.0) {
        D2 ch[kSwayChannels];
        for (int c = 0; c < kSwayChannels; ++c) ch[c] = w * sway_channel(o, c, t_s);
        for (int i = 0; i < 3; ++i) {
          out.pos_global_m(i) += ch[i].v;
          out.vel_global_mps(i) += ch[i].d;
          out.accel_global_mps2(i) += ch[i].dd;
        }
        // q = qx(alpha) (x) qy(beta) (x) q_base: tilts about the global x and y axes. The body
        // rate of qa = qx (x) qy is R(qy)^T alpha' e_x + beta' e_y; of qa (x) q_base it is
        // R(q_base)^T (that) + rate_base.
        const double al = ch[3].v, be = ch[4].v;
        const Vec4d qx(std::cos(0.5 * al), std::sin(0.5 * al), 0.0, 0.0);
        const Vec4d qy(std::cos(0.5 * be), 0.0, std::sin(0.5 * be), 0.0);
        const Vec3d rate_a = jt::rotation_sensor_to_global(qy).transpose() * Vec3d(ch[3].d, 0, 0) +
                             Vec3d(0.0, ch[4].d, 0.0);
        out.rate_sensor_radps += jt::rotation_sensor_to_global(out.quat).transpose() * rate_a;
        out.quat = jt::quat_multiply(jt::quat_multiply(qx, qy), Vec4d(out.quat));
      }
    }
    for (const Interval& wk : o.walks) {
      if (t_s <= wk.begin_s || t_s >= wk.end_s) continue;
      const D2 w = ramp_up(t_s, wk.begin_s, kWalkFade_s) *
                   ramp_down(t_s, wk.end_s - kWalkFade_s, kWalkFade_s);
      const double tau = t_s - wk.begin_s;
      const double wz = 2.0 * kPi * kStepHz, wy = kPi * kStepHz;
      const D2 z =
          w * D2{kWalkVertical_m * std::sin(wz * tau), kWalkVertical_m * wz * std::cos(wz * tau),
                 -kWalkVertical_m * wz * wz * std::sin(wz * tau)};
      const D2 y =
          w * D2{kWalkLateral_m * std::sin(wy * tau), kWalkLateral_m * wy * std::cos(wy * tau),
                 -kWalkLateral_m * wy * wy * std::sin(wy * tau)};
      out.pos_global_m(1) += y.v;
      out.vel_global_mps(1) += y.d;
      out.accel_global_mps2(1) += y.dd;
      out.pos_global_m(2) += z.v;
      out.vel_global_mps(2) += z.d;
      out.accel_global_mps2(2) += z.dd;
    }
    add_wobble(o, t_s, out);
    return out;
  }

 private:
  std::string name_ = "jump";
  Trajectory base_;
  double duration_s_;
  Overlay overlay_;
  std::vector<JumpEvent> jumps_;
};

// What the leg model needs of each take-off of the body.
struct LegJump {
  double takeoff_s;
  double touchdown_s;
  double push_s;       // lowest point (or end of the squat hold) to take-off
  bool first_of_bout;  // from standing: the heel comes off the floor in the push
  bool last_of_bout;   // ends standing: the heel comes down after landing
};

// The leg model (docs/simulator.md#shank-and-foot). Geometry while standing, global frame, from
// the sacrum (the body point, z = 0); the person faces +x, the sensor is on the right leg.
constexpr double kFloorZ_m = -1.0;                     // sacrum 1 m above the floor
const Vec3d kToePivot_m(0.13, -0.10, kFloorZ_m);       // ball of the foot, on the floor
const Vec3d kAnkleFromToe_m(-0.13, 0.0, 0.08);         // ankle joint
const Vec3d kFootSensorFromToe_m(-0.08, 0.0, 0.06);    // on the instep, 6 cm above the floor
const Vec3d kShankSensorFromAnkle_m(0.04, 0.0, 0.25);  // front of the shin, 25 cm up
constexpr double kToeOffPitch_deg = 45.0;              // plantarflexion at take-off, held in flight
constexpr double kHopPitch_deg = 15.0;                 // a hop's contact stays on the forefoot
constexpr double kHeelOffMax_s = 0.2;  // heel rise: at most the last 0.2 s of the push
// The toes leave the floor over the last kToeLift_s before the body's take-off and stop on it
// within kToeLift_s after touchdown (the same height and speed: a mirrored quintic).
constexpr double kToeLift_s = 0.04;
constexpr double kHeelDown_s = 0.12;  // touchdown to the heel flat on the floor
// Shank tilt phi(d) = a d^4 / (c + d^3) in the body's depth d below standing (0 above it):
// C3 at d = 0 (upright and still at take-off), flat for d << 0.1 m, about linear beyond 0.2 m;
// 35 deg at 0.3 m (14 deg at 0.15 m).
constexpr double kShankTiltRef_deg = 35.0;
constexpr double kShankTiltRefDepth_m = 0.3;
constexpr double kShankTiltKnee_m = 0.1;  // cbrt(c)
constexpr double kShankSwayFactor = 0.8;  // ankle-strategy sway: 0.8 x sway_angle_deg

// A sensor on the right shank or foot: the foot is a rigid body pivoting about the ball of the
// foot (foot_: its position and pitch, flat and exactly still whenever no jump phase needs it);
// the shank pivots about the ankle by a tilt that follows the body's depth, plus ankle sway
// and the wobble. In flight both move rigidly with the body (exactly ballistic, no rotation).
class LegMotion final : public Motion {
 public:
  LegMotion(bool shank, Trajectory body, Trajectory foot, double duration_s, Overlay overlay,
            const Vec4d& mount_quat)
      : shank_(shank),
        body_(std::move(body)),
        foot_(std::move(foot)),
        duration_s_(duration_s),
        overlay_(std::move(overlay)),
        q_mount_(mount_quat),
        R_mount_(jt::rotation_sensor_to_global(mount_quat)) {
    const double dr = kShankTiltRefDepth_m, k = kShankTiltKnee_m;
    tilt_c_ = k * k * k;
    tilt_a_ = kShankTiltRef_deg * kDegToRad * (tilt_c_ + dr * dr * dr) / (dr * dr * dr * dr);
    find_level_crossings();
  }
  void set_jumps(std::vector<JumpEvent> jumps) { jumps_ = std::move(jumps); }
  const std::string& name() const override { return name_; }
  double duration_s() const override { return duration_s_; }
  // The foot: the stretches where it is exactly still (standing, the squat, the landing once
  // the heel is down), a true zero-velocity rest. The shank: the body's standing (it sways).
  std::vector<Interval> rest_intervals() const override {
    return shank_ ? body_.rest_intervals() : foot_.rest_intervals();
  }
  std::vector<JumpEvent> jumps() const override { return jumps_; }
  std::vector<double> breakpoints() const override {
    std::vector<double> t = foot_.breakpoints();
    if (!shank_) return with_overlay_breakpoints(std::move(t), Overlay());  // no sway, no wobble
    for (double b : body_.breakpoints()) t.push_back(b);
    for (double c : level_crossings_) t.push_back(c);
    return with_overlay_breakpoints(std::move(t), overlay_);
  }

  MotionState evaluate(double t_s) const override {
    const MotionState f = foot_.evaluate(t_s);  // the ball of the foot; quat: the foot's pitch
    Vec3d w_f, al_f;
    foot_.angular_global(t_s, w_f, al_f);
    const Eigen::Matrix3d R_f = jt::rotation_sensor_to_global(f.quat);
    // A point fixed on the foot, offset r from the pivot while standing.
    auto on_foot = [&](const Vec3d& r_m, MotionState& p) {
      const Vec3d r = R_f * r_m;
      p.pos_global_m = f.pos_global_m + r;
      p.vel_global_mps = f.vel_global_mps + w_f.cross(r);
      p.accel_global_mps2 = f.accel_global_mps2 + al_f.cross(r) + w_f.cross(w_f.cross(r));
    };
    MotionState out;
    if (!shank_) {
      on_foot(kFootSensorFromToe_m, out);
      out.quat = jt::quat_multiply(f.quat, q_mount_);
      out.rate_sensor_radps = R_mount_.transpose() * f.rate_sensor_radps;
      out.at_rest = f.at_rest;
      return out;
    }
    on_foot(kAnkleFromToe_m, out);  // the ankle
    // Shank: q = qx(alpha) (x) qy(gamma), gamma = tilt(depth) + sway about y; alpha = sway
    // about x. omega = alpha' e_x + Rx(alpha) gamma' e_y (global).
    const MotionState b = body_.evaluate(t_s);
    const D2 d{-b.pos_global_m(2), -b.vel_global_mps(2), -b.accel_global_mps2(2)};
    D2 gamma = tilt(d);
    D2 alpha;
    if (overlay_.sway) {
      const D2 w = sway_window(overlay_, t_s);
      if (w.v != 0.0 || w.d != 0.0 || w.dd != 0.0) {
        alpha = w * sway_channel(overlay_, 3, t_s);
        const D2 beta = w * sway_channel(overlay_, 4, t_s);
        gamma = D2{gamma.v + beta.v, gamma.d + beta.d, gamma.dd + beta.dd};
      }
    }
    const Vec4d qx(std::cos(0.5 * alpha.v), std::sin(0.5 * alpha.v), 0.0, 0.0);
    const Vec4d qy(std::cos(0.5 * gamma.v), 0.0, std::sin(0.5 * gamma.v), 0.0);
    const Vec4d q_sh = jt::quat_multiply(qx, qy);
    const Eigen::Matrix3d R_x = jt::rotation_sensor_to_global(qx);
    const Vec3d ex(1.0, 0.0, 0.0), ey(0.0, 1.0, 0.0);
    const Vec3d w_a = alpha.d * ex;
    const Vec3d w = w_a + R_x * (gamma.d * ey);
    const Vec3d al = alpha.dd * ex + w_a.cross(R_x * (gamma.d * ey)) + R_x * (gamma.dd * ey);
    const Vec3d r = jt::rotation_sensor_to_global(q_sh) * kShankSensorFromAnkle_m;
    out.pos_global_m += r;
    out.vel_global_mps += w.cross(r);
    out.accel_global_mps2 += al.cross(r) + w.cross(w.cross(r));
    out.quat = jt::quat_multiply(q_sh, q_mount_);
    out.rate_sensor_radps = jt::rotation_sensor_to_global(out.quat).transpose() * w;
    add_wobble(overlay_, t_s, out);
    out.at_rest = b.at_rest;
    return out;
  }

 private:
  // phi(d) = a d^4 / (c + d^3) for d > 0, else 0, with its time derivatives (chain rule).
  D2 tilt(const D2& d) const {
    if (d.v <= 0.0) return D2{};
    const double x = d.v, x3 = x * x * x, a = tilt_a_, c = tilt_c_, n = c + x3;
    const double f = a * x3 * x / n;
    const double f1 = a * x3 * (x3 + 4.0 * c) / (n * n);
    const double f2 = 6.0 * a * c * x * x * (2.0 * c - x3) / (n * n * n);
    return D2{f, f1 * d.d, f2 * d.d * d.d + f1 * d.dd};
  }
  // Where the body crosses standing height (the tilt's fourth derivative jumps there).
  void find_level_crossings() {
    const double step = 1e-3;
    auto z = [&](double t) { return body_.evaluate(t).pos_global_m(2); };
    double t0 = 0.0, z0 = z(0.0);
    for (double t1 = step; t1 <= duration_s_; t1 += step) {
      const double z1 = z(t1);
      if ((z0 < 0.0) != (z1 < 0.0)) {
        double lo = t0, hi = t1;
        for (int i = 0; i < 60; ++i) {
          const double mid = 0.5 * (lo + hi);
          ((z(mid) < 0.0) == (z0 < 0.0) ? lo : hi) = mid;
        }
        level_crossings_.push_back(0.5 * (lo + hi));
      }
      t0 = t1;
      z0 = z1;
    }
  }

  std::string name_ = "jump";
  bool shank_;
  Trajectory body_;  // the sacrum's trajectory: its depth sets the shank's tilt
  Trajectory foot_;  // the ball of the right foot and the foot's pitch
  double duration_s_;
  Overlay overlay_;
  Vec4d q_mount_;
  Eigen::Matrix3d R_mount_;
  double tilt_a_ = 0.0, tilt_c_ = 0.0;
  std::vector<double> level_crossings_;
  std::vector<JumpEvent> jumps_;
};

// The foot's trajectory from the body's take-offs: per jump the heel rises over the end of the
// push (pitch 0 -> kToeOffPitch_deg about the toes), the toes leave the floor over the last
// kToeLift_s (a quintic to the body's v and a at take-off), the foot flies the body's parabola,
// the toes stop on the floor within kToeLift_s of touchdown, the heel comes down. Between the
// hops of a bout the heel stays up (kHopPitch_deg at mid-contact).
Result<std::unique_ptr<LegMotion>> make_leg_motion(const JumpOptions& o, Trajectory body,
                                                   double duration_s, Overlay ov,
                                                   const std::vector<LegJump>& jumps,
                                                   const Vec4d& mount_quat) {
  Trajectory foot(Vec4d(1.0, 0.0, 0.0, 0.0), kToePivot_m);
  const Vec3d pitch_axis(0.0, 1.0, 0.0);
  const double pitch_to = kToeOffPitch_deg * kDegToRad, pitch_hop = kHopPitch_deg * kDegToRad;
  for (std::size_t k = 0; k < jumps.size(); ++k) {
    const LegJump& j = jumps[k];
    const MotionState to = body.evaluate(j.takeoff_s);  // the flight's first instant
    const double v_to = to.vel_global_mps(2), a_to = to.accel_global_mps2(2);
    if (j.first_of_bout) {
      const double heel_s = std::min(kHeelOffMax_s, j.push_s);
      foot.add_rotation(j.takeoff_s - heel_s, heel_s, pitch_axis, pitch_to);
    } else {
      const double mid = 0.5 * (jumps[k - 1].touchdown_s + j.takeoff_s);
      foot.add_rotation(mid, j.takeoff_s - mid, pitch_axis, pitch_to - pitch_hop);
    }
    const double c = 0.5 * v_to * kToeLift_s;  // toes' height at take-off
    const PolySegment lift =
        PolySegment::hermite(j.takeoff_s - kToeLift_s, kToeLift_s, 0.0, 0.0, 0.0, c, v_to, a_to);
    // The body's own flight shifted up by c: bit for bit the same acceleration (-g).
    const PolySegment flight =
        PolySegment::constant_jerk(j.takeoff_s, j.touchdown_s - j.takeoff_s, c, v_to, a_to, 0.0);
    double z_td = 0.0, v_td = 0.0, a_td = 0.0;
    flight.evaluate(flight.duration_s, z_td, v_td, a_td);
    const PolySegment land =
        PolySegment::hermite(j.touchdown_s, kToeLift_s, z_td, v_td, a_td, 0.0, 0.0, 0.0);
    if (!monotone(lift, 1.0) || !monotone(land, -1.0)) {
      return Status::failure("jump: the " + fmt(v_to) + " m/s take-off is too fast for the " +
                             o.mount + " mount's toe lift; lower the jump height");
    }
    foot.add_vertical(lift);
    foot.add_vertical(flight);
    foot.add_vertical(land);
    if (j.last_of_bout) {
      foot.add_rotation(j.touchdown_s, kHeelDown_s, pitch_axis, -pitch_to);
    } else {
      const double mid = 0.5 * (j.touchdown_s + jumps[k + 1].takeoff_s);
      foot.add_rotation(j.touchdown_s, mid - j.touchdown_s, pitch_axis, pitch_hop - pitch_to);
    }
  }
  foot.finalize(kMinRest_s);
  const bool shank = o.mount == "shank";
  if (shank) {  // the ankle strategy: tilts only, the displacement follows from them
    ov.amp[0] = ov.amp[1] = ov.amp[2] = 0.0;
    ov.amp[3] = ov.amp[4] = kShankSwayFactor * o.sway_angle_deg * kDegToRad;
  } else {  // a shoe: no sway, no wobble; still whenever it is on the floor
    ov.sway = false;
    ov.wobble = false;
  }
  return std::make_unique<LegMotion>(shank, std::move(body), std::move(foot), duration_s,
                                     std::move(ov), mount_quat);
}

// The truth_jump metrics of each jump, measured on the full motion (sensor point).
void measure_jumps(const Motion& m, double g, std::vector<JumpEvent>& events) {
  for (JumpEvent& ev : events) {
    // Mean z over the standing before the jump (midpoint rule, 1 ms steps).
    const double from = ev.standing_begin_s;
    const double len = ev.standing_end_s - from;
    const int n = std::max(1, static_cast<int>(std::ceil(len / 1e-3)));
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += m.evaluate(from + (i + 0.5) * len / n).pos_global_m(2);
    ev.standing_z_m = sum / n;
    const MotionState to = m.evaluate(ev.takeoff_s);
    const MotionState td = m.evaluate(ev.touchdown_s);
    ev.flight_time_s = ev.touchdown_s - ev.takeoff_s;
    ev.takeoff_velocity_mps = to.vel_global_mps(2);
    ev.apex_rise_m = m.evaluate(ev.apex_s).pos_global_m(2) - ev.standing_z_m;
    // Lowest sensor z before take-off (a mount's lever arm may move it from the body's).
    double z_low = m.evaluate(ev.lowest_s).pos_global_m(2);
    for (double t = ev.start_s; t <= ev.takeoff_s; t += 1e-4)
      z_low = std::min(z_low, m.evaluate(t).pos_global_m(2));
    ev.countermovement_depth_m = ev.standing_z_m - z_low;
    ev.horizontal_displacement_m = (td.pos_global_m - to.pos_global_m).head<2>().norm();
    double peak = 0.0;
    const Vec3d up(0.0, 0.0, g);
    for (double t = ev.touchdown_s; t <= ev.end_s; t += 1e-5) {
      peak = std::max(peak, (m.evaluate(t).accel_global_mps2 + up).norm());
    }
    ev.peak_specific_force_mps2 = peak;
  }
}

}  // namespace

TrajectoryMotion::TrajectoryMotion(std::string name, Trajectory trajectory, double duration_s,
                                   std::vector<JumpEvent> jumps)
    : name_(std::move(name)),
      trajectory_(std::move(trajectory)),
      duration_s_(duration_s),
      jumps_(std::move(jumps)) {}

std::vector<std::string> motion_names() { return {"cube", "jump", "static"}; }

Result<std::unique_ptr<Motion>> make_cube_motion(const CubeOptions& o) {
  for (const Status& s : {check_range("cube.initial_rest_s", o.initial_rest_s, kMinRest_s, 1e5),
                          check_range("cube.rest_s", o.rest_s, kMinRest_s, 1e5),
                          check_range("cube.final_rest_s", o.final_rest_s, 0.0, 1e5),
                          check_range("cube.turn_duration_s", o.turn_duration_s, 0.2, 20.0),
                          check_range("cube.lift_height_m", o.lift_height_m, 0.0, 1.0),
                          check_range("cube.yaw_deg", o.yaw_deg, -360.0, 360.0)}) {
    if (!s.ok()) return Status(s);
  }
  const double yaw = o.yaw_deg * kDegToRad;
  const Vec3d heading_x(std::cos(yaw), std::sin(yaw), 0.0);
  const Vec3d heading_y(-std::sin(yaw), std::cos(yaw), 0.0);
  const Vec3d up(0.0, 0.0, 1.0);

  Trajectory traj(Vec4d(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw)));
  double t = o.initial_rest_s;
  for (const CubeTip& tip : kCubeTips) {
    const double T = o.turn_duration_s * tip.duration_factor;
    const double lift = o.lift_height_m * tip.lift_factor;
    // Lift, tip (starting while still rising), shift on the way, put down after the tip.
    if (lift > 0.0) traj.add_move(t, 0.6, lift * up);
    traj.add_move(t + 0.3, T + 0.4, tip.shift_x_m * heading_x + tip.shift_y_m * heading_y);
    traj.add_rotation(t + 0.45, T, tip.axis == 0 ? heading_x : heading_y, 0.5 * kPi);
    if (lift > 0.0) traj.add_move(t + 0.35 + T, 0.6, -lift * up);
    t = traj.activity_end_s() + o.rest_s;
  }
  const double duration = traj.activity_end_s() + o.final_rest_s;
  traj.finalize(kMinRest_s);
  return std::unique_ptr<Motion>(
      std::make_unique<TrajectoryMotion>("cube", std::move(traj), duration));
}

Result<std::unique_ptr<Motion>> make_jump_motion(const JumpOptions& o, double g) {
  std::vector<double> heights = o.heights_m;
  if (heights.empty()) {
    if (o.count < 1 || o.count > 1000) {
      return Status::failure("jump.count = " + std::to_string(o.count) +
                             " is out of range; expected 1 to 1000 (or give jump.heights_m)");
    }
    heights.assign(static_cast<std::size_t>(o.count), o.height_m);
  }
  for (const Status& s : {check_range("gravity_mps2", g, 1.0, 30.0),
                          check_range("jump.initial_rest_s", o.initial_rest_s, kMinRest_s, 1e5),
                          check_range("jump.rest_s", o.rest_s, kMinRest_s, 1e5),
                          check_range("jump.squat_depth_m", o.squat_depth_m, 0.01, 1.0),
                          check_range("jump.squat_duration_s", o.squat_duration_s, 0.1, 5.0),
                          check_range("jump.bottom_accel_mps2", o.bottom_accel_mps2, 0.0, 100.0),
                          check_range("jump.push_duration_s", o.push_duration_s, 0.0, 5.0),
                          check_range("jump.takeoff_height_m", o.takeoff_height_m, 0.0, 0.5),
                          check_range("jump.landing_peak_g", o.landing_peak_g, 1.5, 50.0),
                          check_range("jump.landing_rise_s", o.landing_rise_s, 0.005, 0.5),
                          check_range("jump.recovery_s", o.recovery_s, 0.3, 10.0),
                          check_range("jump.lean_deg", o.lean_deg, -45.0, 45.0),
                          check_range("jump.landing_lean_deg", o.landing_lean_deg, -45.0, 45.0),
                          check_range("jump.sway_m", o.sway_m, 0.0, 0.1),
                          check_range("jump.sway_vertical_m", o.sway_vertical_m, 0.0, 0.01),
                          check_range("jump.sway_angle_deg", o.sway_angle_deg, 0.0, 10.0),
                          check_range("jump.sway_fade_s", o.sway_fade_s, 0.05, 5.0),
                          check_range("jump.wobble_hz", o.wobble_hz, 5.0, 60.0),
                          check_range("jump.wobble_mps2", o.wobble_mps2, 0.0, 50.0),
                          check_range("jump.wobble_decay_s", o.wobble_decay_s, 0.01, 1.0),
                          check_range("jump.squat_hold_s", o.squat_hold_s, 0.1, 10.0),
                          check_range("jump.hop_contact_s", o.hop_contact_s, 0.08, 1.0),
                          check_range("jump.hop_depth_m", o.hop_depth_m, 0.01, 0.5),
                          check_range("jump.box_height_m", o.box_height_m, 0.1, 1.0),
                          check_range("jump.drop_contact_s", o.drop_contact_s, 0.08, 1.0)}) {
    if (!s.ok()) return Status(s);
  }
  if (o.type != "cmj" && o.type != "squat" && o.type != "hops" && o.type != "drop" &&
      o.type != "series") {
    return Status::failure("jump.type = \"" + o.type +
                           "\" is not a jump type; expected cmj, squat, hops, drop or series");
  }
  for (double h : heights) {
    Status s = check_range("jump height", h, o.takeoff_height_m + 0.005, 2.0);
    if (!s.ok()) return s;
  }
  Result<Vec4d> mount_q = unit_quat("jump.mount_quat", o.mount_quat);
  if (!mount_q.ok()) return Status(mount_q);
  // Named mounts: lever arm from the body point (the sacrum) and the sensor's orientation.
  Vec3d lever = Vec3d::Zero();
  Vec4d q_named(1.0, 0.0, 0.0, 0.0);
  double wobble_factor = 1.0;
  auto about = [](const Vec3d& axis, double deg) {
    const double h = 0.5 * deg * kDegToRad;
    return Vec4d(std::cos(h), std::sin(h) * axis(0), std::sin(h) * axis(1), std::sin(h) * axis(2));
  };
  if (o.mount == "chest") {  // on the sternum, 35 cm above and 12 cm in front, tilted 10 deg
    lever = Vec3d(0.12, 0.0, 0.35);
    q_named = about(Vec3d(0.0, 1.0, 0.0), -10.0);
  } else if (o.mount == "phone") {  // held in the hand at the chest, screen up and turned
    lever = Vec3d(0.30, 0.05, 0.30);
    q_named =
        jt::quat_multiply(about(Vec3d(0.0, 0.0, 1.0), 25.0), about(Vec3d(0.0, 1.0, 0.0), -65.0));
    wobble_factor = 2.0;  // a hand is a loose mount
  } else if (o.mount != "sacrum" && o.mount != "shank" && o.mount != "foot") {
    return Status::failure("jump.mount = \"" + o.mount +
                           "\" is not a simulated mount; expected sacrum, chest, phone, shank "
                           "or foot");
  }
  const bool leg = o.mount == "shank" || o.mount == "foot";
  if (leg && (o.type == "drop" || o.type == "series")) {
    // The leg model has no step off a box (a series contains drop jumps).
    return Status::failure("sim.jump.mount = \"" + o.mount + "\" with sim.jump.type = \"" + o.type +
                           "\" is not simulated; the shank and foot mounts support the types "
                           "cmj, squat and hops (drop and series: use sacrum, chest or phone)");
  }
  const Vec4d mount_value = jt::quat_multiply(q_named, mount_q.value()).normalized();
  Result<Vec4d> mount = mount_value;

  // The plan: one item per take-off. A series cycles cmj, squat, hops (a bout of three),
  // drop, with walking after every second item and standing between all.
  struct Item {
    std::string type;
    double h;
    bool bout_start, bout_end, walk_after;
  };
  std::vector<Item> plan;
  const bool series = o.type == "series";
  for (std::size_t k = 0; k < heights.size(); ++k) {
    if (series) {
      static const char* const kCycle[4] = {"cmj", "squat", "hops", "drop"};
      const std::string type = kCycle[k % 4];
      const bool walk = k % 2 == 0 && k + 1 < heights.size();
      if (type == "hops") {
        for (int i = 0; i < 3; ++i)
          plan.push_back({type, heights[k], i == 0, i == 2, i == 2 && walk});
      } else {
        plan.push_back({type, heights[k], true, true, walk});
      }
    } else {
      const bool bout = o.type != "hops";
      plan.push_back({o.type, heights[k], bout || k == 0, bout || k + 1 == heights.size(), false});
    }
  }
  // A drop jump first starts standing on the box: p0 is on it, the floor is at zb in the
  // pieces' z; otherwise the floor is at 0 and the box top at box_height_m.
  const bool starts_on_box = plan.front().type == "drop";
  Trajectory traj(mount.value(), Vec3d(0.0, 0.0, starts_on_box ? o.box_height_m : 0.0));
  const double zb = starts_on_box ? -o.box_height_m : 0.0;
  const double z_box = zb + o.box_height_m;
  bool on_box = starts_on_box;
  std::vector<Interval> walks;
  const Vec3d pitch_axis(0.0, 1.0, 0.0);  // +y: the person's left; +angle leans forward
  const double D = o.squat_depth_m;
  const double zf = o.takeoff_height_m;
  const double v_ref = std::sqrt(2.0 * g * 0.3);  // touchdown speed of a 0.3 m jump
  // Acceleration at the bottom of the landing squat: 0, so the rise back to standing is a plain
  // minimum-jerk move (monotone for any depth).
  const double a_bottom_landing = 0.0;
  std::vector<JumpEvent> events;
  std::vector<LegJump> leg_jumps;  // what the leg model needs of each take-off

  // Velocity changes sign at most once inside the piece (a contact: down, then up).
  auto one_reversal = [](const PolySegment& s) {
    int changes = 0;
    double prev = 0.0;
    for (int i = 1; i < 400; ++i) {
      double z = 0.0, v = 0.0, a = 0.0;
      s.evaluate(s.duration_s * i / 400.0, z, v, a);
      if (prev * v < 0.0) ++changes;
      if (v != 0.0) prev = v;
    }
    return changes <= 1;
  };

  double t = o.initial_rest_s;
  double standing_from = 0.0;
  double v_landing = 0.0;  // touchdown speed of the previous hop (or the fall)
  double z_touch = 0.0;    // z of the previous touchdown
  for (std::size_t k = 0; k < plan.size(); ++k) {
    const Item& it = plan[k];
    const double h = it.h;
    const bool squat = it.type == "squat";
    const bool hops = it.type == "hops";
    const bool drop = it.type == "drop";
    if (drop) {  // step off the box (after climbing onto it), fall to the floor
      if (!on_box) {
        const PolySegment up = PolySegment::hermite(t, 1.2, zb, 0.0, 0.0, z_box, 0.0, 0.0);
        traj.add_vertical(up);
        standing_from = up.end_s();
        t = up.end_s() + o.rest_s;
      }
      JumpEvent fall;
      fall.kind = "fall";
      fall.standing_begin_s = standing_from;
      fall.standing_end_s = t;
      fall.start_s = t;
      const double v0 = 0.3, dip = 0.02;  // leaving the box edge: 2 cm down, 0.3 m/s
      const PolySegment step = PolySegment::hermite(t, 0.15, z_box, 0.0, 0.0, z_box - dip, -v0, -g);
      const double T_fall = (-v0 + std::sqrt(v0 * v0 + 2.0 * g * (o.box_height_m - dip - zf))) / g;
      const PolySegment fall_piece =
          PolySegment::constant_jerk(step.end_s(), T_fall, z_box - dip, -v0, -g, 0.0);
      if (!monotone(step, -1.0) || !(o.box_height_m - dip - zf > 0.0)) {
        return Status::failure("jump: box_height_m = " + fmt(o.box_height_m) +
                               " is too low for a fall with takeoff_height_m = " + fmt(zf));
      }
      traj.add_vertical(step);
      traj.add_vertical(fall_piece);
      fall.takeoff_s = step.end_s();
      fall.lowest_s = fall.takeoff_s;  // no countermovement
      fall.apex_s = fall.takeoff_s;    // falling from the start
      fall.touchdown_s = fall_piece.end_s();
      fall.apex_height_m = -dip;
      fall.takeoff_velocity_mps = -v0;
      events.push_back(fall);
      v_landing = v0 + g * T_fall;
      z_touch = fall_piece.z_end;
      t = fall.touchdown_s;
      on_box = false;
    }
    const bool first_of_bout = it.bout_start && !drop;
    const bool last_of_bout = it.bout_end;
    JumpEvent ev;
    ev.kind = drop ? "drop_jump" : squat ? "squat_jump" : (hops && !it.bout_start ? "hop" : "cmj");
    ev.standing_begin_s = standing_from;
    const double v_to = std::sqrt(2.0 * g * (h - zf));
    const double T_flight = 2.0 * v_to / g;
    std::vector<PolySegment> pieces;
    double T_push = 0.0;
    if (first_of_bout) {
      const double depth = hops ? o.hop_depth_m : D;
      const double bend_s = hops ? 0.5 * o.squat_duration_s : o.squat_duration_s;
      // A squat jump pushes from rest; a hop's small bend scales the bottom acceleration.
      const double a_bottom = squat ? 0.0 : o.bottom_accel_mps2 * depth / D;
      T_push = o.push_duration_s > 0.0 ? o.push_duration_s : 1.78 * (depth + zf) / v_to;
      ev.start_s = t;
      ev.standing_end_s = t;
      const PolySegment down =
          PolySegment::hermite(t, bend_s, zb, 0.0, 0.0, zb - depth, 0.0, a_bottom);
      pieces.push_back(down);
      ev.lowest_s = down.end_s();
      double push_from = down.end_s();
      if (squat) {  // hold the bottom, then push from rest: no countermovement
        pieces.push_back(
            PolySegment::constant_jerk(push_from, o.squat_hold_s, zb - depth, 0.0, 0.0, 0.0));
        push_from += o.squat_hold_s;
        ev.lowest_s = push_from;
      }
      const PolySegment push =
          PolySegment::hermite(push_from, T_push, zb - depth, 0.0, a_bottom, zb + zf, v_to, -g);
      pieces.push_back(push);
      if (!monotone(down, -1.0) || !monotone(push, 1.0)) {
        return Status::failure("jump: squat_depth_m = " + fmt(depth) +
                               ", squat_duration_s = " + fmt(o.squat_duration_s) +
                               ", bottom_accel_mps2 = " + fmt(o.bottom_accel_mps2) +
                               " and push duration " + fmt(T_push) +
                               " s give a countermovement that overshoots; " + "change them");
      }
    } else {  // a hop or the rebound: from the previous touchdown straight into this take-off
      const double contact_s = drop ? o.drop_contact_s : o.hop_contact_s;
      ev.start_s = t;
      ev.standing_begin_s = events.back().standing_begin_s;
      ev.standing_end_s = events.back().standing_end_s;
      // The ground force starts and ends as a spring-mass contact's does (a half sine of the
      // contact's velocity change: slope +-pi^2 dv / (2 T^2) at touchdown and take-off), for a
      // sixth of the contact at each end; a quintic in between. (One quintic with a = -g at both
      // ends let the force creep up from zero, several times slower than a foot lands, and
      // pulled the body down before a take-off slower than the landing.)
      const double dv = v_landing + v_to;
      const double T_edge = contact_s / 6.0;
      const double jerk = kPi * kPi * dv / (2.0 * contact_s * contact_s);
      const PolySegment onset =
          PolySegment::constant_jerk(t, T_edge, z_touch, -v_landing, -g, jerk);
      double z_on = 0.0, v_on = 0.0, a_on = 0.0;
      onset.evaluate(T_edge, z_on, v_on, a_on);
      // the toe-off piece, integrated back from the take-off state (zb + zf, v_to, -g)
      const double a_off = -g + jerk * T_edge;
      const double v_off = v_to + g * T_edge - 0.5 * jerk * T_edge * T_edge;
      const double z_off = zb + zf - v_off * T_edge - 0.5 * a_off * T_edge * T_edge +
                           jerk * T_edge * T_edge * T_edge / 6.0;
      const PolySegment contact = PolySegment::hermite(onset.end_s(), contact_s - 2.0 * T_edge,
                                                       z_on, v_on, a_on, z_off, v_off, a_off);
      const PolySegment toe_off =
          PolySegment::constant_jerk(contact.end_s(), T_edge, z_off, v_off, a_off, -jerk);
      bool pushes = true;  // the ground only pushes: a >= -g throughout
      for (int i = 0; i <= 400 && pushes; ++i) {
        double z = 0.0, v = 0.0, a = 0.0;
        contact.evaluate(contact.duration_s * i / 400.0, z, v, a);
        pushes = a >= -g;
      }
      if (!(v_on < 0.0) || !(v_off > 0.0) || !one_reversal(contact) || !pushes) {
        return Status::failure(std::string("jump: ") +
                               (drop ? "drop_contact_s = " : "hop_contact_s = ") + fmt(contact_s) +
                               " does not give one down-and-up contact with the ground only "
                               "pushing before the " +
                               fmt(h) +
                               " m jump; change it or the heights (a landing much faster than "
                               "the next take-off needs a longer contact)");
      }
      pieces.push_back(onset);
      pieces.push_back(contact);
      pieces.push_back(toe_off);
      // Lowest point of the contact: where v = 0 (bisection on the one reversal, in the middle
      // piece: the onset still goes down, the toe-off already up).
      double lo = 0.0, hi = contact.duration_s;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        double z = 0.0, v = 0.0, a = 0.0;
        contact.evaluate(mid, z, v, a);
        (v < 0.0 ? lo : hi) = mid;
      }
      ev.lowest_s = onset.end_s() + 0.5 * (lo + hi);
      ev.contact_time_s = contact_s;
      events.back().end_s = toe_off.end_s();  // the previous hop (or fall) ends at this take-off
    }
    ev.takeoff_s = pieces.back().end_s();
    const PolySegment flight =
        PolySegment::constant_jerk(ev.takeoff_s, T_flight, zb + zf, v_to, -g, 0.0);
    pieces.push_back(flight);
    ev.touchdown_s = flight.end_s();
    v_landing = v_to;
    z_touch = flight.z_end;

    double z5 = 0.0;
    double A = 0.0;
    double absorb_end = ev.touchdown_s;
    if (last_of_bout) {
      // Impact: acceleration linear from -g to the peak, then linear down until v = 0.
      // Peak proportional to the touchdown speed (a spring-like landing: a_peak = v omega).
      A = o.landing_peak_g * g * v_to / v_ref;
      const double T_rise = o.landing_rise_s;
      const PolySegment rise =
          PolySegment::constant_jerk(ev.touchdown_s, T_rise, z_touch, -v_to, -g, (A + g) / T_rise);
      double z4 = 0.0, v4 = 0.0, a4 = 0.0;
      rise.evaluate(T_rise, z4, v4, a4);
      if (!(v4 < 0.0)) {
        return Status::failure("jump: the landing peak (landing_peak_g = " + fmt(o.landing_peak_g) +
                               ", landing_rise_s = " + fmt(T_rise) + ") stops the fall from " +
                               fmt(h) + " m before the peak; lower either");
      }
      const double T_absorb = -2.0 * v4 / (A + a_bottom_landing);
      const PolySegment absorb = PolySegment::constant_jerk(rise.end_s(), T_absorb, z4, v4, A,
                                                            (a_bottom_landing - A) / T_absorb);
      double v5 = 0.0, a5 = 0.0;
      absorb.evaluate(T_absorb, z5, v5, a5);
      const PolySegment recover =
          PolySegment::hermite(absorb.end_s(), o.recovery_s, z5, 0.0, a5, zb, 0.0, 0.0);
      ev.end_s = recover.end_s();
      absorb_end = absorb.end_s();
      if (z5 >= zb) {
        return Status::failure("jump: the landing from " + fmt(h) +
                               " m with takeoff_height_m = " + fmt(zf) +
                               " does not come down below standing height; lower "
                               "takeoff_height_m or raise the jump height");
      }
      if (!monotone(recover, 1.0)) {
        return Status::failure("jump: recovery_s = " + fmt(o.recovery_s) +
                               " overshoots standing height after landing; shorten it");
      }
      pieces.push_back(rise);
      pieces.push_back(absorb);
      pieces.push_back(recover);
    }
    for (const PolySegment& piece : pieces) traj.add_vertical(piece);

    if (o.lean_deg != 0.0 && first_of_bout && !hops) {
      traj.add_rotation(ev.start_s, o.squat_duration_s, pitch_axis, o.lean_deg * kDegToRad);
      traj.add_rotation(ev.takeoff_s - T_push, T_push, pitch_axis, -o.lean_deg * kDegToRad);
    }
    if (o.landing_lean_deg != 0.0 && last_of_bout) {
      const double t_upright = absorb_end + 0.15;
      traj.add_rotation(ev.touchdown_s, t_upright - ev.touchdown_s, pitch_axis,
                        o.landing_lean_deg * kDegToRad);
      traj.add_rotation(t_upright, ev.end_s - t_upright, pitch_axis,
                        -o.landing_lean_deg * kDegToRad);
    }

    const double tau_apex = v_to / g;
    double z_apex = 0.0, v_apex = 0.0, a_apex = 0.0;
    flight.evaluate(tau_apex, z_apex, v_apex, a_apex);
    ev.apex_s = ev.takeoff_s + tau_apex;
    ev.apex_height_m = z_apex - zb;
    ev.takeoff_velocity_mps = v_to;
    ev.squat_depth_m = first_of_bout ? (hops ? o.hop_depth_m : D) : 0.0;
    ev.landing_depth_m = zb - z5;
    if (drop) {  // the rebound's standing is the one after it, on the floor
      ev.standing_begin_s = ev.end_s;
      ev.standing_end_s = ev.end_s + o.rest_s;
    }
    ev.landing_peak_accel_mps2 = A;
    events.push_back(ev);
    leg_jumps.push_back({ev.takeoff_s, ev.touchdown_s, T_push, first_of_bout, last_of_bout});
    if (last_of_bout) {
      t = ev.end_s + o.rest_s;
      standing_from = ev.end_s;
      if (it.walk_after) {  // walking: forward travel with steps (the overlay), no flight
        constexpr double kWalk_s = 4.0;
        traj.add_move(t, kWalk_s, Vec3d(2.4, 0.0, 0.0));
        walks.push_back({t, t + kWalk_s});
        standing_from = t + kWalk_s;
        t += kWalk_s + o.rest_s;
      }
    } else {
      t = ev.touchdown_s;
    }
  }
  const double duration = traj.activity_end_s() + o.rest_s;
  traj.finalize(kMinRest_s);

  Overlay ov;
  ov.sway = o.sway && (o.sway_m > 0.0 || o.sway_vertical_m > 0.0 || o.sway_angle_deg > 0.0);
  ov.fade_s = std::min(o.sway_fade_s, 0.5 * o.rest_s);
  ov.amp[0] = ov.amp[1] = o.sway_m / std::sqrt(2.0);
  ov.amp[2] = o.sway_vertical_m;
  ov.amp[3] = ov.amp[4] = o.sway_angle_deg * kDegToRad;
  double sum_sq = 0.0;
  for (double f : kSwayHz) sum_sq += 1.0 / (f * f);
  for (int i = 0; i < kSwayTones; ++i) ov.k[i] = (1.0 / kSwayHz[i]) / std::sqrt(0.5 * sum_sq);
  Rng rng(o.seed);
  for (auto& channel : ov.phase) {
    for (double& ph : channel) ph = 2.0 * kPi * rng.uniform();
  }
  ov.walks = walks;
  ov.wobble = o.wobble && o.wobble_mps2 > 0.0;
  ov.wobble_omega = 2.0 * kPi * o.wobble_hz;
  // Amplitude such that the envelope's peak (ramp-in times decay) gives wobble_mps2.
  double envelope_peak = 0.0;
  for (double tau = 0.0; tau < 1.0 / o.wobble_hz + 5.0 * o.wobble_decay_s; tau += 1e-5) {
    envelope_peak = std::max(envelope_peak,
                             minimum_jerk(tau * o.wobble_hz).s * std::exp(-tau / o.wobble_decay_s));
  }
  ov.wobble_amp_m = wobble_factor * o.wobble_mps2 /
                    (ov.wobble_omega * ov.wobble_omega * std::max(envelope_peak, 1e-3));
  ov.lever_m = lever;
  ov.R0T = jt::rotation_sensor_to_global(mount_value).transpose();
  ov.wobble_decay_s = o.wobble_decay_s;
  ov.wobble_dir = Vec3d(0.6, 0.0, 0.8);
  for (const JumpEvent& ev : events) {
    if (!ov.moving.empty() && ev.start_s <= ov.moving.back().end_s) {
      ov.moving.back().end_s = ev.end_s;  // hops: one bout
    } else {
      ov.moving.push_back({ev.start_s, ev.end_s});
    }
    Wobble w;
    w.t0_s = ev.touchdown_s;
    w.ramp_s = 1.0 / o.wobble_hz;
    w.fade_s = std::min(0.2, 0.5 * (ev.end_s - ev.touchdown_s - w.ramp_s));
    w.fade_at_s = ev.end_s - w.fade_s;
    ov.wobbles.push_back(w);
  }
  if (leg) {
    Result<std::unique_ptr<LegMotion>> lm =
        make_leg_motion(o, std::move(traj), duration, std::move(ov), leg_jumps, mount_value);
    if (!lm.ok()) return Status(lm);
    measure_jumps(*lm.value(), g, events);
    lm.value()->set_jumps(std::move(events));
    return std::unique_ptr<Motion>(std::move(lm.value()));
  }
  auto motion = std::make_unique<JumpMotion>(std::move(traj), duration, std::move(ov));
  measure_jumps(*motion, g, events);
  motion->set_jumps(std::move(events));
  return std::unique_ptr<Motion>(std::move(motion));
}

Result<std::unique_ptr<Motion>> make_static_motion(const StaticOptions& o) {
  Status s = check_range("static.duration_s", o.duration_s, 1e-3, 1e7);
  if (!s.ok()) return s;
  Result<Vec4d> q = unit_quat("static.quat", o.quat);
  if (!q.ok()) return Status(q);
  Trajectory traj(q.value());
  traj.finalize(kMinRest_s);
  return std::unique_ptr<Motion>(
      std::make_unique<TrajectoryMotion>("static", std::move(traj), o.duration_s));
}

}  // namespace jt::sim
