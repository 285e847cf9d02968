// The per-sample pipeline of `jumptrack filter` and `jumptrack run`: rest
// detection on bias-corrected samples, the float EKF, and one estimate row per sample.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "jumptrack/app/config.hpp"
#include "jumptrack/core/ekf.hpp"
#include "jumptrack/core/rest_detector.hpp"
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
  float var[state::kSize] = {};  ///< diagonal of P
  std::uint32_t status = 0;      ///< fusion status bits (kStatus*)
  bool at_rest = false;          ///< the rest decision used for this sample
};

/// A closed movement to smooth: sample indices [first, last] held in the history.
struct SegmentJob {
  std::int64_t id = 0;
  std::uint64_t first = 0, last = 0;
  bool truncated = false;
};

/// The filter history the smoother reads (x, P and the fusion status per sample), written by
/// the forward filter and read by the smoother, possibly on another thread:
///  - the writer stores an entry, then publishes the new count (release); a reader's holds()
///    loads it (acquire), so an entry it sees held is completely written;
///  - segments handed to a reader are pinned: note_handed(first) by the writer, note_done() by
///    the reader when it no longer reads them (release / acquire). The writer never overwrites
///    a pinned entry; when it would, it leaves that slot alone (a hole: hole_last()), and the
///    segment logic starts no segment before the hole. So the ring needs capacity = longest
///    segment + the samples that arrive while the smoother is busy (the headroom).
class SharedHistory {
 public:
  static constexpr std::size_t kMaxPinned = 256;  ///< segments handed and not yet done

  explicit SharedHistory(std::size_t capacity);

  std::size_t capacity() const { return capacity_; }
  std::uint64_t total_pushed() const { return total_.load(std::memory_order_acquire); }
  bool holds(std::uint64_t index) const {
    const std::uint64_t total = total_pushed();
    return index < total && total - index <= capacity_;
  }
  const HistoryEntry& at(std::uint64_t index) const { return entries_[slot(index)]; }
  std::uint32_t status(std::uint64_t index) const { return status_[slot(index)]; }

  // Writer side.
  void clear();
  /// Appends one entry. false: the slot was pinned and left alone (the index became a hole).
  bool push(std::int64_t time_ns, float dt_s, const Ekf::StateVec& x, const Ekf::StateMat& P,
            std::uint32_t status);
  /// The last index not stored because of a pin (none: no_hole()).
  std::uint64_t hole_last() const { return hole_last_; }
  bool has_hole() const { return has_hole_; }
  /// Entries not stored because of a pin, since clear().
  std::uint64_t holes() const { return holes_; }
  /// A segment from `first` was handed to the reader. false: too many pinned (not pinned).
  bool note_handed(std::uint64_t first);

  // Reader side: the oldest handed segment is finished.
  void note_done() { done_.fetch_add(1, std::memory_order_release); }

 private:
  std::size_t slot(std::uint64_t index) const { return static_cast<std::size_t>(index % capacity_); }

  std::size_t capacity_;
  std::unique_ptr<HistoryEntry[]> entries_;
  std::unique_ptr<std::uint32_t[]> status_;
  std::atomic<std::uint64_t> total_{0};
  std::uint64_t hole_last_ = 0;
  bool has_hole_ = false;
  std::uint64_t holes_ = 0;
  std::uint64_t pinned_first_[kMaxPinned] = {};
  std::uint64_t handed_ = 0;
  std::atomic<std::uint64_t> done_{0};
};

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
/// lookahead_samples ahead of the filter (a small delay line). No heap after construction.
class StreamingPipeline {
 public:
  /// `max_init_samples`: how many samples the initialisation interval can hold (beyond that
  /// the filter initialises from those held). `history_headroom`: ring entries beyond
  /// smoother.capacity_samples, for a smoother that runs on another thread (0 when it runs
  /// inside on_segment).
  StreamingPipeline(const AppConfig& config, std::size_t max_init_samples, std::size_t history_headroom);

  void push(const jt::ImuSample& sample, StreamSink& sink);
  /// End of data: filters the samples still delayed and closes an open movement.
  void finish(StreamSink& sink);

  /// Rest flags per sample index instead of the detector's (must outlive the run); null: off.
  void set_rest_override(const std::vector<bool>* at_rest) { rest_override_ = at_rest; }

  const SharedHistory& history() const { return history_; }
  SharedHistory& history() { return history_; }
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
  void filter_one(const jt::ImuSample& s, StreamSink& sink);
  void close(std::uint64_t first, std::uint64_t last, bool truncated, StreamSink& sink);

  AppConfig config_;
  Ekf ekf_;
  RestDetector detector_;
  SharedHistory history_;
  std::size_t segment_limit_;  ///< longest segment smoothed at once (smoother.capacity_samples)
  PipelineSummary summary_;
  const std::vector<bool>* rest_override_ = nullptr;

  // initialisation interval
  std::vector<jt::ImuSample> init_;  ///< reserved at construction
  std::size_t init_max_ = 1;
  bool initialised_ = false, any_sample_ = false;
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
  jt::ImuSample filter_prev_;     ///< the last sample filtered (exact copies are not fused again)
  unsigned previous_status_ = 0;
  // segments
  bool moving_ = false, open_ = false, before_first_rest_ = true, first_truncated_ = false;
  std::uint64_t segment_first_ = 0, rest_since_ = 0, previous_last_ = 0;
  bool any_closed_ = false;
  std::int64_t rest_start_ns_ = 0;
  std::int64_t segments_closed_ = 0;
};

/// The RTS pass over one closed segment from the history, with the divergence guard, into
/// `seg` (rows reused: no allocation once they have held the longest segment).
/// Returns false when the segment's entries are no longer held (nothing written).
bool smooth_segment(RtsSmoother& smoother, const SharedHistory& history, const SegmentJob& job,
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
