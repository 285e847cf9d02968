// jumptrack allan: Allan deviation of a static recording, its noise terms, and the noise section
// of the filter configuration (docs/noise.md).
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/analysis/allan.hpp"

namespace jt::cli {
namespace {

struct AllanArgs {
  std::string in, out;
  std::vector<std::string> axes;
  bool json = false, overwrite = false;
  std::optional<double> begin_s, end_s;
  int points_per_decade = 10;
};

void print_table(const AllanArgs& a, const allan::Analysis& an) {
  const auto& s = an.sampling;
  std::printf(
      "%s: %lld samples, %.1f s at %.2f Hz (dt min %.3f / median %.3f / max %.3f ms); overlapping "
      "Allan "
      "deviation, %d points per decade, 68 %% intervals\n",
      a.in.c_str(), static_cast<long long>(an.samples), s.duration_s, s.rate_hz, s.dt_min_s * 1e3,
      s.dt_median_s * 1e3, s.dt_max_s * 1e3, a.points_per_decade);
  std::printf("%-8s %-26s %-14s %-24s %-30s %s\n", "axis", "white N = adev(1 s)", "sigma/sample",
              "density (one-sided)", "bias instability (at tau)", "bias random walk");
  for (const auto& ax : an.axes) {
    const auto& f = ax.fit;
    const bool g = allan::axis_is_gyro(ax.axis);
    char white[64], sig[32], dens[48], bi[64], walk[48];
    std::snprintf(white, sizeof white, "%.4g %s +-%.1f%%%s", f.white_at_1s,
                  g ? "rad/rts" : "m/s/rts", 100.0 * f.white_relative_sigma,
                  f.white_found ? "" : " (?)");
    std::snprintf(sig, sizeof sig, "%.4g", allan::sigma_per_sample(f.white_at_1s, s.rate_hz));
    std::snprintf(dens, sizeof dens, "%.4g /rtHz", allan::one_sided_density(f.white_at_1s));
    std::snprintf(bi, sizeof bi, "%s%.3g (%.3g s)", f.bias_instability_is_upper_bound ? "<= " : "",
                  f.bias_instability, f.bias_instability_tau_s);
    std::snprintf(walk, sizeof walk, "%s%.3g /rts", f.bias_walk_is_upper_bound ? "<= " : "",
                  f.bias_walk_per_sqrts);
    std::printf("%-8s %-26s %-14s %-24s %-30s %s\n", allan::axis_name(ax.axis), white, sig, dens,
                bi, walk);
  }
  std::printf(
      "units: accel m/s^2, gyro rad/s; white fit where the slope is -1/2 +- 0.1, (?) = no such "
      "point; "
      "'<=' = upper bound (no floor / no rise within the recording)\n");
}

int run_allan(const AllanArgs& a) {
  app::AllanRequest r;
  r.in = a.in;
  r.out = a.out;
  r.axes = a.axes;
  r.overwrite = a.overwrite;
  r.begin_s = a.begin_s;
  r.end_s = a.end_s;
  r.points_per_decade = a.points_per_decade;
  const auto report = app::allan_recording(r);
  if (!report.ok()) return fail(report);
  if (a.json) {
    std::printf("%s\n", app::allan_to_json(r, report.value()).c_str());
  } else {
    print_table(a, report.value().analysis);
    if (!a.out.empty()) std::printf("wrote %s\n", a.out.c_str());
  }
  return 0;
}

}  // namespace

Command add_allan(CLI::App& app) {
  auto a = std::make_shared<AllanArgs>();
  CLI::App* sub = app.add_subcommand(
      "allan",
      "Allan deviation of a static recording: white noise, bias instability, filter noise");
  sub->add_option("input", a->in, "static recording (the sensor still for the whole recording)")
      ->required();
  sub->add_flag("--json", a->json,
                "print one JSON object (curves and noise terms) instead of the table");
  sub->add_option(
         "--axis", a->axes,
         "axes to analyse: accel_x..gyro_z, accel, gyro, all (default all; comma-separated)")
      ->delimiter(',');
  sub->add_option("-o,--output", a->out,
                  "write the filter's noise section (TOML for jumptrack filter --config)");
  sub->add_flag("--overwrite", a->overwrite, "replace an existing -o file");
  sub->add_option("--begin-s", a->begin_s, "use samples from this time (s after the first sample)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--end-s", a->end_s, "use samples before this time (s after the first sample)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--points-per-decade", a->points_per_decade,
                  "cluster times per decade of tau (default 10)")
      ->check(CLI::Range(1, 100));
  return {sub, [a] { return run_allan(*a); }};
}

}  // namespace jt::cli
