#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/analysis/segment_summary.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::cli {
namespace {

struct SegmentsArgs {
  std::string in;
  bool json = false;
};

int run_segments(const SegmentsArgs& a) {
  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok) return fail(s.message);
  if (!reader.has_table(rec::Table::kSegment)) {
    return fail(a.in + " has format_version " + std::to_string(reader.format_version()) +
                ", which has no segment table: run `jumptrack filter` on it again to make one");
  }
  auto estimates = reader.count_rows(rec::Table::kEstimate);
  if (!estimates.ok) return fail(estimates.message);
  if (estimates.value == 0)
    return fail(a.in + " has no estimates: run `jumptrack filter " + a.in + " -o OUT.db` first");
  auto segments = reader.read_segments();
  if (!segments.ok) return fail(segments.message);
  std::int64_t t0_ns = 0;
  if (auto s = reader.for_each_imu([&](const jt::ImuSample& x) { t0_ns = x.time_ns; return false; });
      !s.ok)
    return fail(s.message);
  if (a.json) {
    std::printf("%s\n", app::segments_to_json(segments.value, t0_ns).c_str());
    return 0;
  }
  if (segments.value.empty()) {
    std::printf("%s: no movement segments (filtered with --no-smoother, or the sensor never moved)\n",
                a.in.c_str());
    return 0;
  }
  std::printf("%s", app::segments_to_table(segments.value, t0_ns).c_str());
  return 0;
}

}  // namespace

Command add_segments(CLI::App& app) {
  auto a = std::make_shared<SegmentsArgs>();
  CLI::App* sub = app.add_subcommand(
      "segments", "Summarise each movement of a filtered recording (duration, displacement, peak height, 1 sigma)");
  sub->add_option("input", a->in, "filtered recording")->required();
  sub->add_flag("--json", a->json, "one JSON object (keys in docs/recording-format.md, table segment)");
  return {sub, [a] { return run_segments(*a); }};
}

}  // namespace jt::cli
