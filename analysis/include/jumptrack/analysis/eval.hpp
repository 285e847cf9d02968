// `jumptrack eval`: estimates against ground truth (docs/eval.md defines every metric).
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "jumptrack/core/result.hpp"
#include "jumptrack/core/truth.hpp"
#include "jumptrack/recording/rows.hpp"

namespace jt::app {

enum class Alignment {
  kNone,   ///< compare as recorded
  kFirst,  ///< remove the heading and position offset at the first matched sample
};

struct RestError {
  double start_s, end_s;    ///< relative to the first truth sample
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

/// Per-sample agreement of the estimate's zero_velocity flag with truth.at_rest
/// (positive = at rest). Only where truth.at_rest means something (EvalOptions).
struct RestAgreement {
  std::size_t samples = 0;  ///< 0: not evaluated
  std::size_t true_positive = 0, false_positive = 0, false_negative = 0, true_negative = 0;
  double precision = std::numeric_limits<double>::quiet_NaN();  ///< TP / (TP + FP)
  double recall = std::numeric_limits<double>::quiet_NaN();     ///< TP / (TP + FN)
  double f1 = std::numeric_limits<double>::quiet_NaN();
  double agreement = std::numeric_limits<double>::quiet_NaN();  ///< (TP + TN) / samples
};

/// Metrics whose truth fields are NaN (imported datasets lack some) are not measured: their
/// sample count is 0 and their values NaN (the table prints n/a, JSON null).
struct EvalResult {
  std::size_t matched = 0;
  std::size_t orientation_samples = 0;  ///< pairs with a finite truth quaternion
  std::size_t position_samples = 0;     ///< pairs with a finite truth position
  std::size_t velocity_samples = 0;     ///< pairs with a finite truth velocity
  double orientation_rms_deg = 0, orientation_max_deg = 0;
  double inclination_rms_deg = 0, inclination_max_deg = 0;
  double position_rms_m = 0, position_max_m = 0, position_final_m = 0;
  double velocity_rms_mps = 0, velocity_max_mps = 0;
  bool heading_aligned = false;  ///< kFirst found a truth orientation to align the heading to
  RestAgreement rest_agreement;
  std::vector<RestError> rests;
  std::vector<MovementHeight> movements;
  std::vector<SensorErrorRow> sensor_errors;  ///< empty when the true errors are unknown
};

struct EvalOptions {
  Alignment alignment = Alignment::kFirst;
  /// truth.at_rest is a real rest flag (simulator, PyShoe labels, BROAD movement flag): rests,
  /// movements and the rest-detector agreement are computed only then.
  bool truth_has_at_rest = true;
};

/// Whether truth.at_rest means something, from the recording's meta `truth_fields` (written by
/// `jumptrack import`): absent (simulator) or listing at_rest.
bool truth_fields_include_at_rest(const std::optional<std::string>& truth_fields);

/// Matches each estimate to the truth sample nearest in time (within half the median truth
/// period) and computes the metrics. Alignment kFirst: heading at the first pair whose truth
/// quaternion is finite, position at the first pair whose truth position is finite.
Result<EvalResult> evaluate(const std::vector<TruthSample>& truth,
                            const std::vector<rec::EstimateRow>& estimates,
                            const std::optional<SensorErrors>& true_errors,
                            const EvalOptions& options);
/// The simulator's case: truth.at_rest is meaningful.
Result<EvalResult> evaluate(const std::vector<TruthSample>& truth,
                            const std::vector<rec::EstimateRow>& estimates,
                            const std::optional<SensorErrors>& true_errors, Alignment alignment);

/// Estimate/truth index pairs, nearest in time within half the median truth period.
std::vector<std::pair<std::size_t, std::size_t>> match_by_time(
    const std::vector<TruthSample>& truth, const std::vector<rec::EstimateRow>& estimates);

/// The smoothed trajectory: the filtered estimates with the smoothed rows in their place.
std::vector<rec::EstimateRow> merge_smoothed(const std::vector<rec::EstimateRow>& estimates,
                                             const std::vector<rec::SmoothedRow>& smoothed);

/// `smoothed`, when given, appears as the key "smoothed" (same keys) / a second column.
/// `extra_json`, when not empty, is appended as further top-level members (e.g. "\"dataset\":
/// {...}").
std::string eval_to_json(const EvalResult& r,
                         const std::optional<EvalResult>& smoothed = std::nullopt,
                         const std::string& extra_json = "");
std::string eval_to_table(const EvalResult& r,
                          const std::optional<EvalResult>& smoothed = std::nullopt);

}  // namespace jt::app
