// jumptrack eval as a library function (use_cases.hpp).
#include <optional>
#include <string>
#include <vector>

#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/analysis/json.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/schema.hpp"

namespace jt::app {

Result<EvalReport> evaluate_recording(const EvalRequest& request) {
  const std::string& in = request.in;
  rec::RecordingReader reader;
  if (auto s = reader.open(in); !s.ok()) return Status::failure(s.message());
  auto meta = reader.read_meta();
  if (!meta.ok()) return Status::failure(meta.message());
  auto truth = reader.read_truth();
  if (!truth.ok()) return Status::failure(truth.message());
  auto estimates = reader.read_estimates();
  if (!estimates.ok()) return Status::failure(estimates.message());
  auto smoothed = reader.read_smoothed();
  if (!smoothed.ok()) return Status::failure(smoothed.message());
  std::optional<SensorErrors> errors;
  if (auto e = reader.true_sensor_errors(); e.ok()) errors = e.value();
  EvalOptions options;
  options.alignment = request.alignment;
  std::optional<std::string> truth_fields;
  if (auto it = meta.value().find(rec::meta_key::kTruthFields); it != meta.value().end())
    truth_fields = it->second;
  options.truth_has_at_rest = truth_fields_include_at_rest(truth_fields);
  auto segments = reader.read_segments();
  if (!segments.ok()) return Status::failure(segments.message());
  auto events = reader.read_events();
  if (!events.ok()) return Status::failure(events.message());
  std::size_t rejected = 0;
  for (const auto& e : events.value()) rejected += e.kind == "smoother_rejected" ? 1 : 0;
  // Smoothed = the filtered estimates with the smoothed rows in their place; a segment whose
  // smoothing was rejected keeps its filtered rows (so all rejected: smoothed = filtered).
  std::optional<std::vector<rec::EstimateRow>> merged;
  if (!smoothed.value().empty() || !segments.value().empty())
    merged = merge_smoothed(estimates.value(), smoothed.value());

  // The dataset's own metric (PyShoe ARMSE, x-io loop closure, BROAD), chosen by meta `dataset`.
  auto dataset = dataset_report(meta.value(), truth.value(), estimates.value(), merged);
  if (!dataset.ok()) return Status::failure(in + ": " + dataset.message());
  EvalReport report;
  report.dataset = std::move(dataset.value());
  report.truth_fields = truth_fields.value_or("truth_fields not set");
  if (report.dataset) {
    report.dataset->segments = segments.value().size();
    report.dataset->rejected_segments = rejected;
  }
  if (report.dataset && !segments.value().empty())
    report.dataset->notes.push_back(
        "smoothing rejected (diverged) on " + std::to_string(rejected) + " of " +
        std::to_string(segments.value().size()) +
        " segments (events smoother_rejected): those keep the filtered estimate");

  if (truth.value().empty() && report.dataset) {  // x-io: no trajectory, only the loop closure
    if (estimates.value().empty())
      return Status::failure(
          in +
          ": the recording has no estimates: run `jumptrack filter IN.db -o OUT.db` first "
          "and evaluate OUT.db");
    report.has_truth = false;
    return report;
  }
  auto r = evaluate(truth.value(), estimates.value(), errors, options);
  if (!r.ok()) return Status::failure(in + ": " + r.message());
  report.filtered = r.value();
  if (merged) {
    auto s = evaluate(truth.value(), *merged, errors, options);
    if (!s.ok()) return Status::failure(in + ": " + s.message());
    report.smoothed = s.value();
  }
  return report;
}

std::string evaluation_to_json(const EvalReport& report) {
  const std::string dataset_json = report.dataset ? dataset_report_json(*report.dataset) : "";
  if (!report.has_truth) {  // x-io: only the dataset metric
    json::Writer w;
    w.begin_object().member("matched_samples", 0).raw_members(dataset_json).end_object();
    return w.str();
  }
  return eval_to_json(report.filtered, report.smoothed, dataset_json);
}

std::string evaluation_to_table(const EvalReport& report) {
  if (!report.has_truth)
    return "no truth rows (" + report.truth_fields + "): only the dataset metrics\n" +
           dataset_report_table(*report.dataset);
  std::string out = eval_to_table(report.filtered, report.smoothed);
  if (report.dataset) out += "\n" + dataset_report_table(*report.dataset);
  return out;
}

}  // namespace jt::app
