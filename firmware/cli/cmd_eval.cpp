#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/schema.hpp"

namespace jt::cli {
namespace {

int run_eval(const std::string& in, bool json, const std::string& align) {
  rec::RecordingReader reader;
  if (auto s = reader.open(in); !s.ok) return fail(s.message);
  auto meta = reader.read_meta();
  if (!meta.ok) return fail(meta.message);
  auto truth = reader.read_truth();
  if (!truth.ok) return fail(truth.message);
  auto estimates = reader.read_estimates();
  if (!estimates.ok) return fail(estimates.message);
  auto smoothed = reader.read_smoothed();
  if (!smoothed.ok) return fail(smoothed.message);
  std::optional<SensorErrors> errors;
  if (auto e = reader.true_sensor_errors(); e.ok) errors = e.value;
  app::EvalOptions options;
  options.alignment = align == "none" ? app::Alignment::kNone : app::Alignment::kFirst;
  std::optional<std::string> truth_fields;
  if (auto it = meta.value.find(rec::meta_key::kTruthFields); it != meta.value.end()) truth_fields = it->second;
  options.truth_has_at_rest = app::truth_fields_include_at_rest(truth_fields);
  auto segments = reader.read_segments();
  if (!segments.ok) return fail(segments.message);
  auto events = reader.read_events();
  if (!events.ok) return fail(events.message);
  std::size_t rejected = 0;
  for (const auto& e : events.value) rejected += e.kind == "smoother_rejected" ? 1 : 0;
  // Smoothed = the filtered estimates with the smoothed rows in their place; a segment whose
  // smoothing was rejected keeps its filtered rows (so all rejected: smoothed = filtered).
  std::optional<std::vector<rec::EstimateRow>> merged;
  if (!smoothed.value.empty() || !segments.value.empty()) merged = app::merge_smoothed(estimates.value, smoothed.value);

  // The dataset's own metric (PyShoe ARMSE, x-io loop closure, BROAD), chosen by meta `dataset`.
  auto report = app::dataset_report(meta.value, truth.value, estimates.value, merged);
  if (!report.ok()) return fail(in + ": " + report.error());
  std::optional<app::DatasetReport>& dataset = report.value();
  if (dataset) { dataset->segments = segments.value.size(); dataset->rejected_segments = rejected; }
  if (dataset && !segments.value.empty())
    dataset->notes.push_back("smoothing rejected (diverged) on " + std::to_string(rejected) + " of " +
                             std::to_string(segments.value.size()) +
                             " segments (events smoother_rejected): those keep the filtered estimate");
  const std::string dataset_json = dataset ? app::dataset_report_json(*dataset) : "";

  if (truth.value.empty() && dataset) {  // x-io: no trajectory, only the loop closure
    if (estimates.value.empty()) return fail(in + ": the recording has no estimates: run `jumptrack filter IN.db -o OUT.db` first and evaluate OUT.db");
    if (json) std::printf("{\"matched_samples\": 0, %s}\n", dataset_json.c_str());
    else std::printf("no truth rows (%s): only the dataset metrics\n%s",
                     truth_fields.value_or("truth_fields not set").c_str(), app::dataset_report_table(*dataset).c_str());
    return 0;
  }
  auto r = app::evaluate(truth.value, estimates.value, errors, options);
  if (!r.ok()) return fail(in + ": " + r.error());
  std::optional<app::EvalResult> rs;
  if (merged) {
    auto s = app::evaluate(truth.value, *merged, errors, options);
    if (!s.ok()) return fail(in + ": " + s.error());
    rs = s.value();
  }
  if (json) {
    std::printf("%s\n", app::eval_to_json(r.value(), rs, dataset_json).c_str());
  } else {
    std::printf("%s", app::eval_to_table(r.value(), rs).c_str());
    if (dataset) std::printf("\n%s", app::dataset_report_table(*dataset).c_str());
  }
  return 0;
}

struct EvalArgs {
  std::string in, align = "first";
  bool json = false;
};

}  // namespace

Command add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* sub = app.add_subcommand("eval", "Compare a filtered recording's estimates with its truth");
  sub->add_option("input", a->in, "filtered recording")->required();
  sub->add_flag("--json", a->json, "one JSON object (keys in docs/eval.md)");
  sub->add_option("--align", a->align, "first: remove heading and position offset at the first sample; none")
      ->check(CLI::IsMember({"first", "none"}));
  return {sub, [a] { return run_eval(a->in, a->json, a->align); }};
}

}  // namespace jt::cli
