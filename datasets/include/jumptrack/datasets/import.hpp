// Importers: public dataset files -> a recording in our format (docs/import.md).
//
//   auto data = jt::rec::parse_import(jt::rec::ImportFormat::kPyshoe, {"trial.csv"});
//   if (!data.ok) { fprintf(stderr, "%s\n", data.message.c_str()); ... }   // FILE:LINE: ...
//   auto s = jt::rec::write_import(data.value, "trial.db", /*overwrite=*/false);
//
// Parsing is file reading + unit conversion only (no filtering, no resampling): IMU samples in
// SI and our sign convention (an axis pointing up reads +g), the dataset's own timestamps in ns,
// the dataset's ground truth in TruthSample rows (fields it lacks are NaN), and meta describing
// the source and the conversion. Errors name the file, the line (and the column), what was
// expected and what was found. write_import() writes a temporary file next to the output and
// renames it into place, so a failed import leaves no output behind.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/recording/rows.hpp"
#include "jumptrack/recording/status.hpp"

namespace jt::rec {

enum class ImportFormat {
  kPyshoe,  ///< PyShoe VICON trial CSV (t_s, acc_*_mps2, gyro_*_radps, vicon_*_m, zv_*_opt)
  kXio,     ///< x-io Gait-Tracking NGIMU CSV (Time (s), Gyroscope * (deg/s), Accelerometer * (g))
  kBroad,   ///< BROAD trial, one or more *_partKofN.csv parts (or the trial directory)
  kCsv,     ///< generic CSV whose header names carry the units (our own export, NCSU six faces)
  kImutk,   ///< imu_tk Xsens MTi raw counts, scaled with the datasheet (nominal) calibration
};

/// "pyshoe", "xio", "broad", "csv", "imutk".
const char* import_format_name(ImportFormat format);
/// The inverse of import_format_name(); fails naming the valid names.
Result<ImportFormat> parse_import_format(std::string_view name);

struct ImportOptions {
  /// PyShoe: which of the dataset's zero-velocity label columns (zv_<label>_opt) goes to
  /// truth.at_rest: shoe (default: the labels behind the published err_shoe_m), ared, amvd,
  /// mbgtd or vicon.
  std::string pyshoe_rest_label = "shoe";
  /// csv: header renames applied before the columns are recognised, e.g. {"ax", "accel_x_g"},
  /// so that a file whose names carry no units maps onto the known names (docs/import.md#csv).
  std::vector<std::pair<std::string, std::string>> csv_column_map;
  /// csv: factors applied after the unit conversion, e.g. the m/s^2 per count of raw counts
  /// (map the column to accel_x_mps2 and give the LSB here).
  double csv_accel_scale = 1.0;
  double csv_rate_scale = 1.0;
};

/// A parsed dataset, ready to be written.
struct ImportData {
  std::vector<jt::ImuSample> imu;
  std::vector<jt::TruthSample> truth;                     ///< empty when the dataset has none
  std::vector<std::pair<std::string, std::string>> meta;  ///< written in this order
};

/// Reads and converts `inputs` (several only for BROAD: the parts of one trial, in order; a
/// directory is expanded to its parts). Every other format takes exactly one file.
Result<ImportData> parse_import(ImportFormat format, const std::vector<std::string>& inputs,
                                const ImportOptions& options = {});

/// Numbers to print after an import (and to test against).
struct ImportSummary {
  std::int64_t samples = 0;
  std::int64_t truth_rows = 0;
  double duration_s = 0.0;    ///< last minus first timestamp
  double mean_rate_hz = 0.0;  ///< (samples - 1) / duration_s
  double dt_min_s = 0.0, dt_median_s = 0.0, dt_max_s = 0.0;
  std::int64_t zero_dt = 0;  ///< steps with a repeated timestamp (x-io has some)
};
ImportSummary summarize_import(const ImportData& data);

/// Writes `data` to `out_path`: into a temporary file in the same directory, renamed into place
/// when complete (removed on any failure or signal; recording/atomic_file.hpp). Refuses
/// (kOutputRefused) an existing output unless `overwrite`, and an output that is one of `inputs`
/// (the imported files) even with it.
Status write_import(const ImportData& data, const std::string& out_path, bool overwrite,
                    const std::vector<std::string>& inputs = {});

/// Sets or replaces one meta key of `data` (e.g. from `jumptrack import --meta KEY=VALUE`).
void set_import_meta(ImportData& data, std::string_view key, std::string_view value);

}  // namespace jt::rec
