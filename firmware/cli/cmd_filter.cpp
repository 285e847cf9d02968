// jumptrack filter: the options into app::filter_recording, its report printed.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"

namespace jt::cli {
namespace {

struct FilterArgs {
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
  std::vector<std::string> inputs;     ///< one recording, or several / directories: a batch
  std::string out, config;
  unsigned jobs = 0;  ///< --jobs: batch threads (0 = one per core)
  bool overwrite = false;
  bool no_smoother = false;
  bool calibration_from_truth = false;
  bool rest_from_truth = false;
  bool quiet = false;
  std::string calibration;           ///< --calibration FILE
  bool calibrate = false;            ///< --calibrate: from the recording's own static phases
  bool original_derivation = false;  ///< --original-derivation: the seed's filter as printed
  double max_temperature_diff_c = 10.0;
};

void print_summary(const app::FilterReport& report, bool quiet) {
  const app::PipelineSummary& summary = report.summary;
  if (summary.rejected_segments > 0)
    std::fprintf(stderr,
                 "jumptrack: warning: smoothing of %zu of %zu segments was rejected as diverged "
                 "(events 'smoother_rejected' in %s); calibrate the sensor first\n",
                 summary.rejected_segments, summary.segments, report.out.c_str());
  if (quiet) return;
  std::printf(
      "wrote %s: %zu estimates, %zu at rest, %zu segments (%zu smoothing rejected), %zu rejected "
      "samples, "
      "%zu duplicate samples not fused again, %lu inflated / %lu rejected updates\n",
      report.out.c_str(), summary.samples, summary.rest_samples, summary.segments,
      summary.rejected_segments, summary.rejected_samples, summary.duplicate_samples,
      summary.counters.inflated_updates, summary.counters.rejected_updates);
  if (summary.counters.velocity_resets > 0)
    std::printf("%lu velocity re-initialisations (events 'velocity_reset')\n",
                summary.counters.velocity_resets);
  if (summary.counters.gated_accel > 0 || summary.counters.skipped_saturated > 0)
    std::printf(
        "%lu samples with an accelerometer disturbance followed by a_g "
        "(filter.motion.accel_gate_nis), %lu clipped or saturated axis readings (accelerometer: "
        "not fused; gyroscope: fused with filter.motion.rate_clip_sigma_radps)\n",
        summary.counters.gated_accel, summary.counters.skipped_saturated);
  std::printf("%zu jumps (table jump; see them with `jumptrack jumps %s`)\n", report.jumps.size(),
              report.out.c_str());
}

app::FilterRequest request_of(const FilterArgs& a, const app::AppConfig& cfg) {
  app::FilterRequest r;
  r.out = a.out;
  r.config = cfg;
  r.overwrite = a.overwrite;
  r.no_smoother = a.no_smoother;
  r.calibration_from_truth = a.calibration_from_truth;
  r.rest_from_truth = a.rest_from_truth;
  r.calibration = a.calibration;
  r.calibrate = a.calibrate;
  r.original_derivation = a.original_derivation;
  r.max_temperature_diff_c = a.max_temperature_diff_c;
  return r;
}

// Several inputs (or a directory): each into OUT/<its name>, one per thread; every failure
// named with its exit code, the others still written; the exit code is the first failure's.
int run_batch(const FilterArgs& a, const app::AppConfig& cfg) {
  auto inputs = app::batch_filter_inputs(a.inputs);
  if (!inputs.ok()) return fail(inputs);
  const unsigned jobs = a.jobs != 0 ? a.jobs : std::max(1u, std::thread::hardware_concurrency());
  auto items = app::filter_recordings(request_of(a, cfg), inputs.value(), a.out, jobs);
  if (!items.ok()) return fail(items);
  int code = kExitOk;
  std::size_t written = 0;
  for (const app::FilterBatchItem& item : items.value()) {
    for (const std::string& w : item.warnings)
      std::fprintf(stderr, "jumptrack: warning: %s: %s\n", item.in.c_str(), w.c_str());
    if (item.result.ok()) {
      ++written;
      print_summary(item.result.value(), a.quiet);
      continue;
    }
    const int c = exit_code(item.result);
    std::fprintf(stderr, "jumptrack: %s: %s (exit %d)\n", item.in.c_str(),
                 item.result.message().c_str(), c);
    if (code == kExitOk) code = c;
  }
  if (!a.quiet || code != kExitOk)
    std::fprintf(code != kExitOk ? stderr : stdout, "filtered %zu of %zu recordings into %s\n",
                 written, items.value().size(), a.out.c_str());
  return code;
}

int run_filter(const FilterArgs& a) {
  auto cfg = config_or_report(a.config, a.overrides);
  if (!cfg) return kExitUsage;
  std::error_code ec;
  if (a.inputs.size() > 1 || std::filesystem::is_directory(a.inputs.front(), ec))
    return run_batch(a, *cfg);
  app::FilterRequest r = request_of(a, *cfg);
  r.in = a.inputs.front();
  if (!a.quiet) r.note = [](const std::string& line) { std::printf("%s\n", line.c_str()); };
  r.warning = [](const std::string& line) {
    std::fprintf(stderr, "jumptrack: warning: %s\n", line.c_str());
  };
  bool progress_shown = false;
  if (!a.quiet && isatty(STDERR_FILENO))
    r.progress = [&progress_shown](std::size_t done, std::size_t total) {
      if (total <= 200000) return;
      progress_shown = true;
      std::fprintf(stderr, "\rfiltering: %5.1f %%",
                   100.0 * static_cast<double>(done) / static_cast<double>(total));
    };
  const auto report = app::filter_recording(r);
  if (progress_shown) std::fprintf(stderr, "\r%30s\r", "");
  if (!report.ok()) return fail(report);
  print_summary(report.value(), a.quiet);
  return 0;
}

}  // namespace

Command add_filter(CLI::App& app) {
  auto a = std::make_shared<FilterArgs>();
  CLI::App* sub =
      app.add_subcommand("filter", "Run the EKF over a recording and write its estimates");
  sub->add_option("input", a->inputs,
                  "input recording; several recordings or a directory (its *.db): a batch, each "
                  "into -o DIR/<its file name>, on --jobs threads")
      ->required();
  sub->add_option("-o,--output", a->out,
                  "output recording (input's meta, imu, truth + estimates); a directory for a "
                  "batch")
      ->required();
  sub->add_option("--jobs", a->jobs, "batch: recordings filtered at once (default: one per core)")
      ->check(CLI::Range(1u, 256u));
  sub->add_option("--config", a->config, "TOML configuration")->check(CLI::ExistingFile);
  add_set_option(sub, a->overrides);
  sub->add_flag("--calibration-from-truth", a->calibration_from_truth,
                "start from the simulator's true sensor errors (simulated recordings only)");
  sub->add_flag("--rest-from-truth", a->rest_from_truth,
                "zero-velocity updates where truth.at_rest is set (a dataset's own labels), not "
                "the detector's");
  sub->add_option("--calibration", a->calibration,
                  "calibration.toml of `jumptrack calibrate`: x0/P0 of b_a, s_a, b_w; "
                  "misalignment and gyro scale corrected in the samples");
  sub->add_flag("--calibrate", a->calibrate,
                "calibrate from the recording's own static poses first, then filter");
  sub->add_flag("--original-derivation", a->original_derivation,
                "the seed's filter as printed (its F12, F21, H11/H13, x0 and P0; no calibration), "
                "for comparison: "
                "docs/seed-vs-calibrated.md");
  sub->add_option("--max-temperature-diff-c", a->max_temperature_diff_c,
                  "warn when the recording's mean temperature is further than this from the "
                  "calibration's (default 10)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--overwrite", a->overwrite, "replace an existing output file");
  sub->add_flag("--no-smoother", a->no_smoother,
                "forward filter only (no RTS pass, no smoothed table)");
  sub->add_flag("-q,--quiet", a->quiet, "no summary or progress");

  return {sub, [a] { return run_filter(*a); }};
}

}  // namespace jt::cli
