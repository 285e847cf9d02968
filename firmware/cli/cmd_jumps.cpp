#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/analysis/jump_metrics.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/recording/atomic_file.hpp"

namespace jt::cli {
namespace {

struct JumpsArgs {
  std::string in, csv;
  bool json = false, overwrite = false;
};

int run_jumps(const JumpsArgs& a) {
  const auto report = app::jumps_of_recording(a.in);
  if (!report.ok()) return fail(report);
  const app::JumpsReport& r = report.value();
  if (!a.csv.empty()) {
    const Status s = rec::write_text_file(a.csv, app::jumps_to_csv(r.jumps, r.truth, r.t0_ns),
                                          a.overwrite, {a.in});
    if (!s.ok()) return fail(s);
  }
  if (a.json) {
    std::printf("%s\n", app::jumps_to_json(r.jumps, r.truth, r.t0_ns).c_str());
    return kExitOk;
  }
  if (r.jumps.empty()) {
    std::printf(
        "%s: no jumps detected (no flight: |f| below jumps.flight_threshold_mps2 for at "
        "least jumps.min_flight_s)\n",
        a.in.c_str());
    return kExitOk;
  }
  std::printf("%s",
              app::jumps_to_table(r.jumps, r.truth, r.t0_ns, {r.nominal_rate_hz, r.sigmas_filtered})
                  .c_str());
  if (!a.csv.empty()) std::printf("wrote %s\n", a.csv.c_str());
  return kExitOk;
}

}  // namespace

Command add_jumps(CLI::App& app) {
  auto a = std::make_shared<JumpsArgs>();
  CLI::App* sub = app.add_subcommand(
      "jumps",
      "The jumps of a filtered (or run) recording: flight time, heights, take-off velocity, "
      "countermovement, landing, contact and RSI, each with 1 sigma (docs/jumps.md)");
  sub->add_option("input", a->in, "filtered recording (jumptrack filter) or a run recording")
      ->required();
  sub->add_flag("--json", a->json, "one JSON object (keys in docs/jumps.md#output)");
  sub->add_option("--csv", a->csv, "also write one CSV line per jump to FILE");
  sub->add_flag("--overwrite", a->overwrite, "replace an existing --csv file");
  return {sub, [a] { return run_jumps(*a); }};
}

}  // namespace jt::cli
