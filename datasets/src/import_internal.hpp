// Shared pieces of the importers: a line-numbered CSV reader whose every error names the file,
// the line and the column, header mapping, timestamp checks and meta helpers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "jumptrack/datasets/import.hpp"

namespace jt::rec::imp {

/// A CSV file read line by line (never whole into memory): header line, then one row per line.
/// Fields are split at commas (no quoting: none of the supported formats quote numbers); "\n",
/// "\r\n" and lone "\r" (old Mac) line ends and blank lines are accepted. A line longer than
/// kMaxLineBytes or with more than kMaxColumns fields is refused (docs/import.md#limits).
class CsvTable {
 public:
  /// Reads `path`; fails when it cannot be read, is empty, or has no data rows.
  static Result<CsvTable> load(const std::string& path);

  static constexpr std::size_t kMaxLineBytes = 65536;
  static constexpr std::size_t kMaxColumns = 256;

  const std::string& path() const { return path_; }
  const std::vector<std::string>& header() const { return header_; }

  /// Moves to the next data row; false at the end. Fails when the field count differs from
  /// the header's.
  Result<bool> next();
  int line() const { return line_no_; }  ///< 1-based line of the current row
  std::string_view field(int col) const { return fields_[static_cast<std::size_t>(col)]; }

  /// "FILE:LINE: column N 'name': " for messages about the current row.
  std::string where(int col) const;
  /// A finite number (NaN/inf refused).
  Result<double> number(int col) const;
  /// A number; "nan" allowed (missing data); `empty_is_nan` also reads an empty cell as NaN.
  Result<double> number_or_nan(int col, bool empty_is_nan = false) const;
  /// A decimal integer.
  Result<std::int64_t> integer(int col) const;
  /// 0 or 1.
  Result<bool> flag01(int col) const;

 private:
  Result<bool> fetch();

  std::string path_;
  std::unique_ptr<std::ifstream> in_;
  std::string line_;      ///< the current (or pending) line
  bool pending_ = false;  ///< line_ holds the first data row, read ahead by load()
  int pending_line_ = 0;  ///< line number of line_
  int line_no_ = 1;
  std::vector<std::string> header_;
  std::vector<std::string_view> fields_;
};

/// Column index of each wanted name in the header (-1 when absent and optional). Fails on a
/// missing required column, a header column not in `known` (unknown column: names it, the
/// column number and the known names), and on duplicated names.
struct ColumnWant {
  std::string name;
  bool required = true;
};
Result<std::vector<int>> map_columns(const CsvTable& csv, const std::vector<ColumnWant>& want,
                                     std::string_view format_name);

/// Seconds as written (e.g. "0.0035") -> ns, rounded to the nearest ns.
std::int64_t seconds_to_ns(double t_s);

/// Bounds of every imported value (docs/import.md#bounds): checked after scaling to SI and
/// with the value as float (what the recording stores).
constexpr double kMaxAbsTime_s = 4e9;  ///< about 127 years; int64 ns would reach 9.2e9 s
struct ValueBound {
  double lo, hi;
  const char* unit;
  const char* what;
  const char* why;
};
constexpr ValueBound kAccelBound{-2000.0, 2000.0, "m/s²", "acceleration",
                                 "about 200 g, the widest MEMS accelerometer range"};
constexpr ValueBound kRateBound{-200.0, 200.0, "rad/s", "angular rate",
                                "about 11 500 °/s, 3x the widest MEMS gyroscope range"};
constexpr ValueBound kTemperatureBound{-100.0, 200.0, "°C", "temperature",
                                       "beyond any IMU's operating range"};
/// A time in seconds -> ns; fails outside ±kMaxAbsTime_s (before the conversion overflows).
Result<std::int64_t> time_from_seconds(const CsvTable& csv, int col, double t_s);
/// Fails when an integer ns time is outside ±kMaxAbsTime_s.
Status check_time_ns(const CsvTable& csv, int col, std::int64_t t_ns);
/// Fails when `value` (already in SI) is outside `bound` or not finite as float; NaN passes
/// (missing data). Names file, line, column, the text of the cell, the value and the bound.
Status check_bound(const CsvTable& csv, int col, double value, const ValueBound& bound);

/// Checks that timestamps do not decrease (and, unless allowed, do not repeat), across files.
class TimeOrder {
 public:
  explicit TimeOrder(bool allow_equal) : allow_equal_(allow_equal) {}
  Status check(const CsvTable& csv, int col, std::int64_t t_ns);

 private:
  bool allow_equal_;
  bool have_ = false;
  std::int64_t prev_ns_ = 0;
  int prev_line_ = 0;
  std::string prev_path_;
};

/// Where a format keeps one IMU sample and how it converts to SI: value = (raw - offset) * scale
/// per axis. Accelerometer and gyroscope columns are three consecutive entries of map_columns.
struct ImuColumns {
  int time = -1;     ///< seconds
  int accel_x = -1;  ///< x; y and z follow
  int rate_x = -1;
  double accel_offset[3] = {0, 0, 0}, accel_scale[3] = {1, 1, 1};
  double rate_offset[3] = {0, 0, 0}, rate_scale[3] = {1, 1, 1};
  bool integer_counts = false;  ///< raw counts: the fields must be integers
};
/// The current row's time (checked by `order`) and accelerometer and gyroscope values.
Status read_imu_row(const CsvTable& csv, const std::vector<int>& columns, const ImuColumns& imu,
                    TimeOrder& order, jt::ImuSample& sample);

/// A truth row with every field unknown (NaN) and at_rest false.
jt::TruthSample unknown_truth(std::int64_t time_ns);

/// File name without directory and extension ("a/b/trial.csv" -> "trial").
std::string file_stem(const std::string& path);
/// File name without directory.
std::string file_name(const std::string& path);
/// Shortest round-trip text of a double.
std::string number_text(double v);

/// "FORMAT takes exactly one input file, got N: ...".
Status require_one_input(const std::vector<std::string>& inputs, std::string_view format_name);

// The importers, one per file (import_<format>.cpp).
Result<ImportData> parse_pyshoe(const std::vector<std::string>& inputs, const ImportOptions& o);
Result<ImportData> parse_xio(const std::vector<std::string>& inputs);
Result<ImportData> parse_broad(const std::vector<std::string>& inputs);
Result<ImportData> parse_csv(const std::vector<std::string>& inputs, const ImportOptions& options);
Result<ImportData> parse_imutk(const std::vector<std::string>& inputs);

}  // namespace jt::rec::imp
