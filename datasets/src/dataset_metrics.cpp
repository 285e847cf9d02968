#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/json.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/core/state.hpp"
#include "metrics_internal.hpp"

namespace jt::app {

namespace detail {

bool finite(const P3& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}
bool finite(const Q4d& q) {
  return std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2]) && std::isfinite(q[3]);
}

P3 rotate_z(const P3& p, double angle_rad) {
  const double c = std::cos(angle_rad), s = std::sin(angle_rad);
  return {c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]};
}

P3 pos_of(const rec::EstimateRow& e) {
  using state::kPos;
  return {e.state[kPos.offset], e.state[kPos.offset + 1], e.state[kPos.offset + 2]};
}
Q4d quat_of(const rec::EstimateRow& e) {
  using state::kQuat;
  return {e.state[kQuat.offset], e.state[kQuat.offset + 1], e.state[kQuat.offset + 2],
          e.state[kQuat.offset + 3]};
}

}  // namespace detail

namespace {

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

  // Each dataset's metric lives in its folder (datasets/<name>/metric_<name>.cpp).
  const detail::ReportInput in{truth, filtered, smoothed, pairs};
  Status added = Status::success();
  if (r.dataset == "pyshoe_vicon_foot")
    added = detail::pyshoe_report(in, r);
  else if (r.dataset == "xio_gait_tracking_ngimu" || (loop && r.dataset != "broad_omc"))
    added = detail::loop_closure_report(in, r);
  else  // broad_omc
    added = detail::broad_report(in, r);
  if (!added.ok()) return added;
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
