// The per-sample pipeline of `jumptrack filter` and `jumptrack run`: rest
// detection on bias-corrected samples, the float EKF, and one estimate row per sample.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "jumptrack/app/config.hpp"
#include "jumptrack/core/body_rest_detector.hpp"
#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/history.hpp"
#include "jumptrack/core/rest_detector.hpp"
#include "jumptrack/core/segmenter.hpp"
#include "jumptrack/core/smoother.hpp"
#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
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
  std::size_t body_rest_samples = 0;  ///< of rest_samples: a body at rest (soft v = 0)
  std::size_t waited_samples = 0;     ///< not filtered: before the first quiet window (init)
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

/// An event of the per-sample path: fixed size, `kind` a string literal, so that the
/// real-time thread can report without allocating.
struct StreamEvent {
  std::int64_t time_ns = 0;
  const char* kind = "";
  char text[224] = {};
};

/// The live estimate of one sample, in the filter's float.
struct LiveEstimate {
  std::uint64_t index = 0;  ///< sample index of the run (0, 1, ...)
  std::int64_t time_ns = 0;
  float x[state::kSize] = {};
  float var[state::kSize] = {};       ///< diagonal of P
  std::uint32_t status = 0;           ///< fusion status bits (kStatus*)
  bool at_rest = false;               ///< the rest decision used for this sample
  RestKind rest = RestKind::kMoving;  ///< which rest (still: v = w = 0; body: a soft v = 0)
};

/// A closed movement to smooth: sample indices [first, last] held in the history.
using SegmentJob = SegmentClose;

/// Where the streaming pipeline's outputs go (called on the thread that calls push()).
class StreamSink {
 public:
  virtual ~StreamSink() = default;
  virtual void on_estimate(const LiveEstimate& estimate) = 0;
  virtual void on_event(const StreamEvent& event) = 0;
  /// A movement closed; its entries stay in the history until the smoother is done with them.
  virtual void on_segment(const SegmentJob& job) = 0;
};

/// The per-sample path of `jumptrack filter` and `jumptrack run` as a step function: push one
/// sample, get its estimate. Two fixed delays: the first init.duration_s of samples are held
/// until the initial tilt and gyro bias are known, and the rest detector runs
/// lookahead_samples ahead of the filter (a small delay line). With the smoother on, each
/// filtered sample goes into the history ring and the movement segmenter, whose closed
/// segments go to StreamSink::on_segment. No heap after construction.
class StreamingPipeline {
 public:
  /// `max_init_samples`: how many samples the initialisation interval can hold (beyond that
  /// the filter initialises from those held). `history_headroom`: ring entries beyond
  /// smoother.capacity_samples, for a smoother that runs on another thread (0 when it runs
  /// inside on_segment).
  StreamingPipeline(const AppConfig& config, std::size_t max_init_samples,
                    std::size_t history_headroom);

  void push(const jt::ImuSample& sample, StreamSink& sink);
  /// End of data: filters the samples still delayed and closes an open movement.
  void finish(StreamSink& sink);

  /// Rest flags per sample index instead of the detector's (must outlive the run); null: off.
  void set_rest_override(const std::vector<bool>* at_rest) { rest_override_ = at_rest; }

  const HistoryRing& history() const { return history_; }
  HistoryRing& history() { return history_; }
  const PipelineSummary& summary() const { return summary_; }
  /// Counted by the caller's smoother (the pipeline only closes segments).
  PipelineSummary& summary() { return summary_; }
  const Ekf& ekf() const { return ekf_; }

 private:
  void initialise(StreamSink& sink);
  /// Initialises from the held interval, then filters it.
  void start_filter(StreamSink& sink);
  /// Filters the oldest sample of the delay line.
  void filter_delayed(StreamSink& sink);
  void feed_detector(const jt::ImuSample& s);
  /// While waiting for a quiet start: whether the held window is quiet (init.quiet_*).
  bool init_window_quiet() const;
  void filter_one(const jt::ImuSample& s, StreamSink& sink);
  /// The segmenter's events (with their text) and its closed segment, in that order.
  void report(const SegmenterStep& step, StreamSink& sink);

  AppConfig config_;
  Ekf ekf_;
  RestDetector detector_;
  BodyRestDetector body_detector_;  ///< raw samples, no estimate: quiet standing
  HistoryRing history_;
  std::size_t segment_limit_;  ///< longest segment smoothed at once (smoother.capacity_samples)
  MovementSegmenter segmenter_;
  PipelineSummary summary_;
  const std::vector<bool>* rest_override_ = nullptr;

  // initialisation interval
  std::vector<jt::ImuSample> init_;  ///< reserved at construction
  std::size_t init_max_ = 1;
  bool initialised_ = false, any_sample_ = false;
  bool waiting_ = false;       ///< the first window was not quiet: init_ is a ring, sliding on
  std::size_t init_head_ = 0;  ///< oldest sample of the ring while waiting_
  std::int64_t wait_start_ns_ = 0;
  std::int64_t first_ns_ = 0;
  // detector delay line
  static constexpr std::size_t kDelay = RestDetector::kMaxWindow + 1;
  jt::ImuSample delay_[kDelay];
  std::size_t delay_head_ = 0, delay_size_ = 0, lookahead_ = 0;
  jt::ImuSample detector_prev_;  ///< the last sample the detector saw
  bool detector_any_ = false;
  // filter
  std::uint64_t next_index_ = 0;
  std::int64_t previous_ns_ = 0;
  jt::ImuSample filter_prev_;  ///< the last sample filtered (exact copies are not fused again)
  unsigned previous_status_ = 0;
};

/// The RTS pass over one closed segment from the history, with the divergence guard, into
/// `seg` (rows reused: no allocation once they have held the longest segment).
/// Returns false when the segment's entries are no longer held (nothing written).
bool smooth_segment(RtsSmoother& smoother, const HistoryRing& history, const SegmentJob& job,
                    SmoothedSegment& seg, PipelineEvent* rejected_event);

class Pipeline {
 public:
  using EstimateFn = std::function<void(const rec::EstimateRow&)>;
  using EventFn = std::function<void(const PipelineEvent&)>;
  using SegmentFn = std::function<void(const SmoothedSegment&)>;

  explicit Pipeline(const AppConfig& config);

  /// Runs over a whole recording (samples in time order). With the smoother enabled, each
  /// movement (rest -> moving -> rest, plus margins) is smoothed when it closes, and handed to
  /// on_segment; the forward filter never waits for more than that call.
  PipelineSummary run(const std::vector<jt::ImuSample>& imu, const EstimateFn& on_estimate,
                      const EventFn& on_event, const SegmentFn& on_segment = nullptr);

  /// Rest flags to use instead of the detector's, one per sample of the next run() (e.g. a
  /// dataset's own zero-velocity labels, for a filter-only comparison). Empty: the detector.
  void set_rest_override(std::vector<bool> at_rest) { rest_override_ = std::move(at_rest); }

 private:
  AppConfig config_;
  std::vector<bool> rest_override_;
};

/// The estimate row of the recording from a live estimate.
rec::EstimateRow to_row(const LiveEstimate& e);

}  // namespace jt::app
