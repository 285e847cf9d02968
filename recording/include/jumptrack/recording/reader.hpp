// RecordingReader: opens a recording read-only, checks it, and reads its tables.
//
//   jt::rec::RecordingReader r;
//   if (auto s = r.open(path); !s.ok) { fprintf(stderr, "%s\n", s.message.c_str()); return 1; }
//   if (auto s = r.check_imu_not_empty(); !s.ok) ...
//   auto imu = r.read_imu();          // Result<std::vector<ImuSample>>, time order
//   r.for_each_imu([](const jt::ImuSample& s) { ...; return true; });  // streaming
//
// NULL REAL cells read back as NaN. Rows come in time_ns order (ties in insertion order).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/recording/rows.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/recording/status.hpp"

namespace jt::rec {

namespace detail {
struct Access;  // lets the writer (copy_from) and export_csv reach the open SQLite handle
}

using MetaMap = std::map<std::string, std::string>;

class RecordingReader {
 public:
  RecordingReader();
  ~RecordingReader();
  RecordingReader(RecordingReader&&) noexcept;
  RecordingReader& operator=(RecordingReader&&) noexcept;
  RecordingReader(const RecordingReader&) = delete;
  RecordingReader& operator=(const RecordingReader&) = delete;

  /// Opens read-only and validates: the file exists, is SQLite, has meta.format_version within
  /// [kOldestReadableFormatVersion, kFormatVersion], and has every table and column of that
  /// version. Errors: "no such file: PATH", "PATH is not a jumptrack recording (...)",
  /// "PATH has format_version N, ...", "PATH: table T has no column C ...".
  Status open(const std::string& path);
  void close();
  bool is_open() const;
  const std::string& path() const;
  int format_version() const;  ///< of the open file; 0 when closed
  /// Whether the open file's format_version has this table (segment: from version 2). Reading
  /// a table the file lacks gives no rows.
  bool has_table(Table table) const;

  /// All meta keys and their TEXT values.
  Result<MetaMap> read_meta() const;
  /// One meta key; fails (naming the key and the file) when missing or not of the asked type.
  Result<std::string> get_meta(std::string_view key) const;
  Result<double> get_meta_double(std::string_view key) const;
  Result<std::int64_t> get_meta_int(std::string_view key) const;
  /// The simulator's true sensor errors (all sensor_error_meta_keys() must be present).
  Result<jt::SensorErrors> true_sensor_errors() const;

  Result<std::int64_t> count_rows(Table table) const;
  /// The first and last time_ns of a row table (its index: no rows read); {0, -1} when empty.
  Result<std::pair<std::int64_t, std::int64_t>> time_range(Table table) const;
  /// Fails with "PATH has no IMU samples (table imu is empty) ..." when there is nothing to
  /// process.
  Status check_imu_not_empty() const;

  Result<std::vector<jt::ImuSample>> read_imu() const;
  Result<std::vector<jt::TruthSample>> read_truth() const;
  Result<std::vector<EstimateRow>> read_estimates() const;
  Result<std::vector<SmoothedRow>> read_smoothed() const;
  Result<std::vector<Event>> read_events() const;
  Result<std::vector<SegmentRow>> read_segments() const;
  /// Rows of `jump` (detected) or `truth_jump` (the simulator's truth), in take-off order; none
  /// for files older than format_version 3.
  Result<std::vector<JumpRow>> read_jumps(Table table = Table::kJump) const;

  /// Streaming variants: the callback returns false to stop early (still ok).
  Status for_each_imu(const std::function<bool(const jt::ImuSample&)>& fn) const;
  Status for_each_truth(const std::function<bool(const jt::TruthSample&)>& fn) const;
  Status for_each_estimate(const std::function<bool(const EstimateRow&)>& fn) const;
  Status for_each_smoothed(const std::function<bool(const SmoothedRow&)>& fn) const;
  Status for_each_event(const std::function<bool(const Event&)>& fn) const;
  Status for_each_segment(const std::function<bool(const SegmentRow&)>& fn) const;
  Status for_each_jump(Table table, const std::function<bool(const JumpRow&)>& fn) const;

  struct Impl;

 private:
  friend struct detail::Access;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jt::rec
