#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <memory>
#include <string>
#include <vector>
#include <unistd.h>

#include "commands.hpp"
#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/analysis/calibration.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"

namespace jt::cli {
namespace {

struct FilterArgs {
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
  std::string in, out, config;
  bool overwrite = false;
  bool no_smoother = false;
  bool calibration_from_truth = false;
  bool rest_from_truth = false;
  bool quiet = false;
  std::string calibration;  ///< --calibration FILE
  bool calibrate = false;   ///< --calibrate: from the recording's own static phases
  bool original_derivation = false;  ///< --original-derivation: the seed's filter as printed
  double max_temperature_diff_c = 10.0;
};

int run_filter(const FilterArgs& a) {
  auto cfg = config_or_report(a.config, a.overrides);
  if (!cfg) return 1;
  if (a.no_smoother) cfg->smoother.enabled = false;
  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok) return fail(s.message);
  if (auto s = reader.check_imu_not_empty(); !s.ok) return fail(s.message);
  if (static_cast<int>(a.calibration_from_truth) + static_cast<int>(a.calibrate) + static_cast<int>(!a.calibration.empty()) > 1)
    return fail("use one of --calibration FILE, --calibrate and --calibration-from-truth");
  if (a.original_derivation && (a.calibration_from_truth || a.calibrate || !a.calibration.empty()))
    return fail("--original-derivation is the seed's filter without calibration: it cannot be combined with "
                "--calibration, --calibrate or --calibration-from-truth");
  if (a.original_derivation) app::apply_original_derivation(*cfg);
  std::optional<app::CalibrationRecord> calibration;
  if (!a.calibration.empty()) {
    auto c = app::load_calibration(a.calibration);
    if (!c.ok()) return fail(c.error());
    calibration = c.value();
  }
  if (a.calibration_from_truth) {
    auto errors = reader.true_sensor_errors();
    if (!errors.ok) return fail(errors.message + " (--calibration-from-truth needs a simulated recording)");
    app::apply_known_sensor_errors(errors.value, cfg->filter);
  }
  auto imu = reader.read_imu();
  if (!imu.ok) return fail(imu.message);
  std::vector<bool> rest_labels;
  if (a.rest_from_truth) {
    auto truth = reader.read_truth();
    if (!truth.ok) return fail(truth.message);
    if (truth.value.size() != imu.value.size())
      return fail(a.in + ": --rest-from-truth needs one truth row per imu sample (found " +
                  std::to_string(truth.value.size()) + " truth rows, " + std::to_string(imu.value.size()) +
                  " imu samples): use a simulated recording or an import with labels (jumptrack import pyshoe|broad)");
    for (std::size_t k = 0; k < imu.value.size(); ++k) {
      if (truth.value[k].time_ns != imu.value[k].time_ns)
        return fail(a.in + ": --rest-from-truth: truth row " + std::to_string(k) + " is at " +
                    std::to_string(truth.value[k].time_ns) + " ns, imu sample at " +
                    std::to_string(imu.value[k].time_ns) + " ns: the truth must be sampled with the imu");
      rest_labels.push_back(truth.value[k].at_rest);
    }
  }
  if (a.calibrate) {  // pass 1: calibrate from the recording's own rests
    calib::CalibrationOptions co;
    co.gravity_mps2 = cfg->filter.gravity_mps2;
    auto r = calib::calibrate(imu.value, co);
    if (!r.ok) return fail("--calibrate: " + a.in + ": " + r.message);
    auto sensor = reader.get_meta("sensor_model");
    calibration = app::make_record(r.value, sensor.ok ? sensor.value : "unknown", a.in);
    if (!a.quiet)
      std::printf("calibrated from %d static poses of %s: residual RMS %.5f m/s^2\n", r.value.poses, a.in.c_str(),
                  r.value.residual_rms_mps2);
  }
  if (calibration) {
    app::apply_calibration(*calibration, cfg->filter, cfg->init);
    app::correct_samples(calibration->errors, imu.value);
    double t_c = 0.0;
    if (calibration->has_temperature && app::mean_temperature(imu.value, t_c) &&
        std::abs(t_c - calibration->temperature_c) > a.max_temperature_diff_c)
      std::fprintf(stderr, "jumptrack: warning: %s was recorded at %.1f C, the calibration at %.1f C (more than %.1f C "
                   "apart): biases drift with temperature; calibrate at this temperature\n",
                   a.in.c_str(), t_c, calibration->temperature_c, a.max_temperature_diff_c);
  }

  rec::RecordingWriter w;
  if (auto s = w.open(a.out, writer_options(a.overwrite)); !s.ok) return fail(s.message);
  if (auto s = w.copy_from(reader); !s.ok) return fail(s.message);
  for (const rec::Status& s : {w.set_meta("filter_config_toml", app::to_toml(*cfg)),
                               w.set_meta("filter_software_version", JT_SOFTWARE_VERSION),
                               w.set_meta("filter_calibration", a.calibration_from_truth ? "truth"
                                                     : a.calibrate               ? "self"
                                                     : !a.calibration.empty()    ? a.calibration
                                                                                 : "none"),
                               w.set_meta("filter_rest_source", a.rest_from_truth ? "truth" : "detector"),
                               w.set_meta("filter_model", a.original_derivation ? "original_derivation" : "corrected")}) {
    if (!s.ok) return fail(s.message);
  }

  const bool progress = !a.quiet && isatty(STDERR_FILENO) && imu.value.size() > 200000;
  std::size_t done = 0;
  rec::Status write_status;
  app::Pipeline pipeline(*cfg);
  pipeline.set_rest_override(std::move(rest_labels));
  const app::PipelineSummary summary = pipeline.run(
      imu.value,
      [&](const rec::EstimateRow& row) {
        if (write_status.ok) write_status = w.add_estimate(row);
        if (progress && (++done % 50000) == 0)
          std::fprintf(stderr, "\rfiltering: %5.1f %%", 100.0 * static_cast<double>(done) / static_cast<double>(imu.value.size()));
      },
      [&](const app::PipelineEvent& e) {
        if (write_status.ok) write_status = w.add_event(e.time_ns, e.kind, e.text);
      },
      [&](const app::SmoothedSegment& seg) {
        if (seg.smoothed)
          for (const auto& row : seg.rows)
            if (write_status.ok) write_status = w.add_smoothed(row, seg.id);
        if (write_status.ok) write_status = w.add_segment(seg.summary);
      });
  if (progress) std::fprintf(stderr, "\r%30s\r", "");
  if (!write_status.ok) { (void)w.close(); return fail(write_status.message); }
  if (auto s = w.close(); !s.ok) return fail(s.message);
  if (summary.rejected_segments > 0)
    std::fprintf(stderr, "jumptrack: warning: smoothing of %zu of %zu segments was rejected as diverged "
                 "(events 'smoother_rejected' in %s); calibrate the sensor first\n",
                 summary.rejected_segments, summary.segments, a.out.c_str());
  if (!a.quiet) {
    std::printf("wrote %s: %zu estimates, %zu at rest, %zu segments (%zu smoothing rejected), %zu rejected samples, "
                "%zu duplicate samples not fused again, %lu inflated / %lu rejected updates\n",
                a.out.c_str(), summary.samples, summary.rest_samples, summary.segments, summary.rejected_segments,
                summary.rejected_samples, summary.duplicate_samples,
                summary.counters.inflated_updates, summary.counters.rejected_updates);
    if (summary.counters.velocity_resets > 0)
      std::printf("%lu velocity re-initialisations (events 'velocity_reset')\n", summary.counters.velocity_resets);
  }
  return 0;
}


}  // namespace

Command add_filter(CLI::App& app) {
  auto a = std::make_shared<FilterArgs>();
  CLI::App* sub = app.add_subcommand("filter", "Run the EKF over a recording and write its estimates");
  sub->add_option("input", a->in, "input recording")->required();
  sub->add_option("-o,--output", a->out, "output recording (input's meta, imu, truth + estimates)")->required();
  sub->add_option("--config", a->config, "TOML configuration")->check(CLI::ExistingFile);
  add_set_option(sub, a->overrides);
  sub->add_flag("--calibration-from-truth", a->calibration_from_truth,
                   "start from the simulator's true sensor errors (simulated recordings only)");
  sub->add_flag("--rest-from-truth", a->rest_from_truth,
                "zero-velocity updates where truth.at_rest is set (a dataset's own labels), not the detector's");
  sub->add_option("--calibration", a->calibration, "calibration.toml of `jumptrack calibrate`: x0/P0 of b_a, s_a, b_w; "
                  "misalignment and gyro scale corrected in the samples");
  sub->add_flag("--calibrate", a->calibrate, "calibrate from the recording's own static poses first, then filter");
  sub->add_flag("--original-derivation", a->original_derivation,
                "the seed's filter as printed (its F12, F21, H11/H13, x0 and P0; no calibration), for comparison: "
                "docs/seed-vs-calibrated.md");
  sub->add_option("--max-temperature-diff-c", a->max_temperature_diff_c,
                  "warn when the recording's mean temperature is further than this from the calibration's (default 10)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--overwrite", a->overwrite, "replace an existing output file");
  sub->add_flag("--no-smoother", a->no_smoother, "forward filter only (no RTS pass, no smoothed table)");
  sub->add_flag("-q,--quiet", a->quiet, "no summary or progress");

  return {sub, [a] { return run_filter(*a); }};
}

}  // namespace jt::cli
