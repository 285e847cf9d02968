#include "jumptrack/analysis/segment_summary.hpp"
#include "jumptrack/analysis/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "jumptrack/core/state.hpp"

namespace jt::app {

namespace {
constexpr int kPosX = jt::state::kPos.offset;
constexpr int kPosZ = jt::state::kPos.offset + 2;

double added_sigma(double var_to, double var_from) {
  return std::sqrt(std::max(0.0, var_to - var_from));
}

double seconds(std::int64_t t_ns, std::int64_t t0_ns) {
  return static_cast<double>(t_ns - t0_ns) * 1e-9;
}

const char* state_word(const rec::SegmentRow& g) {
  if (!g.smoothed) return "filtered";  // RTS rejected
  return g.truncated ? "smoothed, truncated" : "smoothed";
}
}  // namespace

rec::SegmentRow summarize_segment(std::int64_t segment_id,
                                  const std::vector<rec::EstimateRow>& rows, bool smoothed,
                                  bool truncated) {
  rec::SegmentRow g;
  g.segment_id = segment_id;
  g.smoothed = smoothed;
  g.truncated = truncated;
  g.samples = static_cast<std::int64_t>(rows.size());
  if (rows.empty()) return g;
  const rec::EstimateRow& a = rows.front();
  const rec::EstimateRow& b = rows.back();
  g.start_ns = a.time_ns;
  g.end_ns = b.time_ns;
  g.duration_s = static_cast<double>(b.time_ns - a.time_ns) * 1e-9;

  std::size_t first_moving = rows.size(), last_moving = 0;
  for (std::size_t k = 0; k < rows.size(); ++k) {
    if (rows[k].zero_velocity) continue;
    first_moving = std::min(first_moving, k);
    last_moving = k;
  }
  if (first_moving == rows.size()) {  // never left rest: a spurious segment
    first_moving = 0;
    last_moving = 0;
  }
  g.moving_start_ns = rows[first_moving].time_ns;
  g.moving_end_ns = rows[last_moving].time_ns;
  g.moving_duration_s = static_cast<double>(g.moving_end_ns - g.moving_start_ns) * 1e-9;

  double norm2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    g.displacement_global_m[i] = b.state[kPosX + i] - a.state[kPosX + i];
    g.sigma_displacement_global_m[i] = added_sigma(b.var[kPosX + i], a.var[kPosX + i]);
    norm2 += g.displacement_global_m[i] * g.displacement_global_m[i];
  }
  g.displacement_m = std::sqrt(norm2);
  // sigma of |d| to first order: the sigmas projected on the direction of d
  double var_norm = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double u = g.displacement_m > 0.0 ? g.displacement_global_m[i] / g.displacement_m
                                            : 1.0 / std::sqrt(3.0);
    var_norm += u * u * g.sigma_displacement_global_m[i] * g.sigma_displacement_global_m[i];
  }
  g.sigma_displacement_m = std::sqrt(var_norm);

  // reference height: the rest before the movement (the first row when there is none)
  const std::size_t rest_end = std::max<std::size_t>(first_moving, 1);
  double z_ref = 0.0;
  for (std::size_t k = 0; k < rest_end; ++k) z_ref += rows[k].state[kPosZ];
  z_ref /= static_cast<double>(rest_end);
  const double var_ref = rows[rest_end - 1].var[kPosZ];
  std::size_t peak = 0;
  for (std::size_t k = 1; k < rows.size(); ++k)
    if (rows[k].state[kPosZ] > rows[peak].state[kPosZ]) peak = k;
  g.peak_height_m = rows[peak].state[kPosZ] - z_ref;
  // The smoothed variance can dip mid-movement (both ends are anchored by v = 0) although the
  // error relative to the start does not shrink: take the larger of the peak's and the end's.
  g.sigma_peak_height_m =
      std::max(added_sigma(rows[peak].var[kPosZ], var_ref), added_sigma(b.var[kPosZ], var_ref));
  g.peak_time_ns = rows[peak].time_ns;
  return g;
}

std::string segments_to_table(const std::vector<rec::SegmentRow>& segments, std::int64_t t0_ns) {
  std::string out;
  char b[320];
  std::snprintf(b, sizeof b, "%4s %9s %9s %8s %17s %26s %17s  %s\n", "id", "start_s", "end_s",
                "moving_s", "displacement_m", "dx dy dz (m)", "peak_height_m", "estimate");
  out += b;
  for (const auto& g : segments) {
    std::snprintf(b, sizeof b,
                  "%4lld %9.3f %9.3f %8.3f %8.4f +- %6.4f %8.4f %8.4f %8.4f %8.4f +- %6.4f  %s\n",
                  static_cast<long long>(g.segment_id), seconds(g.moving_start_ns, t0_ns),
                  seconds(g.moving_end_ns, t0_ns), g.moving_duration_s, g.displacement_m,
                  g.sigma_displacement_m, g.displacement_global_m[0], g.displacement_global_m[1],
                  g.displacement_global_m[2], g.peak_height_m, g.sigma_peak_height_m,
                  state_word(g));
    out += b;
  }
  if (!segments.empty())
    out +=
        "start/end: the movement (first and last sample not at rest); +- 1 sigma; global frame, z "
        "up\n";
  return out;
}

std::string segments_to_json(const std::vector<rec::SegmentRow>& segments, std::int64_t t0_ns) {
  json::Writer w;
  auto xyz = [&w](const char* name, const double* v) {
    w.key(name).begin_array().value(v[0]).value(v[1]).value(v[2]).end_array();
  };
  w.begin_object().key("segments").begin_array();
  for (const auto& g : segments) {
    w.begin_object();
    w.member("segment_id", g.segment_id);
    w.member("start_s", seconds(g.start_ns, t0_ns)).member("end_s", seconds(g.end_ns, t0_ns));
    w.member("moving_start_s", seconds(g.moving_start_ns, t0_ns))
        .member("moving_end_s", seconds(g.moving_end_ns, t0_ns));
    w.member("duration_s", g.duration_s).member("moving_duration_s", g.moving_duration_s);
    w.member("samples", g.samples);
    xyz("displacement_global_m", g.displacement_global_m);
    xyz("sigma_displacement_global_m", g.sigma_displacement_global_m);
    w.member("displacement_m", g.displacement_m)
        .member("sigma_displacement_m", g.sigma_displacement_m);
    w.member("peak_height_m", g.peak_height_m).member("sigma_peak_height_m", g.sigma_peak_height_m);
    w.member("peak_time_s", seconds(g.peak_time_ns, t0_ns));
    w.member("smoothed", g.smoothed).member("truncated", g.truncated);
    w.end_object();
  }
  w.end_array().end_object();
  return w.str();
}

}  // namespace jt::app
