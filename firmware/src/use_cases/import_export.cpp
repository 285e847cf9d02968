// jumptrack import, export and segments as library functions (use_cases.hpp).
#include <string>
#include <vector>

#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/recording/atomic_file.hpp"
#include "jumptrack/recording/csv_export.hpp"
#include "jumptrack/datasets/import.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/schema.hpp"

namespace jt::app {

Result<rec::ImportSummary> import_recording(const ImportRequest& a) {
  auto format = rec::parse_import_format(a.format);
  if (!format.ok()) return Status(format);
  rec::ImportOptions o;
  o.pyshoe_rest_label = a.rest_label;
  if (format.value() != rec::ImportFormat::kCsv &&
      (!a.columns.empty() || a.accel_scale || a.rate_scale))
    return Status::failure(
        ErrorCode::kUsage,
        "--column, --accel-scale and --rate-scale apply to `jumptrack import csv` only");
  for (const auto& kv : a.columns) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == kv.size())
      return Status::failure(
          ErrorCode::kUsage,
          "--column '" + kv +
              "': expected SOURCE=NAME, e.g. --column ax=accel_x_g (names: docs/import.md#csv)");
    o.csv_column_map.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  if (a.accel_scale) o.csv_accel_scale = *a.accel_scale;
  if (a.rate_scale) o.csv_rate_scale = *a.rate_scale;
  // Refused before parsing; write_import checks again when it creates the temporary.
  if (auto s = rec::check_output_not_input(a.out, a.inputs); !s.ok()) return s;
  auto data = rec::parse_import(format.value(), a.inputs, o);
  if (!data.ok()) return input_failure(data);
  for (const auto& kv : a.meta) {
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0)
      return Status::failure(
          ErrorCode::kUsage,
          "--meta '" + kv + "': expected KEY=VALUE, e.g. --meta sensor_model=ICM-42688-P");
    const std::string key = kv.substr(0, eq);
    if (key == rec::meta_key::kFormatVersion)
      return Status::failure(ErrorCode::kUsage,
                             "--meta format_version: managed by the writer, cannot be set");
    rec::set_import_meta(data.value(), key, kv.substr(eq + 1));
  }
  if (auto s = rec::write_import(data.value(), a.out, a.overwrite, a.inputs); !s.ok()) return s;
  return rec::summarize_import(data.value());
}

Result<std::vector<std::string>> export_recording(const std::string& in, const std::string& dir,
                                                  bool overwrite) {
  rec::CsvOptions o;
  o.overwrite = overwrite;
  rec::RecordingReader reader;
  if (auto s = reader.open(in); !s.ok()) return input_failure(s);
  auto r = rec::export_csv(reader, dir, o);  // each CSV atomic; kOutputRefused / kWriteFailed
  if (!r.ok()) return Status(r);
  return r.value();
}

Result<SegmentsReport> segments_of_recording(const std::string& in) {
  rec::RecordingReader reader;
  if (auto s = reader.open(in); !s.ok()) return input_failure(s);
  if (!reader.has_table(rec::Table::kSegment)) {
    return Status::failure(
        in + " has format_version " + std::to_string(reader.format_version()) +
        ", which has no segment table: run `jumptrack filter` on it again to make one");
  }
  auto estimates = reader.count_rows(rec::Table::kEstimate);
  if (!estimates.ok()) return input_failure(estimates);
  if (estimates.value() == 0)
    return Status::failure(in + " has no estimates: run `jumptrack filter " + in +
                           " -o OUT.db` first");
  SegmentsReport report;
  auto segments = reader.read_segments();
  if (!segments.ok()) return input_failure(segments);
  report.segments = std::move(segments.value());
  auto t0 = first_imu_time_ns(reader);
  if (!t0.ok()) return Status(t0);
  report.t0_ns = t0.value();
  return report;
}

}  // namespace jt::app
