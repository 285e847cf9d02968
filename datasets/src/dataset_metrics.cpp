#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/core/state.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::app {

namespace {

bool finite(const P3& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}
bool finite(const Q4d& q) {
  return std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3]);
}

Q4d normalized(const Q4d& q) {
  const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

Q4d multiply(const Q4d& a, const Q4d& b) {  // Hamilton product, (w, x, y, z)
  return {a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
          a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
          a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
          a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]};
}

Q4d about_z(double angle_rad) { return {std::cos(angle_rad / 2), 0, 0, std::sin(angle_rad / 2)}; }

/// Signed heading of q_err, in (-pi, pi]: the rotation about z that BROAD's heading measures.
double signed_heading_rad(const Q4d& e) {
  const double s = e[0] < 0 ? -1.0 : 1.0;  // q and -q are the same rotation
  double h = 2.0 * std::atan2(s * e[3], s * e[0]);
  if (h > kPi) h -= 2 * kPi;
  return h;
}

P3 rotate_z(const P3& p, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]};
}

}  // namespace

PyshoeArmse pyshoe_armse_2d(const std::vector<P3>& est_m, const std::vector<P3>& truth_m,
                            bool mirror_estimate_y, double align_distance_m,
                            std::size_t fallback_index) {
  PyshoeArmse r;
  const std::size_t n = std::min(est_m.size(), truth_m.size());
  if (n == 0) return r;
  std::vector<P3> e(n), t(n);
  for (std::size_t k = 0; k < n; ++k) {  // 1. relative to the first positions
    for (int i = 0; i < 3; ++i) {
      const std::size_t a = static_cast<std::size_t>(i);
      e[k][a] = est_m[k][a] - est_m[0][a];
      t[k][a] = truth_m[k][a] - truth_m[0][a];
    }
    if (mirror_estimate_y) e[k][1] = -e[k][1];
  }
  // 2. the first sample 0.8 m (horizontally) from the estimate's start
  r.align_index = std::min(fallback_index, n - 1);
  for (std::size_t k = 0; k < n; ++k) {
    if (std::hypot(e[k][0], e[k][1]) >= align_distance_m) {
      r.align_index = k;
      break;
    }
  }
  const P3& ev = e[r.align_index];
  const P3& tv = t[r.align_index];
  r.rotation_rad = std::atan2(ev[0] * tv[1] - ev[1] * tv[0], ev[0] * tv[0] + ev[1] * tv[1]);
  // 3. mean over samples of the RMS over x and y
  double sum = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const P3 p = rotate_z(e[k], r.rotation_rad);
    const double dx = p[0] - t[k][0], dy = p[1] - t[k][1];
    sum += std::sqrt((dx * dx + dy * dy) / 2.0);
  }
  r.samples = n;
  r.armse_m = sum / static_cast<double>(n);
  return r;
}

LoopClosure loop_closure(const std::vector<P3>& est_m) {
  LoopClosure r;
  if (est_m.empty()) return r;
  const P3& a = est_m.front();
  const P3& b = est_m.back();
  const double dx = b[0] - a[0], dy = b[1] - a[1], dz = b[2] - a[2];
  r.horizontal_m = std::hypot(dx, dy);
  r.vertical_m = dz;
  r.displacement_m = std::sqrt(dx * dx + dy * dy + dz * dz);
  return r;
}

Q4d broad_error_quat(const Q4d& q_est, const Q4d& q_opt) {
  const Q4d o = normalized(q_opt);
  return multiply(normalized(q_est), Q4d{o[0], -o[1], -o[2], -o[3]});
}
double broad_total_rad(const Q4d& e) { return 2.0 * std::acos(std::min(1.0, std::fabs(e[0]))); }
double broad_heading_rad(const Q4d& e) { return 2.0 * std::atan(std::fabs(e[3] / e[0])); }
double broad_inclination_rad(const Q4d& e) {
  return 2.0 * std::acos(std::min(1.0, std::sqrt(e[0] * e[0] + e[3] * e[3])));
}

BroadErrors broad_errors(const std::vector<BroadSample>& samples) {
  BroadErrors r;
  // The first rest phase: the alignment interval.
  std::size_t first_end = 0;
  while (first_end < samples.size() && !samples[first_end].moving) ++first_end;
  double s_sin = 0, s_cos = 0;
  P3 mean_est{0, 0, 0}, mean_opt{0, 0, 0};
  std::size_t n_q = 0, n_p = 0;
  for (std::size_t k = 0; k < first_end; ++k) {
    const BroadSample& s = samples[k];
    if (finite(s.q_opt)) {
      const double h = signed_heading_rad(broad_error_quat(s.q_est, s.q_opt));
      s_sin += std::sin(h);
      s_cos += std::cos(h);
      ++n_q;
    }
    if (finite(s.p_opt)) {
      for (std::size_t i = 0; i < 3; ++i) {
        mean_est[i] += s.p_est[i];
        mean_opt[i] += s.p_opt[i];
      }
      ++n_p;
    }
  }
  const double offset_rad = n_q > 0 ? std::atan2(s_sin, s_cos) : 0.0;
  r.heading_offset_deg = n_q > 0 ? offset_rad * kRadToDeg : kNaNd;
  for (std::size_t i = 0; i < 3; ++i) {
    mean_est[i] /= static_cast<double>(std::max<std::size_t>(n_p, 1));
    mean_opt[i] /= static_cast<double>(std::max<std::size_t>(n_p, 1));
  }
  const Q4d q_align = about_z(-offset_rad);

  double s_inc = 0, s_head = 0, s_tot = 0;
  bool in_rest = false;
  BroadRest rest;
  double rest_sum = 0;
  auto close_rest = [&] {
    rest.position_error_m = rest.samples > 0 ? rest_sum / static_cast<double>(rest.samples) : kNaNd;
    r.rests.push_back(rest);
  };
  for (const BroadSample& s : samples) {
    if (s.moving && finite(s.q_opt)) {
      const double inc = broad_inclination_rad(broad_error_quat(s.q_est, s.q_opt));
      const Q4d e = broad_error_quat(multiply(q_align, s.q_est), s.q_opt);
      const double head = broad_heading_rad(e), tot = broad_total_rad(e);
      s_inc += inc * inc;
      s_head += head * head;
      s_tot += tot * tot;
      ++r.movement_samples;
    }
    if (!s.moving && !in_rest) {
      in_rest = true;
      rest = BroadRest{};
      rest.start_s = s.time_s;
      rest_sum = 0;
    }
    if (!s.moving) {
      rest.end_s = s.time_s;
      if (finite(s.p_opt) && n_p > 0) {
        const P3 d{s.p_est[0] - mean_est[0], s.p_est[1] - mean_est[1], s.p_est[2] - mean_est[2]};
        const P3 p = rotate_z(d, -offset_rad);
        const double ex = p[0] + mean_opt[0] - s.p_opt[0], ey = p[1] + mean_opt[1] - s.p_opt[1],
                     ez = p[2] + mean_opt[2] - s.p_opt[2];
        rest_sum += std::sqrt(ex * ex + ey * ey + ez * ez);
        ++rest.samples;
      }
    }
    if (s.moving && in_rest) {
      in_rest = false;
      close_rest();
    }
  }
  if (in_rest) close_rest();
  if (r.movement_samples > 0) {
    const double n = static_cast<double>(r.movement_samples);
    r.inclination_rmse_deg = std::sqrt(s_inc / n) * kRadToDeg;
    r.heading_rmse_deg = std::sqrt(s_head / n) * kRadToDeg;
    r.total_rmse_deg = std::sqrt(s_tot / n) * kRadToDeg;
  }
  return r;
}

namespace {
// ../shared/data/pyshoe_vicon_foot/trials_summary.csv, column err_shoe_m. Namespace scope: built
// before main (a function-local static would count as a leak in the CppUTest runs).
const std::map<std::string, double> kPyshoeErrShoeM = {
    {"2017-11-22-11-22-03", 0.032}, {"2017-11-22-11-27-30", 0.016}, {"2017-11-22-11-30-14", 0.093},
    {"2017-11-22-11-49-29", 0.048}, {"2017-11-27-11-13-41", 0.107}, {"2017-12-15-18-00-13", 0.029},
    {"2018-02-22-10-09-36", 0.059}};
}  // namespace

std::optional<Published> published_pyshoe(const std::string& trial) {
  const auto it = kPyshoeErrShoeM.find(trial);
  if (it == kPyshoeErrShoeM.end()) return std::nullopt;
  return Published{it->second,
                   "PyShoe SHOE, per-trial optimised threshold (trials_summary.csv err_shoe_m)"};
}

std::optional<Published> published_xio(const std::string& trial) {
  if (trial != "short_walk") return std::nullopt;
  return Published{0.082, "x-io gait_tracking.py (README: 82 mm for short_walk)"};
}

std::optional<Published> published_broad_inclination(const std::string& trial) {
  // BROAD README, Mahony at the trial-agnostic global optimum (Kp 0.74, Ki 0.0012), 9D.
  if (trial.rfind("09_", 0) == 0)
    return Published{1.56, "BROAD Mahony 9D, one setting for all trials (TAGP)"};
  if (trial.rfind("14_", 0) == 0)
    return Published{1.61, "BROAD Mahony 9D, one setting for all trials (TAGP)"};
  return std::nullopt;
}

namespace {

using namespace jt::state;

P3 pos_of(const rec::EstimateRow& e) {
  return {e.state[kPos.offset], e.state[kPos.offset + 1], e.state[kPos.offset + 2]};
}
Q4d quat_of(const rec::EstimateRow& e) {
  return {e.state[kQuat.offset], e.state[kQuat.offset + 1], e.state[kQuat.offset + 2],
          e.state[kQuat.offset + 3]};
}

std::string meta_or(const std::map<std::string, std::string>& m, const std::string& k) {
  const auto it = m.find(k);
  return it == m.end() ? "" : it->second;
}

}  // namespace

Result<std::optional<DatasetReport>> dataset_report(
    const std::map<std::string, std::string>& meta, const std::vector<TruthSample>& truth,
    const std::vector<rec::EstimateRow>& filtered,
    const std::optional<std::vector<rec::EstimateRow>>& smoothed) {
  DatasetReport r;
  r.dataset = meta_or(meta, "dataset");
  r.trial = meta_or(meta, "trial");
  const bool loop = meta_or(meta, "truth_loop_closure") == "true";
  if (r.dataset != "pyshoe_vicon_foot" && r.dataset != "broad_omc" &&
      r.dataset != "xio_gait_tracking_ngimu" && !loop)
    return std::optional<DatasetReport>{};
  if (filtered.empty())
    return Status::failure(
        "the recording has no estimates (table estimate is empty): run `jumptrack filter IN.db -o "
        "OUT.db` first and evaluate OUT.db");
  const auto pairs = match_by_time(truth, filtered);

  if (r.dataset == "pyshoe_vicon_foot") {
    auto armse = [&](const std::vector<rec::EstimateRow>& est) {
      std::vector<P3> e, t;
      for (const auto& [ei, ti] : pairs) {
        const P3 p{truth[ti].pos_global_m[0], truth[ti].pos_global_m[1], truth[ti].pos_global_m[2]};
        if (!finite(p)) continue;
        e.push_back(pos_of(est[ei]));
        t.push_back(p);
      }
      return pyshoe_armse_2d(e, t);
    };
    const PyshoeArmse f = armse(filtered);
    if (f.samples == 0)
      return Status::failure(
          "pyshoe recording without Vicon positions in truth: re-import it with `jumptrack import "
          "pyshoe`");
    DatasetMetric m{"armse_2d_m", "PyShoe horizontal ARMSE (m)", f.armse_m, kNaNd, kNaNd, ""};
    std::optional<PyshoeArmse> s;
    if (smoothed) {
      s = armse(*smoothed);
      m.smoothed = s->armse_m;
    }
    if (auto p = published_pyshoe(r.trial)) {
      m.published = p->value;
      m.published_by = p->by;
    }
    r.metrics.push_back(m);
    char b[200];
    std::snprintf(
        b, sizeof b,
        "estimate mirrored (y -> -y), rotated %.2f deg about z at sample %zu (0.8 m rule)%s",
        f.rotation_rad * kRadToDeg, f.align_index, s ? " (filtered)" : "");
    r.notes.push_back(b);
  } else if (r.dataset == "xio_gait_tracking_ngimu" || (loop && r.dataset != "broad_omc")) {
    auto lc = [](const std::vector<rec::EstimateRow>& est) {
      std::vector<P3> p;
      p.reserve(est.size());
      for (const auto& e : est) p.push_back(pos_of(e));
      return loop_closure(p);
    };
    const LoopClosure f = lc(filtered);
    std::optional<LoopClosure> s;
    if (smoothed) s = lc(*smoothed);
    DatasetMetric d{"final_displacement_m",
                    "final displacement |p_end - p_start| (m)",
                    f.displacement_m,
                    s ? s->displacement_m : kNaNd,
                    kNaNd,
                    ""};
    if (auto p = published_xio(r.trial)) {
      d.published = p->value;
      d.published_by = p->by;
    }
    r.metrics.push_back(d);
    r.metrics.push_back({"final_displacement_horizontal_m", "  its horizontal part (m)",
                         f.horizontal_m, s ? s->horizontal_m : kNaNd, kNaNd, ""});
    r.metrics.push_back({"final_displacement_vertical_m", "  its vertical part, end - start (m)",
                         f.vertical_m, s ? s->vertical_m : kNaNd, kNaNd, ""});
  } else {  // broad_omc
    if (truth.empty())
      return Status::failure(
          "broad recording without truth rows: re-import it with `jumptrack import broad`");
    const double t0 = static_cast<double>(truth.front().time_ns) * 1e-9;
    auto errors = [&](const std::vector<rec::EstimateRow>& est) {
      std::vector<BroadSample> v;
      v.reserve(pairs.size());
      for (const auto& [ei, ti] : pairs) {
        const TruthSample& t = truth[ti];
        BroadSample s;
        s.time_s = static_cast<double>(t.time_ns) * 1e-9 - t0;
        s.q_est = quat_of(est[ei]);
        s.p_est = pos_of(est[ei]);
        s.q_opt = {t.quat[0], t.quat[1], t.quat[2], t.quat[3]};
        s.p_opt = {t.pos_global_m[0], t.pos_global_m[1], t.pos_global_m[2]};
        s.moving = !t.at_rest;
        v.push_back(s);
      }
      return broad_errors(v);
    };
    const BroadErrors f = errors(filtered);
    std::optional<BroadErrors> s;
    if (smoothed) s = errors(*smoothed);
    DatasetMetric inc{"inclination_rmse_deg",
                      "BROAD inclination RMSE, movement (deg)",
                      f.inclination_rmse_deg,
                      s ? s->inclination_rmse_deg : kNaNd,
                      kNaNd,
                      ""};
    if (auto p = published_broad_inclination(r.trial)) {
      inc.published = p->value;
      inc.published_by = p->by;
    }
    r.metrics.push_back(inc);
    r.metrics.push_back({"heading_rmse_deg",
                         "heading RMSE, movement, initial heading aligned (deg)",
                         f.heading_rmse_deg, s ? s->heading_rmse_deg : kNaNd, kNaNd, ""});
    r.metrics.push_back({"total_rmse_deg", "total RMSE, movement, initial heading aligned (deg)",
                         f.total_rmse_deg, s ? s->total_rmse_deg : kNaNd, kNaNd, ""});
    double worst_f = kNaNd, worst_s = kNaNd;
    for (std::size_t i = 0; i < f.rests.size(); ++i) {
      const double fs = f.rests[i].position_error_m;
      const double ss = s && i < s->rests.size() ? s->rests[i].position_error_m : kNaNd;
      r.rests.push_back({f.rests[i].start_s, f.rests[i].end_s, fs, ss});
      if (std::isfinite(fs)) worst_f = std::isfinite(worst_f) ? std::max(worst_f, fs) : fs;
      if (std::isfinite(ss)) worst_s = std::isfinite(worst_s) ? std::max(worst_s, ss) : ss;
    }
    r.metrics.push_back({"rest_position_max_m",
                         "worst rest-phase position error, first rest aligned (m)", worst_f,
                         worst_s, kNaNd, ""});
    char b[200];
    std::snprintf(b, sizeof b,
                  "heading offset %.2f deg removed (mean over the first rest phase, filtered); "
                  "%zu movement samples with optical orientation",
                  f.heading_offset_deg, f.movement_samples);
    r.notes.push_back(b);
  }
  return std::optional<DatasetReport>{r};
}

std::string dataset_report_json(const DatasetReport& r) {
  json::Writer w;  // a member list, spliced into eval's object
  w.key("dataset").begin_object();
  w.member("name", r.dataset).member("trial", r.trial);
  w.member("segments", r.segments).member("rejected_segments", r.rejected_segments);
  w.key("metrics").begin_object();
  for (const DatasetMetric& m : r.metrics) {
    w.key(m.key).begin_object().member("filtered", m.filtered).member("smoothed", m.smoothed);
    w.member("published", m.published).key("published_by");
    if (m.published_by.empty())
      w.null();
    else
      w.value(m.published_by);
    w.member("ratio_filtered", m.filtered / m.published)
        .member("ratio_smoothed", m.smoothed / m.published);
    w.end_object();
  }
  w.end_object();
  w.key("rests").begin_array();
  for (const auto& rest : r.rests)
    w.begin_object()
        .member("start_s", rest.start_s)
        .member("end_s", rest.end_s)
        .member("filtered_m", rest.filtered_m)
        .member("smoothed_m", rest.smoothed_m)
        .end_object();
  w.end_array();
  w.key("notes").begin_array();
  for (const auto& note : r.notes) w.value(note);
  w.end_array();
  w.end_object();
  return w.str();
}

std::string dataset_report_table(const DatasetReport& r) {
  auto cell = [](double v, int decimals) {
    char b[32];
    if (std::isfinite(v))
      std::snprintf(b, sizeof b, " %10.*f", decimals, v);
    else
      std::snprintf(b, sizeof b, " %10s", "n/a");
    return std::string(b);
  };
  char b[256];
  std::string out = "dataset " + r.dataset + ", trial " + r.trial + "\n";
  std::snprintf(b, sizeof b, "%-56s %10s %10s %10s %10s\n", "dataset metric", "filtered",
                "smoothed", "published", "ratio s/p");
  out += b;
  for (const auto& m : r.metrics) {
    std::snprintf(b, sizeof b, "%-56s", m.label.c_str());
    out += b + cell(m.filtered, 4) + cell(m.smoothed, 4) + cell(m.published, 4) +
           cell(m.smoothed / m.published, 2) + "\n";
  }
  for (const auto& m : r.metrics)
    if (!m.published_by.empty()) out += "  published: " + m.published_by + "\n";
  if (!r.rests.empty()) {
    out += "position error at each rest phase, first rest pose aligned (m): filtered, smoothed\n";
    for (const auto& rest : r.rests) {
      std::snprintf(b, sizeof b, "  %8.2f - %8.2f s", rest.start_s, rest.end_s);
      out += b + cell(rest.filtered_m, 4) + cell(rest.smoothed_m, 4) + "\n";
    }
  }
  for (const auto& n : r.notes) out += "  " + n + "\n";
  return out;
}

}  // namespace jt::app
