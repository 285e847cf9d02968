// The per-sample pipeline of `jumptrack filter` (and later of `jumptrack run`): rest
// detection on bias-corrected samples, the float EKF, and one estimate row per sample.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "jumptrack/app/config.hpp"
#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/rest_detector.hpp"
#include "jumptrack/core/smoother.hpp"
#include "jumptrack/core/truth.hpp"
#include "jumptrack/hal/imu_sample.hpp"
#include "jumptrack/recording/rows.hpp"

namespace jt::app {

struct PipelineEvent {
  std::int64_t time_ns;
  std::string kind;
  std::string text;
};

struct PipelineSummary {
  std::size_t samples = 0;
  std::size_t segments = 0;
  std::size_t rejected_segments = 0;  ///< smoothing rejected by the divergence guard
  std::size_t rest_samples = 0;
  std::size_t rejected_samples = 0;
  std::size_t duplicate_samples = 0;  ///< exact copies of the previous sample, not fused again
  FilterCounters counters;
};

/// Sets x0 and a small P0 of the sensor-error states from known errors (the simulator's
/// truth, or a calibration): sigma of 1 % of the seed's P0.
void apply_known_sensor_errors(const SensorErrors& errors, FilterParams& params);

/// The seed's filter as printed (`jumptrack filter --original-derivation`,
/// docs/seed-vs-calibrated.md): its Jacobians (ModelVariant::kOriginalDerivation), its x0 and P0,
/// and no initialisation from the first rest (the seed assumes q0 known, b_w = 0 +- 5 deg/s).
void apply_original_derivation(AppConfig& config);

/// One closed movement: rows in time order, sample indices [first, last] of the run.
struct SmoothedSegment {
  std::int64_t id;
  std::uint64_t first, last;
  std::vector<rec::EstimateRow> rows;  ///< smoothed; the filtered ones when !smoothed
  bool truncated;  ///< longer than the history ring: only its last part was smoothed
  bool smoothed;   ///< false: the RTS pass diverged and was rejected (event smoother_rejected)
  rec::SegmentRow summary;  ///< summarize_segment() of rows
};

class Pipeline {
 public:
  using EstimateFn = std::function<void(const rec::EstimateRow&)>;
  using EventFn = std::function<void(const PipelineEvent&)>;
  using SegmentFn = std::function<void(const SmoothedSegment&)>;

  explicit Pipeline(const AppConfig& config);

  /// Runs over a whole recording (samples in time order). With the smoother enabled, each
  /// movement (rest -> moving -> rest, plus margins) is smoothed when it closes, and handed to
  /// on_segment; the forward filter never waits for more than that call.
  PipelineSummary run(const std::vector<hal::ImuSample>& imu, const EstimateFn& on_estimate,
                      const EventFn& on_event, const SegmentFn& on_segment = nullptr);

  /// Rest flags to use instead of the detector's, one per sample of the next run() (e.g. a
  /// dataset's own zero-velocity labels, for a filter-only comparison). Empty: the detector.
  void set_rest_override(std::vector<bool> at_rest) { rest_override_ = std::move(at_rest); }

 private:
  void initialise(const std::vector<hal::ImuSample>& imu, const EventFn& on_event);
  void close_segment(std::uint64_t first, std::uint64_t last, bool truncated, const SegmentFn& on_segment,
                     const EventFn& on_event, PipelineSummary& summary);

  AppConfig config_;
  Ekf ekf_;
  RestDetector detector_;
  HistoryRing ring_;
  RtsSmoother smoother_;
  std::vector<std::uint32_t> status_ring_;  ///< fusion status per ring entry (same indexing)
  std::vector<bool> rest_override_;
};

}  // namespace jt::app
