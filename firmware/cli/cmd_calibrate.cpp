// jumptrack calibrate: the sensor errors from static poses (docs/calibration.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/app/board_files.hpp"
#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/app/live_calibration.hpp"
#include "jumptrack/app/sample_source.hpp"
#include "jumptrack/host_sim/pose_sequence.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::cli {
namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

struct CalibrateArgs {
  std::string in, out = "calibration.toml";
  bool json = false, observable_only = false, misalignment = false, overwrite = false, live = false;
  double gravity_mps2 = 9.80665, min_static_s = 1.0;
  std::uint64_t seed = 1;
  std::string config;              ///< --live: the board's sensor ([device] of this file)
  std::string source;              ///< --live: replay:REC.db
  double timeout_s = 600.0;        ///< --live: give up after this much sensor time
};

std::string pm(double v, double s, bool estimated, const char* f) {
  char b[96];
  if (!estimated) {
    std::snprintf(b, sizeof b, f, v);
    return std::string(b) + " (not estimated)";
  }
  char fs[32];
  std::snprintf(fs, sizeof fs, "%s +- %%.2g", f);
  std::snprintf(b, sizeof b, fs, v, s);
  return b;
}

void print_summary(const app::CalibrationRecord& r, const calib::CalibrationResult& res) {
  std::printf("%d static poses (g = %.5f m/s^2):\n", res.poses, res.gravity_mps2);
  for (const auto& p : res.pose_info)
    std::printf("  %8.2f - %8.2f s  %6d samples  up (%+.3f, %+.3f, %+.3f)  %-6s  residual %+.5f m/s^2\n",
                static_cast<double>(p.pose.begin_ns) * 1e-9, static_cast<double>(p.pose.end_ns) * 1e-9,
                p.pose.samples, p.up_sensor(0), p.up_sensor(1), p.up_sensor(2),
                p.is_face ? p.face.label().c_str() : "tilted", p.residual_mps2);
  std::string faces;
  for (const auto& f : res.observability.faces_missing) faces += (faces.empty() ? "" : ", ") + f.label();
  std::printf("faces missing: %s; rank %d of %d, condition %.3g\n", faces.empty() ? "none" : faces.c_str(),
              res.observability.rank, res.observability.parameters, res.observability.condition);
  for (int i = 0; i < 3; ++i) {
    const char a = "xyz"[i];
    const std::size_t k = static_cast<std::size_t>(i);
    std::printf("  %c: bias %s m/s^2, scale %s, gyro bias %s deg/s\n", a,
                pm(r.errors.bias_accel_mps2[i], r.sigma.bias_accel_mps2[i], res.estimated[calib::kBiasAccelX + k], "%+.5f").c_str(),
                pm(r.errors.scale_accel[i], r.sigma.scale_accel[i], res.estimated[calib::kScaleAccelX + k], "%.6f").c_str(),
                pm(r.errors.bias_rate_radps[i] * kRadToDeg, r.sigma.bias_rate_radps[i] * kRadToDeg,
                   res.estimated[calib::kBiasRateX + k], "%+.5f").c_str());
  }
  const char* mis[3] = {"yz", "zx", "xy"};
  for (int i = 0; i < 3; ++i)
    std::printf("  misalignment %s: %s mrad\n", mis[i],
                pm(r.errors.misalignment_accel_rad[i] * 1e3, r.sigma.misalignment_accel_rad[i] * 1e3,
                   res.estimated[calib::kMisalignYZ + static_cast<std::size_t>(i)], "%+.3f").c_str());
  std::printf("residual RMS %.5f m/s^2 (sigma used for the uncertainties %.5f m/s^2)", res.residual_rms_mps2,
              res.sigma_residual_mps2);
  if (res.has_temperature) std::printf(", temperature %.1f C", res.temperature_c);
  std::printf("\n");
}

calib::CalibrationOptions fit_options(const CalibrateArgs& a) {
  calib::CalibrationOptions o;
  o.gravity_mps2 = a.gravity_mps2;
  o.min_static_s = a.min_static_s;
  o.observable_only = a.observable_only;
  o.fit_misalignment = a.misalignment;
  return o;
}

int finish(const CalibrateArgs& a, const calib::CalibrationResult& res, const std::string& sensor_id,
           const std::string& source) {
  const app::CalibrationRecord record = app::make_record(res, sensor_id, source);
  if (auto s = app::save_calibration(a.out, record, a.overwrite); !s.ok()) return fail(s.error());
  if (a.json) {
    std::printf("%s\n", app::calibration_to_json(record, res).c_str());
  } else {
    print_summary(record, res);
    std::printf("wrote %s\n", a.out.c_str());
  }
  return 0;
}

int run_recording(const CalibrateArgs& a) {
  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok) return fail(s.message);
  if (auto s = reader.check_imu_not_empty(); !s.ok) return fail(s.message);
  auto imu = reader.read_imu();
  if (!imu.ok) return fail(imu.message);
  auto r = calib::calibrate(imu.value, fit_options(a));
  if (!r.ok) return fail(a.in + ": " + r.message);
  auto sensor = reader.get_meta("sensor_model");
  return finish(a, r.value, sensor.ok ? sensor.value : "unknown", a.in);
}

// Prints the state machine's prompts and a progress bar (nothing with --json).
class LiveView {
 public:
  explicit LiveView(bool quiet) : quiet_(quiet) {}
  void show(const app::LiveEvent& e) {
    if (quiet_) return;
    if (e.kind == app::LiveEvent::kProgress) {
      const int pct = static_cast<int>(e.progress * 100.0);
      if (pct / 5 == last_pct_ / 5) return;
      last_pct_ = pct;
      const int bars = pct / 5;
      std::printf("\r  [%.*s%*s] %3d %%", bars, "####################", 20 - bars, "", pct);
      std::fflush(stdout);
      return;
    }
    last_pct_ = -1;
    if (e.kind != app::LiveEvent::kNone) std::printf("\n%s\n", e.text.c_str());
    std::fflush(stdout);
  }

 private:
  bool quiet_;
  int last_pct_ = -1;
};

app::LiveCalibrationOptions live_options(const CalibrateArgs& a) {
  app::LiveCalibrationOptions lo;
  lo.fit = fit_options(a);
  return lo;
}

// Live with the simulated person, who turns to whatever face is asked for.
int run_live_simulated(const CalibrateArgs& a) {
  sim::PoseSequenceOptions po;
  po.seed = a.seed;
  po.gravity_mps2 = a.gravity_mps2;
  auto source = sim::PoseSequenceSource::create(po);
  if (!source.ok) return fail(source.message);
  app::LiveCalibration live(live_options(a));
  LiveView view(a.json);
  view.show(live.start());
  source.value->turn_to_face(live.requested().axis, live.requested().sign);
  const long max_samples = static_cast<long>(a.timeout_s * 1000.0);  // the simulated person runs at 1 kHz
  for (long k = 0; k < max_samples && live.phase() != app::LivePhase::kDone && live.phase() != app::LivePhase::kFailed; ++k) {
    const app::LiveEvent e = live.update(source.value->next());
    view.show(e);
    if (e.kind == app::LiveEvent::kPrompt) source.value->turn_to_face(e.face.axis, e.face.sign);
  }
  if (live.phase() == app::LivePhase::kFailed) return fail(live.result().message);
  if (live.phase() != app::LivePhase::kDone)
    return fail("live calibration did not finish in " + std::to_string(static_cast<int>(a.timeout_s)) + " s");
  return finish(a, live.result().value, "simulated " + po.sensor, "live");
}

// Live from a sensor source: the board's chip, or a recording replayed through the same loop.
int run_live_source(const CalibrateArgs& a, hal::ImuSource& source, const std::string& sensor) {
  if (const hal::Status st = source.start(); !st.ok()) {
    char why[160];
    return fail(std::string(source.name()) + ": " + hal::format_status(st, why, sizeof why) +
                " (docs/board-setup.md has the wiring and permissions)");
  }
  app::LiveCalibration live(live_options(a));
  LiveView view(a.json);
  view.show(live.start());
  constexpr std::uint16_t kBatch = 64;
  jt::ImuSample batch[kBatch];
  bool have_first = false, ended = false;
  std::int64_t first_ns = 0, last_ns = 0;
  constexpr std::int32_t kWaitMs = 500;
  int empty_reads = 0;  // a sensor that sends nothing (INT not wired, wrong line) must not hang here
  while (live.phase() != app::LivePhase::kDone && live.phase() != app::LivePhase::kFailed && !ended) {
    hal::SourceRead r;
    if (const hal::Status st = source.read(batch, kBatch, kWaitMs, r); !st.ok()) {
      char why[160];
      return fail(std::string(source.name()) + ": " + hal::format_status(st, why, sizeof why) +
                  "; live calibration stopped after " + std::to_string(live.faces_done().size()) + " of 6 faces");
    }
    empty_reads = r.samples == 0 && !r.end_of_data ? empty_reads + 1 : 0;
    if (empty_reads * kWaitMs >= 10000)
      return fail(std::string(source.name()) + ": no samples for 10 s: check the data-ready (INT) wiring and "
                  "[device] keys (docs/board-setup.md); nothing was written");
    for (std::uint16_t i = 0; i < r.samples && live.phase() != app::LivePhase::kDone &&
                              live.phase() != app::LivePhase::kFailed; ++i) {
      if (!have_first) { have_first = true; first_ns = batch[i].time_ns; }
      last_ns = batch[i].time_ns;
      view.show(live.update(batch[i]));
    }
    hal::SourceEvent se;
    while (source.poll_event(se)) {
      if (se.kind == hal::SourceEventKind::kEndOfData) continue;
      if (!a.json) std::printf("\n%s: %s (%u samples lost)\n", source.name(), hal::source_event_name(se.kind),
                               static_cast<unsigned>(se.lost_samples));
    }
    ended = r.end_of_data || (have_first && static_cast<double>(last_ns - first_ns) * 1e-9 > a.timeout_s);
  }
  if (live.phase() == app::LivePhase::kFailed) return fail(live.result().message);
  if (live.phase() != app::LivePhase::kDone) {
    const std::string why = (have_first && static_cast<double>(last_ns - first_ns) * 1e-9 > a.timeout_s)
                                ? "did not finish in " + std::to_string(static_cast<int>(a.timeout_s)) + " s (--timeout-s)"
                                : "ran out of samples";
    return fail("live calibration " + why + " with " + std::to_string(live.faces_done().size()) +
                " of 6 faces done: hold the sensor still on each face asked for");
  }
  return finish(a, live.result().value, sensor, "live");
}

int run_live(const CalibrateArgs& a) {
  if (!a.config.empty() && !a.source.empty()) return fail("calibrate --live: give --config or --source, not both");
  if (!a.source.empty()) {
    if (a.source.rfind("replay:", 0) != 0) return fail("--source " + a.source + ": expects replay:REC.db");
    auto replay = app::open_replay_source(a.source.substr(7), 1000.0, false);  // as fast as it reads
    if (!replay.ok()) return fail("--source " + a.source + ": " + replay.error());
    return run_live_source(a, *replay.value().source, replay.value().sensor_model);
  }
  if (a.config.empty()) return run_live_simulated(a);
  auto cfg = config_or_report(a.config);
  if (!cfg) return 1;
  if (!cfg->has_device)
    return fail(a.config + ": no [device] table: calibrate --live reads the board's sensor "
                "(configs/device-icm42688.toml); without --config a simulated person is used");
  auto opened = app::open_device_source(cfg->device);
  if (!opened.ok()) return fail(a.config + ": [device]: " + opened.error());
  return run_live_source(a, *opened.value(), opened.value()->name());
}

}  // namespace

Command add_calibrate(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* sub = app.add_subcommand("calibrate", "Fit accelerometer bias, scale (and misalignment) and gyro bias from static poses");
  sub->add_option("input", a->in, "recording with the sensor held still in several orientations (all six faces)");
  sub->add_option("-o,--output", a->out, "calibration file to write (default calibration.toml)");
  sub->add_flag("--json", a->json, "print one JSON object instead of the summary");
  sub->add_option("--gravity-mps2", a->gravity_mps2, "local gravity (default 9.80665)")->check(CLI::Range(1.0, 30.0));
  sub->add_option("--min-static-s", a->min_static_s, "shortest rest that counts as a pose (default 1)")->check(CLI::Range(0.05, 600.0));
  sub->add_flag("--observable-only", a->observable_only, "fit only what the poses determine; hold the rest at nominal");
  sub->add_flag("--misalignment", a->misalignment, "also fit the 3 accelerometer non-orthogonality angles (needs tilted poses)");
  sub->add_flag("--overwrite", a->overwrite, "replace an existing calibration file");
  sub->add_flag("--live", a->live,
                "guide through the six faces: the board's sensor with --config device.toml, a recording with "
                "--source replay:REC.db, else a simulated person");
  sub->add_option("--config", a->config, "--live: TOML configuration with a [device] table (the board's sensor)")
      ->check(CLI::ExistingFile);
  sub->add_option("--source", a->source, "--live: replay:REC.db, a recording's imu table through the live loop");
  sub->add_option("--timeout-s", a->timeout_s, "--live: give up after this much sensor time (default 600)")
      ->check(CLI::Range(1.0, 86400.0));
  sub->add_option("--seed", a->seed, "--live: seed of the simulated sensor");
  return {sub, [a] {
            if (!a->live && (!a->config.empty() || !a->source.empty()))
              return fail("--config and --source are for calibrate --live; a recording is calibrated as it is");
            if (a->live == !a->in.empty())
              return fail(a->live ? "calibrate --live takes no input recording" : "calibrate needs an input recording (or --live)");
            return a->live ? run_live(*a) : run_recording(*a);
          }};
}

}  // namespace jt::cli
