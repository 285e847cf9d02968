// `jumptrack eval`: estimates against ground truth (docs/eval.md defines every metric).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "jumptrack/app/status.hpp"
#include "jumptrack/core/truth.hpp"
#include "jumptrack/recording/rows.hpp"

namespace jt::app {

enum class Alignment {
  kNone,   ///< compare as recorded
  kFirst,  ///< remove the heading and position offset at the first matched sample
};

struct RestError {
  double start_s, end_s;   ///< relative to the first truth sample
  double position_error_m;  ///< mean |p_err| over the rest phase
};

/// One movement between two rests of the truth: its highest point above the preceding rest
/// (for `jump`: the jump height, as the sensor's apex over its standing height).
struct MovementHeight {
  double start_s, end_s;
  double true_height_m, estimated_height_m, error_m;
};

struct SensorErrorRow {
  std::string name;  ///< e.g. "bias_accel_x_mps2"
  double estimate, truth, error;
};

struct EvalResult {
  std::size_t matched = 0;
  double orientation_rms_deg = 0, orientation_max_deg = 0;
  double inclination_rms_deg = 0, inclination_max_deg = 0;
  double position_rms_m = 0, position_max_m = 0, position_final_m = 0;
  double velocity_rms_mps = 0, velocity_max_mps = 0;
  std::vector<RestError> rests;
  std::vector<MovementHeight> movements;
  std::vector<SensorErrorRow> sensor_errors;  ///< empty when the true errors are unknown
};

/// Matches each estimate to the truth sample nearest in time (within half the median truth
/// period) and computes the metrics.
Result<EvalResult> evaluate(const std::vector<TruthSample>& truth,
                            const std::vector<rec::EstimateRow>& estimates,
                            const std::optional<SensorErrors>& true_errors, Alignment alignment);

/// The smoothed trajectory: the filtered estimates with the smoothed rows in their place.
std::vector<rec::EstimateRow> merge_smoothed(const std::vector<rec::EstimateRow>& estimates,
                                             const std::vector<rec::SmoothedRow>& smoothed);

/// `smoothed`, when given, appears as the key "smoothed" (same keys) / a second column.
std::string eval_to_json(const EvalResult& r, const std::optional<EvalResult>& smoothed = std::nullopt);
std::string eval_to_table(const EvalResult& r, const std::optional<EvalResult>& smoothed = std::nullopt);

}  // namespace jt::app
