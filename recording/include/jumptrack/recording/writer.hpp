// RecordingWriter: creates a recording file and appends rows in batched transactions.
//
//   jt::rec::RecordingWriter w;
//   if (auto s = w.open("run.db"); !s.ok) { fprintf(stderr, "%s\n", s.message.c_str()); ... }
//   w.set_meta(jt::rec::meta_key::kSource, "board");
//   for (...) w.add_imu(sample);      // committed every WriterOptions::batch_rows rows
//   w.flush();                        // commit now (e.g. once a second on the board)
//   w.close();                        // commit and close; the destructor does this too
//
// Rows added since the last commit are lost if the process dies; everything committed survives
// (WAL journal). Not thread-safe: use one writer from one thread.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/recording/rows.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/recording/status.hpp"

namespace jt::rec {

class RecordingReader;

enum class OpenMode {
  kCreateNew,  ///< fail if the file exists (default: recordings are never overwritten by accident)
  kOverwrite,  ///< delete an existing file (and its -wal/-shm) and start a new recording
  kAppend,     ///< add rows to an existing recording of the current format_version
};

/// SQLite's PRAGMA synchronous. In WAL mode kNormal loses at most the last commits on power loss
/// and never corrupts the file; kFull also syncs each commit (slower on SD cards).
enum class Synchronous { kOff, kNormal, kFull, kExtra };

struct WriterOptions {
  OpenMode mode = OpenMode::kCreateNew;
  Synchronous synchronous = Synchronous::kNormal;
  /// Rows (of all tables together) per transaction; a commit happens when this many are pending.
  /// 0 means commit only on flush() and close().
  std::uint32_t batch_rows = 1024;
  /// Derived outputs (filter, sim, import): write a temporary next to `path` (AtomicOutput,
  /// atomic_file.hpp) that a successful close() moves into place; a failed close(), abandon(),
  /// the destructor or a move onto the writer remove it, and `path` keeps what it had. false
  /// (`run`): rows go into `path` itself, so a kill keeps every committed row. kAppend ignores it.
  bool atomic = false;
  /// How add_estimate() / add_smoothed() store rows: kFull as REAL columns of estimate /
  /// smoothed (exact doubles), kDefault as float32 blocks in estimate_packed / smoothed_packed
  /// (packed.hpp; about 10x smaller). Readers return the same EstimateRow either way.
  EstimateDetail estimate_detail = EstimateDetail::kFull;
  /// SQLite page size of a new file (a power of 2, 512 to 65536). 8 KiB costs about a tenth
  /// less CPU per row than SQLite's 4 KiB; 4 KiB suits many small commits (a paced `run`),
  /// each of which rewrites the partly filled last page of every growing table.
  std::uint32_t page_size_bytes = 8192;
  /// The files the output is made from: open() refuses (kOutputRefused) when `path` is one of
  /// them (same device and inode), before anything is opened for writing.
  std::vector<std::string> inputs;
};

/// Tables copy_from() can copy.
enum CopyTables : unsigned {
  kCopyMeta = 1u << 0,
  kCopyImu = 1u << 1,
  kCopyTruth = 1u << 2,
  kCopyEstimate = 1u << 3,
  kCopySmoothed = 1u << 4,
  kCopyEvent = 1u << 5,
  kCopySegment = 1u << 6,
  kCopyJump = 1u << 7,
  kCopyTruthJump = 1u << 8,
  // kCopyEstimate / kCopySmoothed also copy their packed tables.
};

class RecordingWriter {
 public:
  RecordingWriter();
  /// close()s; call close() yourself to see its Status. An atomic writer abandon()s instead: an
  /// output is only moved into place by a close() the caller sees succeed.
  ~RecordingWriter();
  RecordingWriter(RecordingWriter&&) noexcept;
  RecordingWriter& operator=(RecordingWriter&&) noexcept;
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  /// Creates (or, with kAppend, opens) the recording at `path`: schema, WAL journal, prepared
  /// inserts. A new file gets meta format_version, created_utc, units, axis_convention and
  /// software_version.
  Status open(const std::string& path, const WriterOptions& options = {});

  /// Inserts or replaces one meta key. format_version is managed by the writer and refused.
  /// Doubles are stored in shortest round-trip form ("0.1", "nan", "inf").
  Status set_meta(std::string_view key, std::string_view value);
  Status set_meta(std::string_view key, const char* value);
  Status set_meta(std::string_view key, double value);
  /// Any integer type (int, std::int64_t, unsigned, bool as 0/1), written in decimal.
  template <class I, std::enable_if_t<std::is_integral_v<I>, int> = 0>
  Status set_meta(std::string_view key, I value) {
    return set_meta(key, std::string_view(std::to_string(value)));
  }
  /// Writes every jt::SensorErrors field as its own key (sensor_error_meta_keys()).
  Status set_true_sensor_errors(const jt::SensorErrors& errors);

  Status add_imu(const jt::ImuSample& sample);
  Status add_truth(const jt::TruthSample& truth);
  Status add_estimate(const EstimateRow& row);
  Status add_smoothed(const EstimateRow& row, std::int64_t segment_id);
  Status add_event(std::int64_t time_ns, std::string_view kind, std::string_view text);
  Status add_segment(const SegmentRow& segment);
  /// A detected jump (table `jump`) or a true one (table `truth_jump`, the simulator's).
  Status add_jump(const JumpRow& jump);
  Status add_truth_jump(const JumpRow& jump);

  /// Copies the selected tables of `source` into this recording with INSERT ... SELECT inside
  /// SQLite (fast: no rows pass through C++). Meta keys of the source replace keys of the same
  /// name here, except format_version and created_utc; call set_meta() afterwards to override.
  /// Refuses to copy a data table into one that already has rows, and a file into itself.
  /// Sources of an older format_version are accepted; tables they lack are skipped.
  Status copy_from(const RecordingReader& source,
                   unsigned tables = kCopyMeta | kCopyImu | kCopyTruth | kCopyTruthJump);

  /// Commits the rows added so far.
  Status flush();
  /// Drops the rows added since the last commit (after a failed insert or commit, e.g. a full
  /// disk: SQLite may or may not have rolled back by itself). The writer stays open.
  Status rollback();
  /// Commits and closes (atomic: then moves the file into place). Safe to call twice; the writer
  /// can then open() another file. A failure: the rows not committed are lost (atomic: the whole
  /// temporary is removed).
  Status close();
  /// Closes without committing the pending rows (atomic: removes the temporary, `path` keeps
  /// what it had). For a caller that stops on an error.
  void abandon();

  bool is_open() const;
  const std::string& path() const;
  /// Rows added but not yet committed (packed rows still buffered included).
  std::uint64_t pending_rows() const;

  struct Impl;

 private:
  Status add_jump_to(Table table, const JumpRow& jump);
  std::unique_ptr<Impl> impl_;
};

/// The `filter` command's first step: copies meta, imu and truth of `source` into `dest`.
Status copy_meta_truth_imu(const RecordingReader& source, RecordingWriter& dest);

}  // namespace jt::rec
