// x-io gait tracking (xio_gait_tracking_ngimu) and any recording whose truth says the walk
// ends where it began: the loop-closure error, and x-io's published number (docs/eval.md).
#include <cmath>
#include <string>

#include "metrics_internal.hpp"

namespace jt::app {

using detail::pos_of;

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

std::optional<Published> published_xio(const std::string& trial) {
  if (trial != "short_walk") return std::nullopt;
  return Published{0.082, "x-io gait_tracking.py (README: 82 mm for short_walk)"};
}

namespace detail {

Status loop_closure_report(const ReportInput& in, DatasetReport& r) {
  const auto& filtered = in.filtered;
  const auto& smoothed = in.smoothed;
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
  return Status::success();
}

}  // namespace detail

}  // namespace jt::app
