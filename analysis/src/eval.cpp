#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/analysis/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/state.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::app {

using namespace jt::state;
using V3 = Vec3<double>;
using Q4 = Vec4<double>;

namespace {

Q4 quat_of(const double q[4]) { return Q4(q[0], q[1], q[2], q[3]); }
V3 v3(const double v[3]) { return V3(v[0], v[1], v[2]); }

/// BROAD's inclination: the tilt part of q_err = q_est (x) q_true^-1 (global frame).
double inclination_rad(const Q4& q_est, const Q4& q_true) {
  const Q4 e = quat_multiply(q_est.normalized(), quat_conjugate(q_true.normalized()));
  return 2.0 * std::acos(std::min(1.0, std::sqrt(e(0) * e(0) + e(3) * e(3))));
}

double yaw_of(const Q4& q) { return quat_to_euler_zyx(q)(0); }

}  // namespace

bool truth_fields_include_at_rest(const std::optional<std::string>& truth_fields) {
  return !truth_fields || truth_fields->find("at_rest") != std::string::npos;
}

std::vector<std::pair<size_t, size_t>> match_by_time(
    const std::vector<TruthSample>& truth, const std::vector<rec::EstimateRow>& estimates) {
  std::vector<std::pair<size_t, size_t>> pairs;
  if (truth.size() < 2 || estimates.empty()) return pairs;
  std::vector<std::int64_t> periods;
  for (size_t i = 1; i < std::min<size_t>(truth.size(), 1001); ++i)
    periods.push_back(truth[i].time_ns - truth[i - 1].time_ns);
  std::nth_element(periods.begin(), periods.begin() + static_cast<long>(periods.size() / 2),
                   periods.end());
  const std::int64_t tolerance_ns = std::max<std::int64_t>(1, periods[periods.size() / 2] / 2);
  size_t t = 0;
  for (size_t e = 0; e < estimates.size(); ++e) {  // both in time order
    const std::int64_t te = estimates[e].time_ns;
    while (t + 1 < truth.size() &&
           std::llabs(truth[t + 1].time_ns - te) <= std::llabs(truth[t].time_ns - te))
      ++t;
    if (std::llabs(truth[t].time_ns - te) <= tolerance_ns) pairs.emplace_back(e, t);
  }
  return pairs;
}

namespace {
bool finite_quat(const TruthSample& s) {
  return std::isfinite(s.quat[0]) && std::isfinite(s.quat[1]) && std::isfinite(s.quat[2]) &&
         std::isfinite(s.quat[3]);
}
bool finite3(const double v[3]) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

Result<EvalResult> evaluate(const std::vector<TruthSample>& truth,
                            const std::vector<rec::EstimateRow>& estimates,
                            const std::optional<SensorErrors>& true_errors, Alignment alignment) {
  return evaluate(truth, estimates, true_errors, EvalOptions{alignment, true});
}

Result<EvalResult> evaluate(const std::vector<TruthSample>& truth,
                            const std::vector<rec::EstimateRow>& estimates,
                            const std::optional<SensorErrors>& true_errors,
                            const EvalOptions& options) {
  if (truth.size() < 2)
    return Status::failure(
        "the recording has no ground truth (table truth is empty): eval needs a simulated or "
        "imported recording with truth");
  if (estimates.empty())
    return Status::failure(
        "the recording has no estimates (table estimate is empty): run `jumptrack filter IN.db -o "
        "OUT.db` first and evaluate OUT.db");
  const std::vector<std::pair<size_t, size_t>> pairs = match_by_time(truth, estimates);
  if (pairs.empty())
    return Status::failure(
        "no estimate lies within half a truth period of a truth sample: are the estimates from "
        "this recording?");

  // Alignment: heading (rotation about global z) at the first pair with a truth orientation,
  // position at the first pair with a truth position (imported truth has NaN gaps).
  Q4 q_align = quat_identity<double>();
  V3 p_est0 = V3::Zero(), p_true0 = V3::Zero();
  EvalResult r;
  if (options.alignment == Alignment::kFirst) {
    for (const auto& [ei, ti] : pairs) {
      if (!finite_quat(truth[ti])) continue;
      const double dyaw =
          yaw_of(quat_of(truth[ti].quat)) - yaw_of(quat_of(estimates[ei].state + kQuat.offset));
      q_align = Q4(std::cos(dyaw / 2), 0, 0, std::sin(dyaw / 2));
      r.heading_aligned = true;
      break;
    }
    for (const auto& [ei, ti] : pairs) {
      if (!finite3(truth[ti].pos_global_m)) continue;
      p_est0 = v3(estimates[ei].state + kPos.offset);
      p_true0 = v3(truth[ti].pos_global_m);
      break;
    }
  }
  const Mat3<double> R_align = rotation_sensor_to_global(q_align);
  auto p_est_of = [&](size_t ei) {
    return V3(R_align * (v3(estimates[ei].state + kPos.offset) - p_est0) + p_true0);
  };

  double s_att = 0, s_inc = 0, s_pos = 0, s_vel = 0;
  bool in_rest = false;
  RestError current{};
  double rest_sum = 0;
  size_t rest_n = 0;
  RestAgreement& ag = r.rest_agreement;
  const double t_origin = static_cast<double>(truth.front().time_ns) * 1e-9;
  auto close_rest = [&] {
    current.position_error_m = rest_n > 0 ? rest_sum / static_cast<double>(rest_n) : kNaN;
    r.rests.push_back(current);
  };
  for (const auto& [ei, ti] : pairs) {
    const auto& e = estimates[ei];
    const auto& tr = truth[ti];
    if (finite_quat(tr)) {
      const Q4 q_est = quat_multiply(q_align, quat_of(e.state + kQuat.offset));
      const Q4 q_true = quat_of(tr.quat);
      const double att = quat_angle_between(q_est, q_true);
      const double inc = inclination_rad(q_est, q_true);
      s_att += att * att;
      s_inc += inc * inc;
      r.orientation_max_deg = std::max(r.orientation_max_deg, att * kRadToDeg);
      r.inclination_max_deg = std::max(r.inclination_max_deg, inc * kRadToDeg);
      ++r.orientation_samples;
    }
    double pos = kNaN;
    if (finite3(tr.pos_global_m)) {
      pos = (p_est_of(ei) - v3(tr.pos_global_m)).norm();
      s_pos += pos * pos;
      r.position_max_m = std::max(r.position_max_m, pos);
      r.position_final_m = pos;
      ++r.position_samples;
    }
    if (finite3(tr.vel_global_mps)) {
      const V3 v_est = R_align * v3(e.state + kVel.offset);
      const double vel = (v_est - v3(tr.vel_global_mps)).norm();
      s_vel += vel * vel;
      r.velocity_max_mps = std::max(r.velocity_max_mps, vel);
      ++r.velocity_samples;
    }
    if (!options.truth_has_at_rest) continue;
    ++ag.samples;
    if (tr.at_rest)
      (e.zero_velocity ? ag.true_positive : ag.false_negative) += 1;
    else
      (e.zero_velocity ? ag.false_positive : ag.true_negative) += 1;
    const double time_s = static_cast<double>(tr.time_ns) * 1e-9 - t_origin;
    if (tr.at_rest && !in_rest) {
      in_rest = true;
      current = {time_s, time_s, 0};
      rest_sum = 0;
      rest_n = 0;
    }
    if (tr.at_rest) {
      current.end_s = time_s;
      if (std::isfinite(pos)) {
        rest_sum += pos;
        ++rest_n;
      }
    }
    if (!tr.at_rest && in_rest) {
      in_rest = false;
      close_rest();
    }
  }
  if (in_rest) close_rest();

  // Heights of each movement above the mean height of the rest before it, estimated and true.
  if (options.truth_has_at_rest) {
    double rest_z_est = 0, rest_z_true = 0;
    size_t rest_count = 0;
    bool moving = false, seen_rest = false;
    MovementHeight m{};
    double peak_est = 0, peak_true = 0;
    for (const auto& [ei, ti] : pairs) {
      const auto& tr = truth[ti];
      if (!finite3(tr.pos_global_m)) continue;
      const double z_est = p_est_of(ei)(2);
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
        rest_z_est = (rest_z_est * static_cast<double>(rest_count) + z_est) /
                     static_cast<double>(rest_count + 1);
        rest_z_true = (rest_z_true * static_cast<double>(rest_count) + z_true) /
                      static_cast<double>(rest_count + 1);
        ++rest_count;
        seen_rest = true;
      } else if (seen_rest) {
        if (!moving) {
          moving = true;
          m = MovementHeight{};
          m.start_s = time_s;
          peak_est = z_est;
          peak_true = z_true;
        }
        peak_est = std::max(peak_est, z_est);
        peak_true = std::max(peak_true, z_true);
      }
    }
  }
  r.matched = pairs.size();
  auto rms = [](double sum, size_t n) {
    return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : kNaN;
  };
  r.orientation_rms_deg = rms(s_att, r.orientation_samples) * kRadToDeg;
  r.inclination_rms_deg = rms(s_inc, r.orientation_samples) * kRadToDeg;
  r.position_rms_m = rms(s_pos, r.position_samples);
  r.velocity_rms_mps = rms(s_vel, r.velocity_samples);
  if (r.orientation_samples == 0) r.orientation_max_deg = r.inclination_max_deg = kNaN;
  if (r.position_samples == 0) r.position_max_m = r.position_final_m = kNaN;
  if (r.velocity_samples == 0) r.velocity_max_mps = kNaN;
  if (ag.samples > 0) {
    const auto d = [](size_t a, size_t b) {
      return b > 0 ? static_cast<double>(a) / static_cast<double>(b) : kNaN;
    };
    ag.precision = d(ag.true_positive, ag.true_positive + ag.false_positive);
    ag.recall = d(ag.true_positive, ag.true_positive + ag.false_negative);
    ag.f1 = d(2 * ag.true_positive, 2 * ag.true_positive + ag.false_positive + ag.false_negative);
    ag.agreement = d(ag.true_positive + ag.true_negative, ag.samples);
  }

  if (true_errors) {
    const auto& last = estimates.back();
    const char* axes = "xyz";
    for (int i = 0; i < 3; ++i) {
      const std::string a(1, axes[i]);
      r.sensor_errors.push_back({"bias_accel_" + a + "_mps2", last.state[kBiasAccel.offset + i],
                                 true_errors->bias_accel_mps2[i], 0});
      r.sensor_errors.push_back({"bias_rate_" + a + "_radps", last.state[kBiasRate.offset + i],
                                 true_errors->bias_rate_radps[i], 0});
      r.sensor_errors.push_back(
          {"scale_accel_" + a, last.state[kScaleAccel.offset + i], true_errors->scale_accel[i], 0});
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

namespace {
void agreement_json(json::Writer& w, const RestAgreement& a) {
  if (a.samples == 0) {
    w.null();
    return;
  }
  w.begin_object()
      .member("samples", a.samples)
      .member("true_positive", a.true_positive)
      .member("false_positive", a.false_positive)
      .member("false_negative", a.false_negative)
      .member("true_negative", a.true_negative)
      .member("precision", a.precision)
      .member("recall", a.recall)
      .member("f1", a.f1)
      .member("agreement", a.agreement)
      .end_object();
}

/// A table cell: the number, or n/a where it was not measured (NaN).
std::string cell(double v, int width = 11, int decimals = 4) {
  char b[48];
  if (std::isfinite(v))
    std::snprintf(b, sizeof b, "%*.*f", width, decimals, v);
  else
    std::snprintf(b, sizeof b, "%*s", width, "n/a");
  return b;
}
}  // namespace

std::string eval_to_json(const EvalResult& r, const std::optional<EvalResult>& smoothed,
                         const std::string& extra_json) {
  json::Writer w;
  w.begin_object();
  w.member("matched_samples", r.matched);
  w.member("orientation_samples", r.orientation_samples);
  w.member("position_samples", r.position_samples);
  w.member("velocity_samples", r.velocity_samples);
  w.member("heading_aligned", r.heading_aligned);
  w.member("orientation_rms_deg", r.orientation_rms_deg);
  w.member("orientation_max_deg", r.orientation_max_deg);
  w.member("inclination_rms_deg", r.inclination_rms_deg);
  w.member("inclination_max_deg", r.inclination_max_deg);
  w.member("position_rms_m", r.position_rms_m);
  w.member("position_max_m", r.position_max_m);
  w.member("position_final_m", r.position_final_m);
  w.member("velocity_rms_mps", r.velocity_rms_mps);
  w.member("velocity_max_mps", r.velocity_max_mps);
  w.key("rest_agreement");
  agreement_json(w, r.rest_agreement);
  w.key("rests").begin_array();
  for (const auto& rest : r.rests)
    w.begin_object()
        .member("start_s", rest.start_s)
        .member("end_s", rest.end_s)
        .member("position_error_m", rest.position_error_m)
        .end_object();
  w.end_array();
  w.key("movements").begin_array();
  for (const auto& m : r.movements)
    w.begin_object()
        .member("start_s", m.start_s)
        .member("end_s", m.end_s)
        .member("true_height_m", m.true_height_m)
        .member("estimated_height_m", m.estimated_height_m)
        .member("error_m", m.error_m)
        .end_object();
  w.end_array();
  w.key("sensor_errors").begin_object();
  for (const auto& e : r.sensor_errors)
    w.key(e.name)
        .begin_object()
        .member("estimate", e.estimate)
        .member("truth", e.truth)
        .member("error", e.error)
        .end_object();
  w.end_object();
  if (smoothed) w.key("smoothed").raw(eval_to_json(*smoothed));
  w.raw_members(extra_json);
  w.end_object();
  return w.str();
}

std::string eval_to_table(const EvalResult& r, const std::optional<EvalResult>& smoothed) {
  char b[256];
  std::string out;
  const EvalResult& s = smoothed ? *smoothed : r;
  auto line = [&](const char* name, double f_rms, double f_max, double s_rms, double s_max) {
    std::snprintf(b, sizeof b, "%-26s", name);
    out += b + cell(f_rms, 12) + cell(f_max, 12);
    if (smoothed) out += cell(s_rms, 12) + cell(s_max, 12);
    out += "\n";
  };
  if (smoothed)
    std::snprintf(b, sizeof b, "%-26s %11s %11s %11s %11s\n", "metric", "filt. RMS", "filt. max",
                  "smooth RMS", "smooth max");
  else
    std::snprintf(b, sizeof b, "%-26s %11s %11s\n", "metric", "RMS", "max");
  out += b;
  line("orientation error (deg)", r.orientation_rms_deg, r.orientation_max_deg,
       s.orientation_rms_deg, s.orientation_max_deg);
  line("inclination error (deg)", r.inclination_rms_deg, r.inclination_max_deg,
       s.inclination_rms_deg, s.inclination_max_deg);
  line("position error (m)", r.position_rms_m, r.position_max_m, s.position_rms_m,
       s.position_max_m);
  line("velocity error (m/s)", r.velocity_rms_mps, r.velocity_max_mps, s.velocity_rms_mps,
       s.velocity_max_mps);
  std::snprintf(b, sizeof b, "%-26s", "final position error (m)");
  out += b + cell(r.position_final_m, 12) +
         (smoothed ? std::string(12, ' ') + cell(s.position_final_m, 12) : "") + "\n";
  if (r.matched != r.orientation_samples || r.matched != r.position_samples ||
      r.matched != r.velocity_samples) {
    std::snprintf(b, sizeof b,
                  "matched samples %zu; with truth orientation %zu, position %zu, velocity %zu "
                  "(n/a: not in the truth)\n",
                  r.matched, r.orientation_samples, r.position_samples, r.velocity_samples);
    out += b;
  }
  if (r.position_samples > 0 && !r.heading_aligned)
    out +=
        "position errors without heading alignment (the truth has no orientation; see the dataset "
        "metrics)\n";
  const RestAgreement& a = r.rest_agreement;
  if (a.samples > 0) {
    std::snprintf(b, sizeof b,
                  "rest detector vs truth.at_rest (%zu samples): precision %s, recall %s, F1 %s, "
                  "agreement %s\n",
                  a.samples, cell(a.precision, 0, 3).c_str(), cell(a.recall, 0, 3).c_str(),
                  cell(a.f1, 0, 3).c_str(), cell(a.agreement, 0, 3).c_str());
    out += b;
  }
  // Foot-mounted trials have one rest per step: list them in JSON only.
  constexpr size_t kMaxListed = 20;
  if (!r.rests.empty() && r.rests.size() > kMaxListed) {
    std::snprintf(b, sizeof b,
                  "%zu rest phases and %zu movements in the truth (listed in --json)\n",
                  r.rests.size(), r.movements.size());
    out += b;
  }
  if (!r.rests.empty() && r.rests.size() <= kMaxListed) {
    out += smoothed ? "position error at each rest (mean over the rest), filtered / smoothed:\n"
                    : "position error at each rest (mean over the rest):\n";
    for (size_t i = 0; i < r.rests.size(); ++i) {
      const auto& rest = r.rests[i];
      std::snprintf(b, sizeof b, "  %8.2f - %8.2f s ", rest.start_s, rest.end_s);
      out += b + cell(rest.position_error_m) + " m";
      if (smoothed && i < s.rests.size()) out += " " + cell(s.rests[i].position_error_m) + " m";
      out += "\n";
    }
  }
  if (!r.movements.empty() && r.movements.size() <= kMaxListed) {
    out += smoothed
               ? "highest point of each movement above the rest before it (m): true, filtered, "
                 "smoothed\n"
               : "highest point of each movement above the rest before it (m): true, estimated\n";
    for (size_t i = 0; i < r.movements.size(); ++i) {
      const auto& m = r.movements[i];
      if (smoothed && i < s.movements.size())
        std::snprintf(b, sizeof b, "  %8.2f - %8.2f s  %8.4f  %8.4f  %8.4f\n", m.start_s, m.end_s,
                      m.true_height_m, m.estimated_height_m, s.movements[i].estimated_height_m);
      else
        std::snprintf(b, sizeof b, "  %8.2f - %8.2f s  %8.4f  %8.4f\n", m.start_s, m.end_s,
                      m.true_height_m, m.estimated_height_m);
      out += b;
    }
  }
  if (!r.sensor_errors.empty()) {
    std::snprintf(b, sizeof b, "%-26s %11s %11s %11s\n", "sensor error (filtered)", "estimate",
                  "truth", "error");
    out += b;
    for (const auto& e : r.sensor_errors) {
      std::snprintf(b, sizeof b, "%-26s %11.5f %11.5f %11.5f\n", e.name.c_str(), e.estimate,
                    e.truth, e.error);
      out += b;
    }
  }
  return out;
}

}  // namespace jt::app
