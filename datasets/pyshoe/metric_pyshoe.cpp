// PyShoe (pyshoe_vicon_foot): horizontal ARMSE as PyShoe defines it, and its published
// per-trial numbers (docs/eval.md; the importer is import_pyshoe.cpp, the configuration
// configs/pyshoe.toml).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "jumptrack/core/constants.hpp"
#include "metrics_internal.hpp"

namespace jt::app {

using detail::finite;
using detail::pos_of;
using detail::rotate_z;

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

namespace {
// ../shared/data/pyshoe_vicon_foot/trials_summary.csv, column err_shoe_m (all 21 trials). Namespace
// scope: built before main (a function-local static would count as a leak in the CppUTest runs).
const std::map<std::string, double> kPyshoeErrShoeM = {
    {"2017-11-22-11-22-03", 0.032}, {"2017-11-22-11-22-46", 0.049}, {"2017-11-22-11-23-25", 0.027},
    {"2017-11-22-11-27-30", 0.016}, {"2017-11-22-11-30-14", 0.093}, {"2017-11-22-11-36-45", 0.089},
    {"2017-11-22-11-39-47", 0.036}, {"2017-11-22-11-49-29", 0.048}, {"2017-11-27-11-12-18", 0.062},
    {"2017-11-27-11-12-44", 0.034}, {"2017-11-27-11-13-41", 0.107}, {"2017-11-27-11-18-11", 0.136},
    {"2017-12-15-17-59-50", 0.119}, {"2017-12-15-18-00-13", 0.029}, {"2017-12-15-18-01-18", 0.072},
    {"2017-12-15-18-01-51", 0.048}, {"2018-02-09-11-16-53", 0.027}, {"2018-02-09-11-18-04", 0.049},
    {"2018-02-09-11-19-39", 0.033}, {"2018-02-09-11-29-43", 0.054}, {"2018-02-22-10-09-36", 0.059}};
}  // namespace

std::optional<Published> published_pyshoe(const std::string& trial) {
  const auto it = kPyshoeErrShoeM.find(trial);
  if (it == kPyshoeErrShoeM.end()) return std::nullopt;
  return Published{it->second,
                   "PyShoe SHOE, per-trial optimised threshold (trials_summary.csv err_shoe_m)"};
}

namespace detail {

Status pyshoe_report(const ReportInput& in, DatasetReport& r) {
  const auto& truth = in.truth;
  const auto& filtered = in.filtered;
  const auto& smoothed = in.smoothed;
  const auto& pairs = in.pairs;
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
  return Status::success();
}

}  // namespace detail

}  // namespace jt::app
