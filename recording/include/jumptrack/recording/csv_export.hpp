// CSV export: one file per table, header = column names (which carry the units).
#pragma once

#include <string>
#include <vector>

#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/status.hpp"

namespace jt::rec {

struct CsvOptions {
  /// Replace CSV files that already exist in out_dir (otherwise refuse, naming the file).
  bool overwrite = false;
  /// Leave out tables without rows (by default every table is written, at least its header).
  bool skip_empty_tables = false;
};

/// Writes OUT_DIR/meta.csv, imu.csv, truth.csv, estimate.csv, smoothed.csv, event.csv, segment.csv
/// from the recording at `recording_path`; creates out_dir if needed. Rows in time_ns order (meta
/// by key). NULL (NaN) cells are empty; reals in shortest round-trip form; text quoted per RFC 4180
/// when it holds a comma, quote or line break. Returns the paths written.
Result<std::vector<std::string>> export_csv(const std::string& recording_path,
                                            const std::string& out_dir,
                                            const CsvOptions& options = {});
/// Same, from an open reader.
Result<std::vector<std::string>> export_csv(const RecordingReader& reader,
                                            const std::string& out_dir,
                                            const CsvOptions& options = {});

}  // namespace jt::rec
