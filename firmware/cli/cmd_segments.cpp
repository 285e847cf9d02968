#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/analysis/segment_summary.hpp"
#include "jumptrack/app/use_cases.hpp"

namespace jt::cli {
namespace {

struct SegmentsArgs {
  std::string in;
  bool json = false;
};

int run_segments(const SegmentsArgs& a) {
  const auto report = app::segments_of_recording(a.in);
  if (!report.ok()) return fail(report);
  const app::SegmentsReport& r = report.value();
  if (a.json) {
    std::printf("%s\n", app::segments_to_json(r.segments, r.t0_ns).c_str());
    return 0;
  }
  if (r.segments.empty()) {
    std::printf(
        "%s: no movement segments (filtered with --no-smoother, or the sensor never moved)\n",
        a.in.c_str());
    return 0;
  }
  std::printf("%s", app::segments_to_table(r.segments, r.t0_ns).c_str());
  return 0;
}

}  // namespace

Command add_segments(CLI::App& app) {
  auto a = std::make_shared<SegmentsArgs>();
  CLI::App* sub = app.add_subcommand("segments",
                                     "Summarise each movement of a filtered recording (duration, "
                                     "displacement, peak height, 1 sigma)");
  sub->add_option("input", a->in, "filtered recording")->required();
  sub->add_flag("--json", a->json,
                "one JSON object (keys in docs/recording-format.md, table segment)");
  return {sub, [a] { return run_segments(*a); }};
}

}  // namespace jt::cli
