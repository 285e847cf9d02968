// jumptrack calibrate: the sensor errors from static poses (docs/calibration.md).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::cli {
namespace {

struct CalibrateArgs {
  std::string in, out = "calibration.toml";
  bool json = false, observable_only = false, misalignment = false, overwrite = false, live = false;
  double gravity_mps2 = kStandardGravity_mps2, min_static_s = 1.0;
  std::uint64_t seed = 1;
  std::string config;        ///< --live: the board's sensor ([device] of this file)
  std::string source;        ///< --live: replay:REC.db
  double timeout_s = 600.0;  ///< --live: give up after this much sensor time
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
    std::printf(
        "  %8.2f - %8.2f s  %6d samples  up (%+.3f, %+.3f, %+.3f)  %-6s  residual %+.5f m/s^2\n",
        static_cast<double>(p.pose.begin_ns) * 1e-9, static_cast<double>(p.pose.end_ns) * 1e-9,
        p.pose.samples, p.up_sensor(0), p.up_sensor(1), p.up_sensor(2),
        p.is_face ? p.face.label().c_str() : "tilted", p.residual_mps2);
  std::string faces;
  for (const auto& f : res.observability.faces_missing)
    faces += (faces.empty() ? "" : ", ") + f.label();
  std::printf("faces missing: %s; rank %d of %d, condition %.3g\n",
              faces.empty() ? "none" : faces.c_str(), res.observability.rank,
              res.observability.parameters, res.observability.condition);
  for (int i = 0; i < 3; ++i) {
    const char a = "xyz"[i];
    const std::size_t k = static_cast<std::size_t>(i);
    std::printf("  %c: bias %s m/s^2, scale %s, gyro bias %s deg/s\n", a,
                pm(r.errors.bias_accel_mps2[i], r.sigma.bias_accel_mps2[i],
                   res.estimated[calib::kBiasAccelX + k], "%+.5f")
                    .c_str(),
                pm(r.errors.scale_accel[i], r.sigma.scale_accel[i],
                   res.estimated[calib::kScaleAccelX + k], "%.6f")
                    .c_str(),
                pm(r.errors.bias_rate_radps[i] * kRadToDeg, r.sigma.bias_rate_radps[i] * kRadToDeg,
                   res.estimated[calib::kBiasRateX + k], "%+.5f")
                    .c_str());
  }
  const char* mis[3] = {"yz", "zx", "xy"};
  for (int i = 0; i < 3; ++i)
    std::printf(
        "  misalignment %s: %s mrad\n", mis[i],
        pm(r.errors.misalignment_accel_rad[i] * 1e3, r.sigma.misalignment_accel_rad[i] * 1e3,
           res.estimated[calib::kMisalignYZ + static_cast<std::size_t>(i)], "%+.3f")
            .c_str());
  std::printf("residual RMS %.5f m/s^2 (sigma used for the uncertainties %.5f m/s^2)",
              res.residual_rms_mps2, res.sigma_residual_mps2);
  if (res.has_temperature) std::printf(", temperature %.1f C", res.temperature_c);
  std::printf("\n");
}

app::CalibrateRequest request_of(const CalibrateArgs& a) {
  app::CalibrateRequest r;
  r.in = a.in;
  r.out = a.out;
  r.observable_only = a.observable_only;
  r.misalignment = a.misalignment;
  r.overwrite = a.overwrite;
  r.gravity_mps2 = a.gravity_mps2;
  r.min_static_s = a.min_static_s;
  r.seed = a.seed;
  r.config = a.config;
  r.source = a.source;
  r.timeout_s = a.timeout_s;
  return r;
}

int print_report(const CalibrateArgs& a, const jt::Result<app::CalibrateReport>& report) {
  if (!report.ok()) return fail(report);
  if (a.json) {
    std::printf("%s\n",
                app::calibration_to_json(report.value().record, report.value().result).c_str());
  } else {
    print_summary(report.value().record, report.value().result);
    std::printf("wrote %s\n", a.out.c_str());
  }
  return 0;
}

int run_recording(const CalibrateArgs& a) {
  return print_report(a, app::calibrate_recording(request_of(a)));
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

int run_live(const CalibrateArgs& a) {
  app::CalibrateRequest r = request_of(a);
  auto view = std::make_shared<LiveView>(a.json);
  r.live_event = [view](const app::LiveEvent& e) { view->show(e); };
  if (!a.json)
    r.source_event = [](const std::string& text) { std::printf("\n%s\n", text.c_str()); };
  return print_report(a, app::calibrate_live(r));
}

}  // namespace

Command add_calibrate(CLI::App& app) {
  auto a = std::make_shared<CalibrateArgs>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Fit accelerometer bias, scale (and misalignment) and gyro bias from static poses");
  sub->add_option("input", a->in,
                  "recording with the sensor held still in several orientations (all six faces)");
  sub->add_option("-o,--output", a->out, "calibration file to write (default calibration.toml)");
  sub->add_flag("--json", a->json, "print one JSON object instead of the summary");
  sub->add_option("--gravity-mps2", a->gravity_mps2, "local gravity (default 9.80665)")
      ->check(CLI::Range(1.0, 30.0));
  sub->add_option("--min-static-s", a->min_static_s,
                  "shortest rest that counts as a pose (default 1)")
      ->check(CLI::Range(0.05, 600.0));
  sub->add_flag("--observable-only", a->observable_only,
                "fit only what the poses determine; hold the rest at nominal");
  sub->add_flag("--misalignment", a->misalignment,
                "also fit the 3 accelerometer non-orthogonality angles (needs tilted poses)");
  sub->add_flag("--overwrite", a->overwrite, "replace an existing calibration file");
  sub->add_flag(
      "--live", a->live,
      "guide through the six faces: the board's sensor with --config device.toml, a recording with "
      "--source replay:REC.db, else a simulated person");
  sub->add_option("--config", a->config,
                  "--live: TOML configuration with a [device] table (the board's sensor)")
      ->check(CLI::ExistingFile);
  sub->add_option("--source", a->source,
                  "--live: replay:REC.db, a recording's imu table through the live loop");
  sub->add_option("--timeout-s", a->timeout_s,
                  "--live: give up after this much sensor time (default 600)")
      ->check(CLI::Range(1.0, 86400.0));
  sub->add_option("--seed", a->seed, "--live: seed of the simulated sensor");
  return {
      sub, [a] {
        if (!a->live && (!a->config.empty() || !a->source.empty()))
          return fail_usage(
              "--config and --source are for calibrate --live; a recording is calibrated as it is");
        if (a->live == !a->in.empty())
          return fail_usage(a->live ? "calibrate --live takes no input recording"
                                    : "calibrate needs an input recording (or --live)");
        return a->live ? run_live(*a) : run_recording(*a);
      }};
}

}  // namespace jt::cli
