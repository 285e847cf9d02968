// The use cases of the jumptrack program as library functions: one per subcommand. The CLI
// (firmware/src/cli/) parses its options into a request, calls the use case and prints the
// report; the tests call the same functions. A failed use case returns the one-line message the
// CLI prints after "jumptrack: ".
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <map>
#include <string>
#include <vector>

#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/app/config.hpp"
#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/analysis/jump_metrics.hpp"
#include "jumptrack/app/live_calibration.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/app/run_loop.hpp"
#include "jumptrack/core/result.hpp"
#include "jumptrack/analysis/allan.hpp"
#include "jumptrack/analysis/calibration.hpp"
#include "jumptrack/datasets/import.hpp"
#include "jumptrack/recording/rows.hpp"
#include "jumptrack/recording/writer.hpp"
#include "jumptrack/core/constants.hpp"
#include "jumptrack/core/jump_detector.hpp"

namespace jt::app {

/// The version written to the recordings' meta (software_version, filter_software_version).
const char* software_version();

/// Writer options of outputs made from other files (sim, filter): no sync per commit, atomic (a
/// temporary moved into place by a successful close: recording/atomic_file.hpp), refused when
/// the output is one of `inputs`.
rec::WriterOptions derived_output_options(bool overwrite, std::vector<std::string> inputs = {});

/// A failed read of an input file: kBadInput (exit 3) unless it already has a category other
/// than kFailed.
Status input_failure(Status s);
/// The time of the first IMU sample of an open recording (0 when it has none): the origin of the
/// times that `segments` and `jumps` print.
Result<std::int64_t> first_imu_time_ns(const rec::RecordingReader& reader);
/// `s` with "`prefix`" before its message, its category (and a HAL cause's exit code) kept.
Status with_context(Status s, const std::string& prefix);

// ---- filter ---------------------------------------------------------------------------------

struct FilterRequest {
  std::string in, out;
  AppConfig config;  ///< --config with --set applied
  bool overwrite = false;
  bool no_smoother = false;
  bool calibration_from_truth = false;
  bool rest_from_truth = false;
  std::string calibration;           ///< --calibration FILE
  bool calibrate = false;            ///< --calibrate: from the recording's own static phases
  bool original_derivation = false;  ///< the seed's filter as printed
  double max_temperature_diff_c = 10.0;
  /// Called while the use case runs (each may be empty).
  std::function<void(const std::string&)> note;     ///< a line of the summary (stdout)
  std::function<void(const std::string&)> warning;  ///< a warning (stderr)
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< every 50000 samples
};

struct FilterReport {
  std::string out;
  PipelineSummary summary;
  std::vector<rec::JumpRow> jumps;  ///< as written to table `jump`
};

/// jumptrack filter: calibration (file, self or truth), rest labels, the pipeline, and the
/// output recording with the input's tables, the estimates and the filter meta.
Result<FilterReport> filter_recording(const FilterRequest& request);

/// One input of filter_recordings() and what became of it.
struct FilterBatchItem {
  std::string in, out;
  Result<FilterReport> result = Status::failure("not run");
  std::vector<std::string> warnings;  ///< the run's warnings, in order
};

/// The recordings a batch filter reads: every file given, and for a directory its *.db files
/// (sorted by name, not recursive). Fails naming what is neither, or a directory without any.
Result<std::vector<std::string>> batch_filter_inputs(const std::vector<std::string>& paths);

/// jumptrack filter A.db B.db ... -o DIR: filter_recording() of each input (`request` with in and
/// out replaced: out = DIR/<input's file name>) on `jobs` threads, one recording per thread.
/// Creates DIR. Fails (nothing run) when DIR cannot be made or two inputs share a file name;
/// else one item per input, in input order, each with its own result: a failing input does not
/// stop the others.
Result<std::vector<FilterBatchItem>> filter_recordings(const FilterRequest& request,
                                                       const std::vector<std::string>& inputs,
                                                       const std::string& out_dir, unsigned jobs);

// ---- sim ------------------------------------------------------------------------------------

struct SimRequest {
  std::string out;
  std::vector<std::string> inputs;  ///< files read (--config): the output must not be one
  AppConfig config;                 ///< with the command's options applied to config.sim
  bool ideal = false;
  std::optional<std::string> through_chip;  ///< icm42688 | mpu6050
  bool overwrite = false;
};

struct SimReport {
  std::size_t samples = 0;         ///< in the recording
  std::size_t truth_rows = 0;      ///< simulated
  std::string chip;                ///< empty: not through a chip
  std::uint64_t lost_samples = 0;  ///< by the chip
  std::size_t chip_events = 0;
};

Result<SimReport> simulate_recording(const SimRequest& request);

// ---- import ---------------------------------------------------------------------------------

struct ImportRequest {
  std::string format, out;
  std::vector<std::string> inputs;
  std::vector<std::string> meta;  ///< KEY=VALUE
  std::string rest_label = "shoe";
  std::vector<std::string> columns;  ///< SOURCE=NAME (csv)
  std::optional<double> accel_scale, rate_scale;
  bool overwrite = false;
};

Result<rec::ImportSummary> import_recording(const ImportRequest& request);

// ---- eval -----------------------------------------------------------------------------------

struct EvalRequest {
  std::string in;
  Alignment alignment = Alignment::kFirst;
};

struct EvalReport {
  /// False: no truth rows, only the dataset metric (x-io); `filtered` is then empty.
  bool has_truth = true;
  std::string truth_fields;  ///< meta truth_fields ("truth_fields not set" when absent)
  EvalResult filtered;
  std::optional<EvalResult> smoothed;
  std::optional<DatasetReport> dataset;
};

Result<EvalReport> evaluate_recording(const EvalRequest& request);
/// `jumptrack eval --json` (docs/eval.md), without the newline.
std::string evaluation_to_json(const EvalReport& report);
/// `jumptrack eval`'s table.
std::string evaluation_to_table(const EvalReport& report);

// ---- export, segments -------------------------------------------------------------------------

/// The CSV files written, one per table.
Result<std::vector<std::string>> export_recording(const std::string& in, const std::string& dir,
                                                  bool overwrite);

struct SegmentsReport {
  std::vector<rec::SegmentRow> segments;
  std::int64_t t0_ns = 0;  ///< first imu sample: times are relative to it
};

Result<SegmentsReport> segments_of_recording(const std::string& in);

// ---- jumps ----------------------------------------------------------------------------------

/// The jumps of a `filter` run (docs/jumps.md): the JumpDetector over the samples first (raw IMU
/// only), then, while the pipeline runs, the estimate rows around each jump (filtered, and the
/// smoothed ones of a segment that holds its flight); measure() after the run.
class JumpCollector {
 public:
  JumpCollector(const std::vector<jt::ImuSample>& imu, const AppConfig& config,
                double gravity_mps2);
  void add_estimate(const rec::EstimateRow& row);
  void add_segment(const SmoothedSegment& segment);
  /// One row per detected jump, in take-off order: from the smoothed rows where the flight was
  /// smoothed (smoothed = 1), else from the filtered ones.
  std::vector<rec::JumpRow> measure() const;
  const std::vector<JumpDetection>& detections() const { return detections_; }

 private:
  struct Window {
    std::int64_t from_ns = 0, to_ns = 0;
    std::vector<rec::EstimateRow> filtered;
    /// Smoothed rows of every segment that overlaps the window, by time (a later segment's row
    /// replaces an earlier one's at the same time).
    std::map<std::int64_t, rec::EstimateRow> smoothed;
    bool flight_smoothed = false;  ///< one smoothed segment holds the whole flight
  };
  std::vector<JumpDetection> detections_;
  std::vector<Window> windows_;
  std::size_t first_open_ = 0;
  JumpMetricOptions options_;
};

/// The JumpDetector over a whole recording's samples.
std::vector<JumpDetection> detect_jumps(const std::vector<jt::ImuSample>& imu,
                                        const JumpsConfig& config);

struct JumpsReport {
  std::vector<rec::JumpRow> jumps, truth;
  std::int64_t t0_ns = 0;  ///< first imu sample: times are relative to it
  double nominal_rate_hz = std::numeric_limits<double>::quiet_NaN();  ///< meta; NaN when absent
  bool sigmas_filtered = false;  ///< meta smoother_covariance = "filtered"
};

/// `jumptrack jumps IN`: the jump rows (and truth_jump rows) of a filtered or `run` recording.
/// A recording without jump rows that was never filtered: kFailed (run `jumptrack filter` first).
Result<JumpsReport> jumps_of_recording(const std::string& in);

// ---- calibrate ------------------------------------------------------------------------------

struct CalibrateRequest {
  std::string in, out = "calibration.toml";
  bool observable_only = false, misalignment = false, overwrite = false;
  double gravity_mps2 = kStandardGravity_mps2, min_static_s = 1.0;
  // --live
  std::uint64_t seed = 1;
  std::string config;  ///< the board's sensor ([device] of this file)
  std::string source;  ///< replay:REC.db
  double timeout_s = 600.0;
  /// --live: each event of the state machine, and a source's events (as text).
  std::function<void(const LiveEvent&)> live_event;
  std::function<void(const std::string&)> source_event;
};

struct CalibrateReport {
  CalibrationRecord record;  ///< as written to `out`
  calib::CalibrationResult result;
};

/// jumptrack calibrate IN: the fit of a recording's static poses, written to `out`.
Result<CalibrateReport> calibrate_recording(const CalibrateRequest& request);
/// jumptrack calibrate --live: a simulated person, a replayed recording or the board's sensor.
Result<CalibrateReport> calibrate_live(const CalibrateRequest& request);

// ---- allan ----------------------------------------------------------------------------------

struct AllanRequest {
  std::string in, out;
  std::vector<std::string> axes;
  bool overwrite = false;
  std::optional<double> begin_s, end_s;
  int points_per_decade = 10;
};

/// A filter configuration key computed from the curves.
struct NoiseKey {
  std::string section, key, comment;
  double value = 0.0;
};

struct AllanReport {
  allan::Analysis analysis;
  std::vector<NoiseKey> keys;
};

/// jumptrack allan: the curves and noise terms; writes the noise section to `out` when set.
Result<AllanReport> allan_recording(const AllanRequest& request);
/// `jumptrack allan --json`.
std::string allan_to_json(const AllanRequest& request, const AllanReport& report);

// ---- run ------------------------------------------------------------------------------------

struct RunRequest {
  AppConfig config;  ///< --config with --set and --stream-rate-hz applied
  std::string out, source;
  bool as_fast_as_possible = false;
  double duration_s = 0.0;
  bool stream = false;
  bool status_line = false;  ///< the live status line on stderr (a terminal)
  const std::atomic<bool>* stop = nullptr;
  /// Called once the source is open and the output name chosen, just before the loop starts
  /// (the CLI installs its signal handlers there).
  std::function<void()> before_loop;
  /// An informational line (stderr), e.g. the calibration applied.
  std::function<void(const std::string&)> note;
};

struct RunReport {
  std::string first;  ///< the first recording file
  RunResult result;
};

/// jumptrack run: the board program (docs/run.md) on a device, simulated or replayed source.
Result<RunReport> run_device(const RunRequest& request);

}  // namespace jt::app
