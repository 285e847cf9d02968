// jumptrack: one binary, CLI11 subcommands (docs/cli.md).
#include <CLI/CLI.hpp>

#include <cstdio>
#include <optional>
#include <string>
#include <unistd.h>

#include "jumptrack/app/config.hpp"
#include "jumptrack/app/eval.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/recording/csv_export.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"

#ifndef JT_SOFTWARE_VERSION
#define JT_SOFTWARE_VERSION "0.0.0"
#endif

using namespace jt;

namespace {

int fail(const std::string& message) {
  std::fprintf(stderr, "jumptrack: %s\n", message.c_str());
  return 1;
}

/// Loads --config (or the defaults) and reports errors with file and line.
std::optional<app::AppConfig> config_or_report(const std::string& path) {
  if (path.empty()) return app::AppConfig{};
  auto c = app::load_config(path);
  if (!c.ok()) {
    fail(c.error());
    return std::nullopt;
  }
  return c.value();
}

rec::WriterOptions writer_options(bool overwrite) {
  rec::WriterOptions o;
  o.mode = overwrite ? rec::OpenMode::kOverwrite : rec::OpenMode::kCreateNew;
  return o;
}

struct SimArgs {
  std::string motion, out, config;
  std::optional<std::uint64_t> seed;
  std::optional<double> rate_hz, duration_s, jump_height_m, jitter_s, drop_probability;
  std::optional<std::string> sensor;
  std::optional<int> jumps;
  bool overwrite = false;
  bool ideal = false;
};

int run_sim(const SimArgs& a) {
  auto cfg = config_or_report(a.config);
  if (!cfg) return 1;
  app::AppConfig& c = *cfg;
  c.sim.motion = a.motion;
  if (a.seed) c.sim.seed = *a.seed;
  if (a.rate_hz) c.sim.rate_hz = *a.rate_hz;
  if (a.duration_s) c.sim.duration_s = *a.duration_s;
  if (a.sensor) c.sim.sensor = *a.sensor;
  if (a.jumps) c.sim.jumps = *a.jumps;
  if (a.jump_height_m) c.sim.jump_height_m = *a.jump_height_m;
  if (a.jitter_s) c.sim.timestamp_jitter_s = *a.jitter_s;
  if (a.drop_probability) c.sim.drop_probability = *a.drop_probability;

  sim::SimOptions o;
  o.motion = c.sim.motion;
  o.seed = c.sim.seed;
  o.rate_hz = c.sim.rate_hz;
  o.duration_s = c.sim.duration_s;
  o.sensor = c.sim.sensor;
  o.gravity_mps2 = c.filter.gravity_mps2;
  o.jump.count = c.sim.jumps;
  o.jump.height_m = c.sim.jump_height_m;
  o.imu.random_errors = !a.ideal;
  o.timestamp_jitter_s = c.sim.timestamp_jitter_s;
  o.drop_probability = c.sim.drop_probability;
  auto result = sim::simulate(o);
  if (!result.ok) return fail(result.message);
  const sim::SimResult& r = result.value;

  rec::RecordingWriter w;
  if (auto s = w.open(a.out, writer_options(a.overwrite)); !s.ok) return fail(s.message);
  auto check = [](const rec::Status& s) { if (!s.ok) std::fprintf(stderr, "jumptrack: %s\n", s.message.c_str()); return s.ok; };
  bool ok = check(w.set_meta("source", "sim")) && check(w.set_meta("sim_motion", c.sim.motion)) &&
            check(w.set_meta("sensor_model", c.sim.sensor)) &&
            check(w.set_meta("nominal_rate_hz", c.sim.rate_hz)) &&
            check(w.set_meta("sim_seed", static_cast<std::int64_t>(c.sim.seed))) &&
            check(w.set_meta("gravity_mps2", r.gravity_mps2)) &&
            check(w.set_meta(rec::meta_key::kConfigToml, app::to_toml(c))) &&
            check(w.set_meta("software_version", JT_SOFTWARE_VERSION)) &&
            check(w.set_true_sensor_errors(r.errors));
  for (size_t i = 0; ok && i < r.jump_heights_m.size(); ++i)
    ok = check(w.set_meta("true_jump_height_" + std::to_string(i) + "_m", r.jump_heights_m[i]));
  for (size_t i = 0; ok && i < r.imu.size(); ++i) ok = check(w.add_imu(r.imu[i]));
  for (size_t i = 0; ok && i < r.truth.size(); ++i) ok = check(w.add_truth(r.truth[i]));
  if (!check(w.close()) || !ok) return 1;
  std::printf("wrote %s: %zu samples (%.1f s at %.0f Hz, %s, sensor %s, seed %llu)\n", a.out.c_str(),
              r.imu.size(), static_cast<double>(r.imu.size()) / c.sim.rate_hz, c.sim.rate_hz,
              c.sim.motion.c_str(), c.sim.sensor.c_str(), static_cast<unsigned long long>(c.sim.seed));
  return 0;
}

struct FilterArgs {
  std::string in, out, config;
  bool overwrite = false;
  bool no_smoother = false;
  bool calibration_from_truth = false;
  bool quiet = false;
};

int run_filter(const FilterArgs& a) {
  auto cfg = config_or_report(a.config);
  if (!cfg) return 1;
  if (a.no_smoother) cfg->smoother.enabled = false;
  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok) return fail(s.message);
  if (auto s = reader.check_imu_not_empty(); !s.ok) return fail(s.message);
  if (a.calibration_from_truth) {
    auto errors = reader.true_sensor_errors();
    if (!errors.ok) return fail(errors.message + " (--calibration-from-truth needs a simulated recording)");
    app::apply_known_sensor_errors(errors.value, cfg->filter);
  }
  auto imu = reader.read_imu();
  if (!imu.ok) return fail(imu.message);

  rec::RecordingWriter w;
  if (auto s = w.open(a.out, writer_options(a.overwrite)); !s.ok) return fail(s.message);
  if (auto s = w.copy_from(reader); !s.ok) return fail(s.message);
  for (const rec::Status& s : {w.set_meta("filter_config_toml", app::to_toml(*cfg)),
                               w.set_meta("filter_software_version", JT_SOFTWARE_VERSION),
                               w.set_meta("filter_calibration", a.calibration_from_truth ? "truth" : "none")}) {
    if (!s.ok) return fail(s.message);
  }

  const bool progress = !a.quiet && isatty(STDERR_FILENO) && imu.value.size() > 200000;
  std::size_t done = 0;
  rec::Status write_status;
  app::Pipeline pipeline(*cfg);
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
        for (const auto& row : seg.rows)
          if (write_status.ok) write_status = w.add_smoothed(row, seg.id);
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
                "%lu inflated / %lu rejected updates\n",
                a.out.c_str(), summary.samples, summary.rest_samples, summary.segments, summary.rejected_segments,
                summary.rejected_samples,
                summary.counters.inflated_updates, summary.counters.rejected_updates);
  }
  return 0;
}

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

int run_export(const std::string& in, const std::string& dir, bool overwrite) {
  rec::CsvOptions o;
  o.overwrite = overwrite;
  auto r = rec::export_csv(in, dir, o);
  if (!r.ok) return fail(r.message);
  for (const auto& f : r.value) std::printf("%s\n", f.c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"jumptrack: inertial motion tracking (25-state float EKF) for small Linux boards"};
  app.set_version_flag("--version", JT_SOFTWARE_VERSION);
  app.require_subcommand(1);

  SimArgs sim_args;
  CLI::App* sim = app.add_subcommand("sim", "Simulate a JumpSensor recording (motion, truth, sensor errors)");
  sim->add_option("motion", sim_args.motion, "cube | jump | static")->required()
      ->check(CLI::IsMember({"cube", "jump", "static"}));
  sim->add_option("-o,--output", sim_args.out, "output recording (.db)")->required();
  sim->add_option("--config", sim_args.config, "TOML configuration ([sim] section)")->check(CLI::ExistingFile);
  sim->add_option("--seed", sim_args.seed, "random seed (same seed, same recording)");
  sim->add_option("--rate-hz", sim_args.rate_hz, "sample rate (default 1000)")->check(CLI::PositiveNumber);
  sim->add_option("--duration-s", sim_args.duration_s, "length (default: the motion's own)")->check(CLI::NonNegativeNumber);
  sim->add_option("--sensor", sim_args.sensor, "mpu6050 | icm42688")->check(CLI::IsMember({"mpu6050", "icm42688"}));
  sim->add_option("--jumps", sim_args.jumps, "number of jumps (jump)")->check(CLI::PositiveNumber);
  sim->add_option("--jump-height-m", sim_args.jump_height_m, "jump height (jump, default 0.3)")->check(CLI::PositiveNumber);
  sim->add_option("--jitter-s", sim_args.jitter_s, "1-sigma timestamp error (default 0)")->check(CLI::NonNegativeNumber);
  sim->add_option("--drop-probability", sim_args.drop_probability, "probability that a sample is lost (default 0)")
      ->check(CLI::Range(0.0, 0.999));
  sim->add_flag("--ideal-sensor", sim_args.ideal, "no bias, unit sensitivity (noise stays)");
  sim->add_flag("--overwrite", sim_args.overwrite, "replace an existing output file");

  FilterArgs filter_args;
  CLI::App* filter = app.add_subcommand("filter", "Run the EKF over a recording and write its estimates");
  filter->add_option("input", filter_args.in, "input recording")->required();
  filter->add_option("-o,--output", filter_args.out, "output recording (input's meta, imu, truth + estimates)")->required();
  filter->add_option("--config", filter_args.config, "TOML configuration")->check(CLI::ExistingFile);
  filter->add_flag("--calibration-from-truth", filter_args.calibration_from_truth,
                   "start from the simulator's true sensor errors (simulated recordings only)");
  filter->add_flag("--overwrite", filter_args.overwrite, "replace an existing output file");
  filter->add_flag("--no-smoother", filter_args.no_smoother, "forward filter only (no RTS pass, no smoothed table)");
  filter->add_flag("-q,--quiet", filter_args.quiet, "no summary or progress");

  std::string eval_in, eval_align = "first";
  bool eval_json = false;
  CLI::App* eval = app.add_subcommand("eval", "Compare a filtered recording's estimates with its truth");
  eval->add_option("input", eval_in, "filtered recording")->required();
  eval->add_flag("--json", eval_json, "one JSON object (keys in docs/eval.md)");
  eval->add_option("--align", eval_align, "first: remove heading and position offset at the first sample; none")
      ->check(CLI::IsMember({"first", "none"}));

  std::string export_in, export_dir;
  bool export_overwrite = false;
  CLI::App* exp = app.add_subcommand("export", "Write each table of a recording as CSV");
  exp->add_option("input", export_in, "recording")->required();
  exp->add_option("--csv", export_dir, "output directory")->required();
  exp->add_flag("--overwrite", export_overwrite, "replace existing CSV files");

  CLI11_PARSE(app, argc, argv);
  if (sim->parsed()) return run_sim(sim_args);
  if (filter->parsed()) return run_filter(filter_args);
  if (eval->parsed()) return run_eval(eval_in, eval_json, eval_align);
  if (exp->parsed()) return run_export(export_in, export_dir, export_overwrite);
  return 1;
}
