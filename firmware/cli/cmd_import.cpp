// jumptrack import FORMAT IN... -o OUT.db: a public dataset file -> a recording (docs/import.md).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"

namespace jt::cli {
namespace {

struct ImportArgs {
  std::string format, out;
  std::vector<std::string> inputs;
  std::vector<std::string> meta;
  std::string rest_label = "shoe";
  std::vector<std::string> columns;
  std::optional<double> accel_scale, rate_scale;
  bool overwrite = false;
  bool quiet = false;
};

int run_import(const ImportArgs& a) {
  app::ImportRequest r;
  r.format = a.format;
  r.out = a.out;
  r.inputs = a.inputs;
  r.meta = a.meta;
  r.rest_label = a.rest_label;
  r.columns = a.columns;
  r.accel_scale = a.accel_scale;
  r.rate_scale = a.rate_scale;
  r.overwrite = a.overwrite;
  const auto summary = app::import_recording(r);
  if (!summary.ok()) return fail(summary);
  if (!a.quiet) {
    const rec::ImportSummary& s = summary.value();
    std::printf(
        "wrote %s: %lld imu samples, %.3f s, mean %.2f Hz (dt min %.3f / median %.3f / max %.3f "
        "ms, "
        "%lld repeated timestamps), %lld truth rows\n",
        a.out.c_str(), static_cast<long long>(s.samples), s.duration_s, s.mean_rate_hz,
        s.dt_min_s * 1e3, s.dt_median_s * 1e3, s.dt_max_s * 1e3, static_cast<long long>(s.zero_dt),
        static_cast<long long>(s.truth_rows));
  }
  return 0;
}

}  // namespace

Command add_import(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* sub = app.add_subcommand(
      "import", "Convert a public dataset file into a recording (docs/import.md)");
  sub->add_option("format", a->format, "pyshoe | xio | broad | csv | imutk")
      ->required()
      ->check(CLI::IsMember({"pyshoe", "xio", "broad", "csv", "imutk"}));
  sub->add_option("input", a->inputs,
                  "input file (broad: the parts of one trial in order, or the trial directory)")
      ->required();
  sub->add_option("-o,--output", a->out, "output recording (.db)")->required();
  sub->add_flag("--overwrite", a->overwrite, "replace an existing output file");
  sub->add_option("--rest-label", a->rest_label,
                  "pyshoe: zero-velocity labels for truth.at_rest (zv_<label>_opt)")
      ->check(CLI::IsMember({"shoe", "ared", "amvd", "mbgtd", "vicon"}));
  sub->add_option(
      "--column", a->columns,
      "csv: SOURCE=NAME, read column SOURCE as NAME (e.g. ax=accel_x_g, time=t_s; repeatable)");
  sub->add_option("--accel-scale", a->accel_scale,
                  "csv: multiply the accelerometer after its unit (e.g. m/s^2 per count)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--rate-scale", a->rate_scale,
                  "csv: multiply the gyroscope after its unit (e.g. rad/s per count)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--meta", a->meta,
                  "KEY=VALUE meta entry to set or replace (repeatable), e.g. sensor_model=...");
  sub->add_flag("-q,--quiet", a->quiet, "no summary");
  return {sub, [a] { return run_import(*a); }};
}

}  // namespace jt::cli
