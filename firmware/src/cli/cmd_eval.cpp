#include <cstdio>
#include <memory>
#include <optional>
#include <string>

#include "commands.hpp"
#include "jumptrack/app/eval.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::cli {
namespace {

int run_eval(const std::string& in, bool json, const std::string& align) {
  rec::RecordingReader reader;
  if (auto s = reader.open(in); !s.ok) return fail(s.message);
  auto truth = reader.read_truth();
  if (!truth.ok) return fail(truth.message);
  auto estimates = reader.read_estimates();
  if (!estimates.ok) return fail(estimates.message);
  auto smoothed = reader.read_smoothed();
  if (!smoothed.ok) return fail(smoothed.message);
  std::optional<SensorErrors> errors;
  if (auto e = reader.true_sensor_errors(); e.ok) errors = e.value;
  const app::Alignment al = align == "none" ? app::Alignment::kNone : app::Alignment::kFirst;
  auto r = app::evaluate(truth.value, estimates.value, errors, al);
  if (!r.ok()) return fail(in + ": " + r.error());
  std::optional<app::EvalResult> rs;
  if (!smoothed.value.empty()) {
    auto merged = app::merge_smoothed(estimates.value, smoothed.value);
    auto s = app::evaluate(truth.value, merged, errors, al);
    if (!s.ok()) return fail(in + ": " + s.error());
    rs = s.value();
  }
  if (json) {
    std::printf("%s\n", app::eval_to_json(r.value(), rs).c_str());
  } else {
    std::printf("%s", app::eval_to_table(r.value(), rs).c_str());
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
