// The recording schema, defined once: table names, column names (with units), meta keys.
// docs/recording-format.md describes every column; keep the two in step, and raise
// kFormatVersion whenever a table or a column is added, removed or changes meaning.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "jumptrack/core/state.hpp"
#include "jumptrack/recording/rows.hpp"

namespace jt::rec {

/// Schema version written to meta.format_version. Readers refuse files with a higher version.
constexpr int kFormatVersion = 4;  // 2: segment; 3: jump, truth_jump; 4: *_packed
/// Oldest format_version this build reads.
constexpr int kOldestReadableFormatVersion = 1;

enum class Table {
  kMeta,
  kImu,
  kTruth,
  kEstimate,
  kSmoothed,
  kEvent,
  kSegment,
  kJump,
  kTruthJump,
  kEstimatePacked,  ///< the compact store of estimate rows (format_version 4, packed.hpp)
  kSmoothedPacked,  ///< the compact store of smoothed rows
};
constexpr Table kAllTables[] = {Table::kMeta,           Table::kImu,           Table::kTruth,
                                Table::kEstimate,       Table::kSmoothed,      Table::kEvent,
                                Table::kSegment,        Table::kJump,          Table::kTruthJump,
                                Table::kEstimatePacked, Table::kSmoothedPacked};
constexpr int kTableCount = static_cast<int>(sizeof kAllTables / sizeof kAllTables[0]);

/// The format_version that introduced a table (files of older versions lack it).
constexpr int first_format_version(Table table) {
  return table == Table::kEstimatePacked || table == Table::kSmoothedPacked ? 4
         : table == Table::kJump || table == Table::kTruthJump              ? 3
         : table == Table::kSegment                                         ? 2
                                                                            : 1;
}

/// The packed table that stores a row table compactly (kEstimate -> kEstimatePacked), or the
/// table itself.
constexpr Table packed_table(Table table) {
  return table == Table::kEstimate   ? Table::kEstimatePacked
         : table == Table::kSmoothed ? Table::kSmoothedPacked
                                     : table;
}
constexpr bool is_packed(Table table) {
  return table == Table::kEstimatePacked || table == Table::kSmoothedPacked;
}

/// How estimate and smoothed rows are stored (log.estimate_detail, docs/recording-format.md).
enum class EstimateDetail {
  kFull,     ///< every state and variance as REAL (double) columns of estimate / smoothed
  kDefault,  ///< packed float32 blocks: q, vel, pos per sample; the rest at key samples
};

/// SQL type affinity of a column.
enum class ColumnType { kInteger, kReal, kText, kBlob };

struct Column {
  std::string name;  ///< carries the unit as a suffix (_ns, _mps2, _radps, _m2, ...)
  ColumnType type;
  bool not_null;  ///< REAL columns are nullable: NULL stands for NaN
};

/// "meta", "imu", "truth", "estimate", "smoothed", "event", "segment", "jump", "truth_jump",
/// "estimate_packed", "smoothed_packed".
const char* table_name(Table table);

/// The columns of a table in schema order (without SQLite's implicit rowid).
const std::vector<Column>& columns(Table table);

/// Column name of state index i in estimate/smoothed, e.g. "pos_x_m", "q_w", "scale_accel_x".
const std::string& state_column(int i);
/// A metric column of the jump tables: `column` and `sigma_<column>`, and where JumpRow keeps them.
struct JumpMetric {
  const char* column;
  double JumpRow::*value;
  double JumpRow::*sigma;
};
/// The metric columns of `jump` and `truth_jump`, in schema order (after the times, jump_id, kind).
const std::vector<JumpMetric>& jump_metrics();

/// Column name of the variance P(i,i), e.g. "var_pos_x_m2", "var_rate_x_rad2ps2", "var_q_w".
const std::string& variance_column(int i);

/// Well-known meta keys. Values are TEXT; numbers are written in shortest round-trip form.
namespace meta_key {
constexpr const char* kFormatVersion = "format_version";    ///< integer, written by the writer
constexpr const char* kCreatedUtc = "created_utc";          ///< ISO 8601, written by the writer
constexpr const char* kSource = "source";                   ///< "sim", "board" or "import"
constexpr const char* kSensorModel = "sensor_model";        ///< e.g. "ICM-42688-P", "simulated"
constexpr const char* kNominalRateHz = "nominal_rate_hz";   ///< IMU output data rate (Hz)
constexpr const char* kUnits = "units";                     ///< default text written by the writer
constexpr const char* kAxisConvention = "axis_convention";  ///< default text written by the writer
constexpr const char* kConfigToml = "config_toml";          ///< the full configuration used (TOML)
constexpr const char* kSoftwareVersion = "software_version";
/// smoother.covariance of the run or filter that wrote the smoothed rows: "smoothed", or
/// "filtered" (their var columns, and the jumps' sigmas, are then the filter's: upper bounds)
constexpr const char* kSmootherCovariance = "smoother_covariance";
constexpr const char* kGravity =
    "gravity_mps2";  ///< local gravity the simulator used (imports: the dataset's local g)
// Written by `jumptrack import` (docs/import.md).
constexpr const char* kDataset = "dataset";             ///< e.g. "pyshoe_vicon_foot", "broad_omc"
constexpr const char* kTrial = "trial";                 ///< the trial's file stem
constexpr const char* kImportFormat = "import_format";  ///< pyshoe, xio, broad, csv or imutk
constexpr const char* kImportFiles =
    "import_files";  ///< input file names, in order, "; "-separated
constexpr const char* kImportUnits = "import_units";  ///< the unit/axis conversion applied
constexpr const char* kImportNotes = "import_notes";  ///< ignored columns, quirks kept as they are
constexpr const char* kLicence = "licence";           ///< the dataset's licence and attribution
constexpr const char* kTruthFields =
    "truth_fields";                                 ///< which truth columns hold data (others NaN)
constexpr const char* kTruthFrame = "truth_frame";  ///< the frame of truth pos/quat
constexpr const char* kTruthAtRestSource = "truth_at_rest_source";  ///< what truth.at_rest means
constexpr const char* kTruthLoopClosure = "truth_loop_closure";  ///< "true": end position = start
}  // namespace meta_key

/// Values of meta.source.
namespace source {
constexpr const char* kSim = "sim";        ///< written by the simulator (truth table filled)
constexpr const char* kBoard = "board";    ///< logged on the board from the real IMU
constexpr const char* kImport = "import";  ///< converted from a public dataset
}  // namespace source

/// Meta keys of jt::SensorErrors, in the order they are written (true_bias_accel_x_mps2, ...,
/// true_scale_accel_x, ..., true_bias_rate_x_radps, ..., true_scale_rate_x, ...,
/// true_misalignment_accel_yz_rad, _zx_rad, _xy_rad).
const std::vector<std::string>& sensor_error_meta_keys();

}  // namespace jt::rec
