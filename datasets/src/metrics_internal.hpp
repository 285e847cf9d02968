// Shared by the datasets' metric files (datasets/<name>/metric_<name>.cpp) and the report
// dispatch (dataset_metrics.cpp): small geometry helpers and one function per dataset that adds
// its metrics to the report.
#pragma once

#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

#include "jumptrack/datasets/dataset_metrics.hpp"

namespace jt::app::detail {

bool finite(const P3& p);
bool finite(const Q4d& q);
P3 rotate_z(const P3& p, double angle_rad);
P3 pos_of(const rec::EstimateRow& e);
Q4d quat_of(const rec::EstimateRow& e);

/// What each dataset's report function reads: the truth, the estimates and their pairing.
struct ReportInput {
  const std::vector<TruthSample>& truth;
  const std::vector<rec::EstimateRow>& filtered;
  const std::optional<std::vector<rec::EstimateRow>>& smoothed;
  const std::vector<std::pair<std::size_t, std::size_t>>& pairs;  ///< (estimate, truth) by time
};

/// Each adds its dataset's metrics and notes to r; a failure names what the recording lacks.
Status pyshoe_report(const ReportInput& in, DatasetReport& r);
Status loop_closure_report(const ReportInput& in, DatasetReport& r);
Status broad_report(const ReportInput& in, DatasetReport& r);

}  // namespace jt::app::detail
