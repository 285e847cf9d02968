#include "jumptrack/app/eval.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/state.hpp"

namespace jt::app {

using namespace jt::state;
using V3 = Vec3<double>;
using Q4 = Vec4<double>;

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

Q4 quat_of(const double q[4]) { return Q4(q[0], q[1], q[2], q[3]); }
V3 v3(const double v[3]) { return V3(v[0], v[1], v[2]); }

/// BROAD's inclination: the tilt part of q_err = q_est (x) q_true^-1 (global frame).
double inclination_rad(const Q4& q_est, const Q4& q_true) {
  const Q4 e = quat_multiply(q_est.normalized(), quat_conjugate(q_true.normalized()));
  return 2.0 * std::acos(std::min(1.0, std::sqrt(e(0) * e(0) + e(3) * e(3))));
}

double yaw_of(const Q4& q) { return quat_to_euler_zyx(q)(0); }

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}

}  // namespace

Result<EvalResult> evaluate(const std::vector<TruthSample>& truth,
                            const std::vector<rec::EstimateRow>& estimates,
                            const std::optional<SensorErrors>& true_errors, Alignment alignment) {
  if (truth.size() < 2) return Error{"the recording has no ground truth (table truth is empty): eval needs a simulated or imported recording with truth"};
  if (estimates.empty()) return Error{"the recording has no estimates (table estimate is empty): run `jumptrack filter IN.db -o OUT.db` first and evaluate OUT.db"};
  std::vector<std::int64_t> periods;
  for (size_t i = 1; i < std::min<size_t>(truth.size(), 1001); ++i) periods.push_back(truth[i].time_ns - truth[i - 1].time_ns);
  std::nth_element(periods.begin(), periods.begin() + static_cast<long>(periods.size() / 2), periods.end());
  const std::int64_t tolerance_ns = std::max<std::int64_t>(1, periods[periods.size() / 2] / 2);

  // Pair estimates with truth (both in time order).
  std::vector<std::pair<size_t, size_t>> pairs;
  size_t t = 0;
  for (size_t e = 0; e < estimates.size(); ++e) {
    const std::int64_t te = estimates[e].time_ns;
    while (t + 1 < truth.size() && std::llabs(truth[t + 1].time_ns - te) <= std::llabs(truth[t].time_ns - te)) ++t;
    if (std::llabs(truth[t].time_ns - te) <= tolerance_ns) pairs.emplace_back(e, t);
  }
  if (pairs.empty()) return Error{"no estimate lies within " + std::to_string(tolerance_ns) + " ns of a truth sample: are the estimates from this recording?"};

  // Alignment at the first matched pair: heading (rotation about global z) and position.
  Q4 q_align = quat_identity<double>();
  V3 p_est0 = V3::Zero(), p_true0 = V3::Zero();
  if (alignment == Alignment::kFirst) {
    const auto& e0 = estimates[pairs.front().first];
    const auto& t0 = truth[pairs.front().second];
    const double dyaw = yaw_of(quat_of(t0.quat)) - yaw_of(quat_of(e0.state + kQuat.offset));
    q_align = Q4(std::cos(dyaw / 2), 0, 0, std::sin(dyaw / 2));
    p_est0 = v3(e0.state + kPos.offset);
    p_true0 = v3(t0.pos_global_m);
  }
  const Mat3<double> R_align = rotation_sensor_to_global(q_align);

  EvalResult r;
  double s_att = 0, s_inc = 0, s_pos = 0, s_vel = 0;
  bool in_rest = false;
  RestError current{};
  double rest_sum = 0;
  size_t rest_n = 0;
  const double t_origin = static_cast<double>(truth.front().time_ns) * 1e-9;
  for (const auto& [ei, ti] : pairs) {
    const auto& e = estimates[ei];
    const auto& tr = truth[ti];
    const Q4 q_est = quat_multiply(q_align, quat_of(e.state + kQuat.offset));
    const Q4 q_true = quat_of(tr.quat);
    const double att = quat_angle_between(q_est, q_true);
    const double inc = inclination_rad(q_est, q_true);
    const V3 p_est = R_align * (v3(e.state + kPos.offset) - p_est0) + p_true0;
    const V3 v_est = R_align * v3(e.state + kVel.offset);
    const double pos = (p_est - v3(tr.pos_global_m)).norm();
    const double vel = (v_est - v3(tr.vel_global_mps)).norm();
    s_att += att * att; s_inc += inc * inc; s_pos += pos * pos; s_vel += vel * vel;
    r.orientation_max_deg = std::max(r.orientation_max_deg, att * kRadToDeg);
    r.inclination_max_deg = std::max(r.inclination_max_deg, inc * kRadToDeg);
    r.position_max_m = std::max(r.position_max_m, pos);
    r.velocity_max_mps = std::max(r.velocity_max_mps, vel);
    r.position_final_m = pos;
    const double time_s = static_cast<double>(tr.time_ns) * 1e-9 - t_origin;
    if (tr.at_rest && !in_rest) { in_rest = true; current = {time_s, time_s, 0}; rest_sum = 0; rest_n = 0; }
    if (tr.at_rest) { current.end_s = time_s; rest_sum += pos; ++rest_n; }
    if (!tr.at_rest && in_rest) {
      in_rest = false;
      current.position_error_m = rest_sum / static_cast<double>(rest_n);
      r.rests.push_back(current);
    }
  }
  if (in_rest && rest_n > 0) { current.position_error_m = rest_sum / static_cast<double>(rest_n); r.rests.push_back(current); }

  // Heights of each movement above the mean height of the rest before it, estimated and true.
  {
    double rest_z_est = 0, rest_z_true = 0;
    size_t rest_count = 0;
    bool moving = false, seen_rest = false;
    MovementHeight m{};
    double peak_est = 0, peak_true = 0;
    for (const auto& [ei, ti] : pairs) {
      const auto& tr = truth[ti];
      const double z_est = (R_align * (v3(estimates[ei].state + kPos.offset) - p_est0) + p_true0)(2);
      const double z_true = tr.pos_global_m[2];
      const double time_s = static_cast<double>(tr.time_ns) * 1e-9 - t_origin;
      if (tr.at_rest) {
        if (moving) {  // movement ends
          m.end_s = time_s;
          m.estimated_height_m = peak_est - rest_z_est;
          m.true_height_m = peak_true - rest_z_true;
          m.error_m = m.estimated_height_m - m.true_height_m;
          r.movements.push_back(m);
          moving = false;
          rest_count = 0;
          rest_z_est = rest_z_true = 0;
        }
        rest_z_est = (rest_z_est * static_cast<double>(rest_count) + z_est) / static_cast<double>(rest_count + 1);
        rest_z_true = (rest_z_true * static_cast<double>(rest_count) + z_true) / static_cast<double>(rest_count + 1);
        ++rest_count;
        seen_rest = true;
      } else if (seen_rest) {
        if (!moving) { moving = true; m = MovementHeight{}; m.start_s = time_s; peak_est = z_est; peak_true = z_true; }
        peak_est = std::max(peak_est, z_est);
        peak_true = std::max(peak_true, z_true);
      }
    }
  }
  const double n = static_cast<double>(pairs.size());
  r.matched = pairs.size();
  r.orientation_rms_deg = std::sqrt(s_att / n) * kRadToDeg;
  r.inclination_rms_deg = std::sqrt(s_inc / n) * kRadToDeg;
  r.position_rms_m = std::sqrt(s_pos / n);
  r.velocity_rms_mps = std::sqrt(s_vel / n);

  if (true_errors) {
    const auto& last = estimates.back();
    const char* axes = "xyz";
    for (int i = 0; i < 3; ++i) {
      const std::string a(1, axes[i]);
      r.sensor_errors.push_back({"bias_accel_" + a + "_mps2", last.state[kBiasAccel.offset + i],
                                 true_errors->bias_accel_mps2[i], 0});
      r.sensor_errors.push_back({"bias_rate_" + a + "_radps", last.state[kBiasRate.offset + i],
                                 true_errors->bias_rate_radps[i], 0});
      r.sensor_errors.push_back({"scale_accel_" + a, last.state[kScaleAccel.offset + i],
                                 true_errors->scale_accel[i], 0});
    }
    for (auto& s : r.sensor_errors) s.error = s.estimate - s.truth;
  }
  return r;
}

std::vector<rec::EstimateRow> merge_smoothed(const std::vector<rec::EstimateRow>& estimates,
                                             const std::vector<rec::SmoothedRow>& smoothed) {
  std::vector<rec::EstimateRow> out = estimates;
  size_t e = 0;
  for (const auto& s : smoothed) {  // both in time order
    while (e < out.size() && out[e].time_ns < s.row.time_ns) ++e;
    if (e < out.size() && out[e].time_ns == s.row.time_ns) {
      const bool zv = out[e].zero_velocity;
      const std::uint32_t status = out[e].status;
      out[e] = s.row;
      out[e].zero_velocity = zv;
      out[e].status = status;
    }
  }
  return out;
}

std::string eval_to_json(const EvalResult& r, const std::optional<EvalResult>& smoothed) {
  std::string j = "{";
  auto kv = [&j](const std::string& k, const std::string& v) {
    if (j.size() > 1) j += ", ";
    j += "\"" + k + "\": " + v;
  };
  kv("matched_samples", std::to_string(r.matched));
  kv("orientation_rms_deg", num(r.orientation_rms_deg));
  kv("orientation_max_deg", num(r.orientation_max_deg));
  kv("inclination_rms_deg", num(r.inclination_rms_deg));
  kv("inclination_max_deg", num(r.inclination_max_deg));
  kv("position_rms_m", num(r.position_rms_m));
  kv("position_max_m", num(r.position_max_m));
  kv("position_final_m", num(r.position_final_m));
  kv("velocity_rms_mps", num(r.velocity_rms_mps));
  kv("velocity_max_mps", num(r.velocity_max_mps));
  std::string rests = "[";
  for (size_t i = 0; i < r.rests.size(); ++i) {
    if (i) rests += ", ";
    rests += "{\"start_s\": " + num(r.rests[i].start_s) + ", \"end_s\": " + num(r.rests[i].end_s) +
             ", \"position_error_m\": " + num(r.rests[i].position_error_m) + "}";
  }
  kv("rests", rests + "]");
  std::string mv = "[";
  for (size_t i = 0; i < r.movements.size(); ++i) {
    const auto& m = r.movements[i];
    if (i) mv += ", ";
    mv += "{\"start_s\": " + num(m.start_s) + ", \"end_s\": " + num(m.end_s) + ", \"true_height_m\": " +
          num(m.true_height_m) + ", \"estimated_height_m\": " + num(m.estimated_height_m) +
          ", \"error_m\": " + num(m.error_m) + "}";
  }
  kv("movements", mv + "]");
  std::string se = "{";
  for (size_t i = 0; i < r.sensor_errors.size(); ++i) {
    const auto& s = r.sensor_errors[i];
    if (i) se += ", ";
    se += "\"" + s.name + "\": {\"estimate\": " + num(s.estimate) + ", \"truth\": " + num(s.truth) +
          ", \"error\": " + num(s.error) + "}";
  }
  kv("sensor_errors", se + "}");
  if (smoothed) {
    std::string sj = eval_to_json(*smoothed);
    kv("smoothed", sj);
  }
  return j + "}";
}

std::string eval_to_table(const EvalResult& r, const std::optional<EvalResult>& smoothed) {
  char b[256];
  std::string out;
  const EvalResult& s = smoothed ? *smoothed : r;
  auto line = [&](const char* name, double f_rms, double f_max, double s_rms, double s_max) {
    if (smoothed)
      std::snprintf(b, sizeof b, "%-26s %11.4f %11.4f %11.4f %11.4f\n", name, f_rms, f_max, s_rms, s_max);
    else
      std::snprintf(b, sizeof b, "%-26s %11.4f %11.4f\n", name, f_rms, f_max);
    out += b;
  };
  if (smoothed)
    std::snprintf(b, sizeof b, "%-26s %11s %11s %11s %11s\n", "metric", "filt. RMS", "filt. max", "smooth RMS", "smooth max");
  else
    std::snprintf(b, sizeof b, "%-26s %11s %11s\n", "metric", "RMS", "max");
  out += b;
  line("orientation error (deg)", r.orientation_rms_deg, r.orientation_max_deg, s.orientation_rms_deg, s.orientation_max_deg);
  line("inclination error (deg)", r.inclination_rms_deg, r.inclination_max_deg, s.inclination_rms_deg, s.inclination_max_deg);
  line("position error (m)", r.position_rms_m, r.position_max_m, s.position_rms_m, s.position_max_m);
  line("velocity error (m/s)", r.velocity_rms_mps, r.velocity_max_mps, s.velocity_rms_mps, s.velocity_max_mps);
  std::snprintf(b, sizeof b, smoothed ? "%-26s %11.4f %23.4f\n" : "%-26s %11.4f\n", "final position error (m)",
                r.position_final_m, s.position_final_m);
  out += b;
  if (!r.rests.empty()) {
    out += smoothed ? "position error at each rest (mean over the rest), filtered / smoothed:\n"
                    : "position error at each rest (mean over the rest):\n";
    for (size_t i = 0; i < r.rests.size(); ++i) {
      const auto& rest = r.rests[i];
      if (smoothed && i < s.rests.size())
        std::snprintf(b, sizeof b, "  %8.2f - %8.2f s  %10.4f m  %10.4f m\n", rest.start_s, rest.end_s,
                      rest.position_error_m, s.rests[i].position_error_m);
      else
        std::snprintf(b, sizeof b, "  %8.2f - %8.2f s  %10.4f m\n", rest.start_s, rest.end_s, rest.position_error_m);
      out += b;
    }
  }
  if (!r.movements.empty()) {
    out += smoothed ? "highest point of each movement above the rest before it (m): true, filtered, smoothed\n"
                    : "highest point of each movement above the rest before it (m): true, estimated\n";
    for (size_t i = 0; i < r.movements.size(); ++i) {
      const auto& m = r.movements[i];
      if (smoothed && i < s.movements.size())
        std::snprintf(b, sizeof b, "  %8.2f - %8.2f s  %8.4f  %8.4f  %8.4f\n", m.start_s, m.end_s, m.true_height_m,
                      m.estimated_height_m, s.movements[i].estimated_height_m);
      else
        std::snprintf(b, sizeof b, "  %8.2f - %8.2f s  %8.4f  %8.4f\n", m.start_s, m.end_s, m.true_height_m,
                      m.estimated_height_m);
      out += b;
    }
  }
  if (!r.sensor_errors.empty()) {
    std::snprintf(b, sizeof b, "%-26s %11s %11s %11s\n", "sensor error (filtered)", "estimate", "truth", "error");
    out += b;
    for (const auto& e : r.sensor_errors) {
      std::snprintf(b, sizeof b, "%-26s %11.5f %11.5f %11.5f\n", e.name.c_str(), e.estimate, e.truth, e.error);
      out += b;
    }
  }
  return out;
}

}  // namespace jt::app
