#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"

namespace jt::cli {
namespace {

int run_eval(const std::string& in, bool json, const std::string& align) {
  app::EvalRequest r;
  r.in = in;
  r.alignment = align == "none" ? app::Alignment::kNone : app::Alignment::kFirst;
  const auto report = app::evaluate_recording(r);
  if (!report.ok()) return fail(report);
  if (json)
    std::printf("%s\n", app::evaluation_to_json(report.value()).c_str());
  else
    std::printf("%s", app::evaluation_to_table(report.value()).c_str());
  return 0;
}

struct EvalArgs {
  std::string in, align = "first";
  bool json = false;
};

}  // namespace

Command add_eval(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* sub =
      app.add_subcommand("eval", "Compare a filtered recording's estimates with its truth");
  sub->add_option("input", a->in, "filtered recording")->required();
  sub->add_flag("--json", a->json, "one JSON object (keys in docs/eval.md)");
  sub->add_option("--align", a->align,
                  "first: remove heading and position offset at the first sample; none")
      ->check(CLI::IsMember({"first", "none"}));
  return {sub, [a] { return run_eval(a->in, a->json, a->align); }};
}

}  // namespace jt::cli
