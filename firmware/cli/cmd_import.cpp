// jumptrack import FORMAT IN... -o OUT.db: a public dataset file -> a recording (docs/import.md).
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jumptrack/datasets/import.hpp"
#include "jumptrack/recording/schema.hpp"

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
  auto format = rec::parse_import_format(a.format);
  if (!format.ok) return fail(format.message);
  rec::ImportOptions o;
  o.pyshoe_rest_label = a.rest_label;
  if (format.value != rec::ImportFormat::kCsv && (!a.columns.empty() || a.accel_scale || a.rate_scale))
    return fail("--column, --accel-scale and --rate-scale apply to `jumptrack import csv` only");
  for (const auto& kv : a.columns) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size())
      return fail("--column '" + kv + "': expected SOURCE=NAME, e.g. --column ax=accel_x_g (names: docs/import.md#csv)");
    o.csv_column_map.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  if (a.accel_scale) o.csv_accel_scale = *a.accel_scale;
  if (a.rate_scale) o.csv_rate_scale = *a.rate_scale;
  auto data = rec::parse_import(format.value, a.inputs, o);
  if (!data.ok) return fail(data.message);
  for (const auto& kv : a.meta) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      return fail("--meta '" + kv + "': expected KEY=VALUE, e.g. --meta sensor_model=ICM-42688-P");
    const std::string key = kv.substr(0, eq);
    if (key == rec::meta_key::kFormatVersion) return fail("--meta format_version: managed by the writer, cannot be set");
    rec::set_import_meta(data.value, key, kv.substr(eq + 1));
  }
  if (auto s = rec::write_import(data.value, a.out, a.overwrite); !s.ok) return fail(s.message);
  if (!a.quiet) {
    const rec::ImportSummary s = rec::summarize_import(data.value);
    std::printf("wrote %s: %lld imu samples, %.3f s, mean %.2f Hz (dt min %.3f / median %.3f / max %.3f ms, "
                "%lld repeated timestamps), %lld truth rows\n",
                a.out.c_str(), static_cast<long long>(s.samples), s.duration_s, s.mean_rate_hz, s.dt_min_s * 1e3,
                s.dt_median_s * 1e3, s.dt_max_s * 1e3, static_cast<long long>(s.zero_dt),
                static_cast<long long>(s.truth_rows));
  }
  return 0;
}

}  // namespace

Command add_import(CLI::App& app) {
  auto a = std::make_shared<ImportArgs>();
  CLI::App* sub = app.add_subcommand("import", "Convert a public dataset file into a recording (docs/import.md)");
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
  sub->add_option("--column", a->columns,
                  "csv: SOURCE=NAME, read column SOURCE as NAME (e.g. ax=accel_x_g, time=t_s; repeatable)");
  sub->add_option("--accel-scale", a->accel_scale, "csv: multiply the accelerometer after its unit (e.g. m/s^2 per count)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--rate-scale", a->rate_scale, "csv: multiply the gyroscope after its unit (e.g. rad/s per count)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--meta", a->meta, "KEY=VALUE meta entry to set or replace (repeatable), e.g. sensor_model=...");
  sub->add_flag("-q,--quiet", a->quiet, "no summary");
  return {sub, [a] { return run_import(*a); }};
}

}  // namespace jt::cli
