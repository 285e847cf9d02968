// BROAD (broad_omc): inclination, heading and total orientation error during movement and the
// rest-phase position error, as BROAD's own code computes them, and the published 6D/9D numbers
// (docs/eval.md; the importer is import_broad.cpp, the configuration configs/broad.toml).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "jumptrack/core/constants.hpp"
#include "metrics_internal.hpp"

namespace jt::app {

using detail::finite;
using detail::pos_of;
using detail::quat_of;
using detail::rotate_z;

namespace {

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

}  // namespace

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

std::optional<Published> published_broad_inclination(const std::string& trial) {
  // BROAD README, Mahony at the trial-agnostic global optimum (Kp 0.74, Ki 0.0012), 9D.
  if (trial.rfind("09_", 0) == 0)
    return Published{1.56, "BROAD Mahony 9D, one setting for all trials (TAGP)"};
  if (trial.rfind("14_", 0) == 0)
    return Published{1.61, "BROAD Mahony 9D, one setting for all trials (TAGP)"};
  return std::nullopt;
}

namespace detail {

Status broad_report(const ReportInput& in, DatasetReport& r) {
  const auto& truth = in.truth;
  const auto& filtered = in.filtered;
  const auto& smoothed = in.smoothed;
  const auto& pairs = in.pairs;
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
  r.metrics.push_back({"heading_rmse_deg", "heading RMSE, movement, initial heading aligned (deg)",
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
                       "worst rest-phase position error, first rest aligned (m)", worst_f, worst_s,
                       kNaNd, ""});
  char b[200];
  std::snprintf(b, sizeof b,
                "heading offset %.2f deg removed (mean over the first rest phase, filtered); "
                "%zu movement samples with optical orientation",
                f.heading_offset_deg, f.movement_samples);
  r.notes.push_back(b);
  return Status::success();
}

}  // namespace detail

}  // namespace jt::app
