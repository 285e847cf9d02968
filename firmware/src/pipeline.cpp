#include "jumptrack/app/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "jumptrack/analysis/segment_summary.hpp"

namespace jt::app {

namespace {
bool same_sample(const jt::ImuSample& a, const jt::ImuSample& b) {
  for (int i = 0; i < 3; ++i) {
    if (a.accel_sensor_mps2[i] != b.accel_sensor_mps2[i] ||
        a.rate_sensor_radps[i] != b.rate_sensor_radps[i])
      return false;
  }
  return a.time_ns == b.time_ns;
}
}  // namespace

using namespace jt::state;

namespace {
Vec3<float> vec(const float v[3]) { return Vec3<float>(v[0], v[1], v[2]); }
}  // namespace

void apply_known_sensor_errors(const SensorErrors& errors, FilterParams& params) {
  const InitialState seed_defaults;
  InitialState& init = params.initial;
  for (int i = 0; i < 3; ++i) {
    init.bias_accel_mps2.value[i] = errors.bias_accel_mps2[i];
    init.bias_rate_radps.value[i] = errors.bias_rate_radps[i];
    init.scale_accel.value[i] = errors.scale_accel[i];
    init.bias_accel_mps2.sigma[i] = 0.01 * seed_defaults.bias_accel_mps2.sigma[i];
    init.bias_rate_radps.sigma[i] = 0.01 * seed_defaults.bias_rate_radps.sigma[i];
    init.scale_accel.sigma[i] = 0.01 * seed_defaults.scale_accel.sigma[i];
  }
}

void apply_original_derivation(AppConfig& config) {
  config.filter.variant = ModelVariant::kOriginalDerivation;
  config.filter.initial = InitialState();  // the defaults are the seed's x0 and P0
  config.init.align_from_rest = false;
  config.init.gyro_bias_from_first_rest = false;
}

rec::EstimateRow to_row(const LiveEstimate& e) {
  rec::EstimateRow row;
  row.time_ns = e.time_ns;
  for (int i = 0; i < kSize; ++i) {
    row.state[i] = static_cast<double>(e.x[i]);
    row.var[i] = static_cast<double>(e.var[i]);
  }
  row.zero_velocity = (e.status & kStatusZeroVelocity) != 0;
  row.status = e.status;
  return row;
}

namespace {
void set_event(StreamEvent& e, std::int64_t time_ns, const char* kind) {
  e.time_ns = time_ns;
  e.kind = kind;
  e.text[0] = '\0';
}
}  // namespace

namespace {
SegmenterParams segmenter_params(const AppConfig& config) {
  SegmenterParams p;
  p.margin_s = config.smoother.margin_s;
  p.rest_window_samples = config.rest.window_samples;
  p.min_rest_s = config.rest.min_rest_s;
  p.capacity_samples =
      config.smoother.enabled ? static_cast<std::size_t>(config.smoother.capacity_samples) : 1;
  return p;
}
}  // namespace

StreamingPipeline::StreamingPipeline(const AppConfig& config, std::size_t max_init_samples,
                                     std::size_t history_headroom)
    : config_(config),
      ekf_(config.filter),
      detector_(config.rest),
      body_detector_(config.body_rest),
      history_(config.smoother.enabled
                   ? static_cast<std::size_t>(config.smoother.capacity_samples) + history_headroom
                   : 1),
      segment_limit_(
          config.smoother.enabled ? static_cast<std::size_t>(config.smoother.capacity_samples) : 1),
      segmenter_(segmenter_params(config)),
      lookahead_(static_cast<std::size_t>(
          std::clamp(config.rest.lookahead_samples, 0, RestDetector::kMaxWindow))) {
  init_max_ = std::max<std::size_t>(1, max_init_samples);
  init_.reserve(init_max_);
  ekf_.reset();
  detector_.reset();
  body_detector_.reset();
  initialised_ = !config_.init.align_from_rest && !config_.init.gyro_bias_from_first_rest;
}

void StreamingPipeline::initialise(StreamSink& sink) {
  initialised_ = true;
  Vec3<double> sum_a = Vec3<double>::Zero(), sum_w = Vec3<double>::Zero();
  Vec3<double> sum_w2 = Vec3<double>::Zero();
  std::size_t n = 0;
  for (const auto& s : init_) {
    const Vec3<double> a = vec(s.accel_sensor_mps2).cast<double>();
    const Vec3<double> w = vec(s.rate_sensor_radps).cast<double>();
    if (!a.allFinite() || !w.allFinite()) continue;
    sum_a += a;
    sum_w += w;
    sum_w2 += w.cwiseAbs2();
    ++n;
  }
  if (n == 0) return;
  const Vec3<double> mean_w = sum_w / static_cast<double>(n);
  const double rate_spread =
      std::sqrt(std::max(0.0, (sum_w2 / static_cast<double>(n) - mean_w.cwiseAbs2()).sum()));
  if (rate_spread > 0.05) {
    StreamEvent e;
    set_event(e, init_.front().time_ns, "init");
    std::snprintf(e.text, sizeof e.text,
                  "the first %.2f s are not at rest (rate spread %.3f rad/s): initial tilt and "
                  "gyro bias may be wrong; start recordings with the sensor held still",
                  config_.init.duration_s, rate_spread);
    sink.on_event(e);
  }
  Ekf::StateVec x = ekf_.x();
  if (config_.init.gyro_bias_from_first_rest) x.segment<3>(kBiasRate.offset) = mean_w.cast<float>();
  ekf_.set_state(x, ekf_.P());
  if (config_.init.align_from_rest)
    ekf_.align_from_rest((sum_a / static_cast<double>(n)).cast<float>());
}

// The detector sees samples corrected by the current bias and scale estimates.
void StreamingPipeline::feed_detector(const jt::ImuSample& s) {
  if (detector_any_ && same_sample(s, detector_prev_)) return;  // no new measurement (filter_one)
  const Ekf::StateVec& x = ekf_.x();
  const Vec3<float> accel_corrected = (vec(s.accel_sensor_mps2) - x.segment<3>(kBiasAccel.offset))
                                          .cwiseQuotient(x.segment<3>(kScaleAccel.offset));
  const Vec3<float> rate_corrected = vec(s.rate_sensor_radps) - x.segment<3>(kBiasRate.offset);
  const std::int64_t before_ns = detector_any_ ? detector_prev_.time_ns : s.time_ns;
  detector_any_ = true;
  detector_prev_ = s;
  const float dt_s = std::min(static_cast<float>(static_cast<double>(s.time_ns - before_ns) * 1e-9),
                              static_cast<float>(config_.filter.safeguards.max_dt_s));
  detector_.update(accel_corrected, rate_corrected, dt_s);
  if (config_.body_rest.enabled)
    body_detector_.update(vec(s.accel_sensor_mps2), vec(s.rate_sensor_radps), dt_s);
}

bool StreamingPipeline::init_window_quiet() const {
  Vec3<double> sum_a = Vec3<double>::Zero(), sum_a2 = Vec3<double>::Zero();
  Vec3<double> sum_w = Vec3<double>::Zero(), sum_w2 = Vec3<double>::Zero();
  std::size_t n = 0;
  for (const auto& s : init_) {
    const Vec3<double> a = vec(s.accel_sensor_mps2).cast<double>();
    const Vec3<double> w = vec(s.rate_sensor_radps).cast<double>();
    if (!a.allFinite() || !w.allFinite()) return false;
    sum_a += a;
    sum_a2 += a.cwiseAbs2();
    sum_w += w;
    sum_w2 += w.cwiseAbs2();
    ++n;
  }
  if (n < 2) return false;
  const double inv_n = 1.0 / static_cast<double>(n);
  auto spread = [&](const Vec3<double>& sum, const Vec3<double>& sum2) {
    return std::sqrt(std::max(0.0, (sum2 * inv_n - (sum * inv_n).cwiseAbs2()).sum()));
  };
  return spread(sum_w, sum_w2) <= config_.init.quiet_rate_spread_radps &&
         spread(sum_a, sum_a2) <= config_.init.quiet_accel_spread_mps2;
}

void StreamingPipeline::push(const jt::ImuSample& sample, StreamSink& sink) {
  if (!any_sample_) {
    any_sample_ = true;
    first_ns_ = sample.time_ns;
    previous_ns_ = sample.time_ns;
  }
  if (!initialised_) {
    const std::int64_t end_ns =
        first_ns_ + static_cast<std::int64_t>(config_.init.duration_s * 1e9);
    if (!waiting_ && sample.time_ns <= end_ns && init_.size() < init_max_) {
      init_.push_back(sample);  // within the reserved capacity: no allocation
      return;
    }
    if (!waiting_ && (!config_.init.wait_for_quiet || init_.empty() || init_window_quiet())) {
      start_filter(sink);
    } else {
      // Moving at the start (the sensor being put on): the window slides on, one sample in,
      // the oldest out, until it is quiet; the filter starts there (docs/jumps.md).
      if (!waiting_) {
        waiting_ = true;
        init_head_ = 0;
        wait_start_ns_ = init_.front().time_ns;
      }
      init_[init_head_] = sample;
      init_head_ = (init_head_ + 1) % init_.size();
      ++summary_.waited_samples;
      if (!init_window_quiet()) return;
      std::rotate(init_.begin(), init_.begin() + static_cast<std::ptrdiff_t>(init_head_),
                  init_.end());  // oldest first
      StreamEvent e;
      set_event(e, wait_start_ns_, "init");
      std::snprintf(e.text, sizeof e.text,
                    "the recording starts moving: the filter starts at the first quiet %.2f s, "
                    "%.2f s later (%zu samples before it have no estimate)",
                    config_.init.duration_s,
                    static_cast<double>(init_.front().time_ns - wait_start_ns_) * 1e-9,
                    summary_.waited_samples);
      sink.on_event(e);
      waiting_ = false;
      previous_ns_ = init_.front().time_ns;  // the first step is from the window's first sample
      start_filter(sink);
      return;
    }
  }
  // The detector runs `lookahead` samples ahead of the filter (see RestDetectorParams).
  feed_detector(sample);
  delay_[(delay_head_ + delay_size_) % kDelay] = sample;
  ++delay_size_;
  if (delay_size_ > lookahead_) filter_delayed(sink);
}

void StreamingPipeline::start_filter(StreamSink& sink) {
  // Standing ends slowly (a countermovement starts with little acceleration): the body-rest
  // decision of sample k is the detector's after body_rest.lookahead_s more, in samples at the
  // rate of the held window, so that the soft v = 0 stops before the movement does.
  if (config_.body_rest.enabled && init_.size() >= 2 &&
      init_.back().time_ns > init_.front().time_ns) {
    const double rate_hz =
        static_cast<double>(init_.size() - 1) /
        (static_cast<double>(init_.back().time_ns - init_.front().time_ns) * 1e-9);
    const long body = std::lround(config_.body_rest.lookahead_s * rate_hz);
    lookahead_ = std::max(
        lookahead_, static_cast<std::size_t>(std::clamp<long>(body, 0, RestDetector::kMaxWindow)));
  }
  initialise(sink);
  for (const auto& s : init_) push(s, sink);
  init_.clear();
}

void StreamingPipeline::filter_delayed(StreamSink& sink) {
  const jt::ImuSample s = delay_[delay_head_];
  delay_head_ = (delay_head_ + 1) % kDelay;
  --delay_size_;
  filter_one(s, sink);
}

void StreamingPipeline::finish(StreamSink& sink) {
  if (!initialised_) {
    if (waiting_) {  // never quiet: the last window it held, with initialise()'s warning
      std::rotate(init_.begin(), init_.begin() + static_cast<std::ptrdiff_t>(init_head_),
                  init_.end());
      waiting_ = false;
      previous_ns_ = init_.front().time_ns;
    }
    start_filter(sink);
  }
  while (delay_size_ > 0)
    filter_delayed(sink);  // the last samples: the detector has seen all there is
  if (config_.smoother.enabled) report(segmenter_.finish(history_), sink);  // end of run
  if (summary_.duplicate_samples > 0) {
    StreamEvent e;
    set_event(e, filter_prev_.time_ns, "duplicate_samples");
    std::snprintf(
        e.text, sizeof e.text,
        "%zu samples were exact copies of the previous one (same time and values): not fused again",
        summary_.duplicate_samples);
    sink.on_event(e);
  }
  summary_.counters = ekf_.counters();
}

void StreamingPipeline::report(const SegmenterStep& step, StreamSink& sink) {
  for (int i = 0; i < step.event_count; ++i) {
    const SegmenterEvent& se = step.events[i];
    StreamEvent e;
    switch (se.kind) {
      case SegmenterEvent::kStartOverflow:
        set_event(e, se.time_ns, "smoother_overflow");
        std::snprintf(e.text, sizeof e.text,
                      "the recording starts moving for longer than the smoother "
                      "history: only its last %zu samples are smoothed",
                      segment_limit_);
        break;
      case SegmenterEvent::kOverflow:
        set_event(e, se.time_ns, "smoother_overflow");
        std::snprintf(e.text, sizeof e.text,
                      "movement longer than the smoother history (%zu samples): "
                      "smoothed the last %zu samples only; raise smoother.capacity_samples",
                      segment_limit_, segment_limit_);
        break;
      case SegmenterEvent::kOverrun:
        set_event(e, se.time_ns, "smoother_overrun");
        std::snprintf(e.text, sizeof e.text,
                      "samples %llu..%llu not smoothed: the smoother thread fell behind "
                      "(history full); raise run.smoother_headroom_samples",
                      static_cast<unsigned long long>(se.first),
                      static_cast<unsigned long long>(se.last));
        break;
    }
    sink.on_event(e);
  }
  if (step.closed) sink.on_segment(step.segment);
}

void StreamingPipeline::filter_one(const jt::ImuSample& s, StreamSink& sink) {
  const std::uint64_t k = next_index_++;
  float dt_s = static_cast<float>(static_cast<double>(s.time_ns - previous_ns_) * 1e-9);
  previous_ns_ = s.time_ns;
  const float max_dt_s = static_cast<float>(config_.filter.safeguards.max_dt_s);
  StreamEvent e;
  if (dt_s > max_dt_s) {
    set_event(e, s.time_ns, "gap");
    std::snprintf(e.text, sizeof e.text,
                  "gap of %.3f s before this sample (more than max_dt_s = %.3f s): "
                  "predicting over max_dt_s only",
                  static_cast<double>(dt_s), static_cast<double>(max_dt_s));
    sink.on_event(e);
    dt_s = max_dt_s;
  }
  const Vec3<float> accel = vec(s.accel_sensor_mps2), rate = vec(s.rate_sensor_radps);
  RestKind rest = RestKind::kMoving;
  const std::size_t sample_index = static_cast<std::size_t>(k) + summary_.waited_samples;
  if (rest_override_ && sample_index < rest_override_->size())
    rest = (*rest_override_)[sample_index] ? RestKind::kStill : RestKind::kMoving;
  else if (config_.rest.enabled && detector_.at_rest())
    rest = RestKind::kStill;
  else if (config_.body_rest.enabled && body_detector_.at_rest())
    rest = RestKind::kBody;
  const bool at_rest = rest != RestKind::kMoving;
  // The driver's saturation flags: an accelerometer axis is not fused, a gyroscope axis is
  // fused as a clipped one (filter.motion.rate_clip_sigma_radps) whatever rate_clip_radps says.
  const unsigned skip =
      s.flags & (jt::kFlagSaturatedAccelX | jt::kFlagSaturatedAccelY | jt::kFlagSaturatedAccelZ |
                 jt::kFlagSaturatedRateX | jt::kFlagSaturatedRateY | jt::kFlagSaturatedRateZ);
  // An exact copy of the previous sample (same time, same values: a logging artefact, x-io's
  // short_walk has 205) is no new measurement. Fusing it again counts it twice, and with
  // hard zero-velocity updates that drives P indefinite in float (docs/filter.md#correction-9): on
  // x-io the result then depended on rounding (0.06 to 2.3 m for a 0.25 % change of one noise
  // value).
  const bool duplicate = k > 0 && same_sample(s, filter_prev_);
  filter_prev_ = s;
  const unsigned status = duplicate ? previous_status_ : ekf_.step(dt_s, accel, rate, rest, skip);
  previous_status_ = status;
  summary_.duplicate_samples += duplicate ? 1 : 0;
  if (status & kStatusRejectedInput) {
    ++summary_.rejected_samples;
    set_event(e, s.time_ns, "rejected_sample");
    std::snprintf(e.text, sizeof e.text, "sample not finite or bad time step: not fused");
    sink.on_event(e);
  }
  if (status & kStatusVelocityReset && !duplicate) {
    set_event(e, s.time_ns, "velocity_reset");
    std::snprintf(
        e.text, sizeof e.text,
        "velocity inconsistent with its covariance at the zero-velocity update "
        "(NIS above filter.safeguards.velocity_reset_nis = %g): re-initialised before fusing",
        config_.filter.safeguards.velocity_reset_nis);
    sink.on_event(e);
  }
  if (s.flags & jt::kFlagGapBefore) {
    set_event(e, s.time_ns, "dropped_samples");
    std::snprintf(e.text, sizeof e.text, "samples lost before this one");
    sink.on_event(e);
  }
  ++summary_.samples;
  summary_.rest_samples += at_rest ? 1 : 0;
  summary_.body_rest_samples += rest == RestKind::kBody ? 1 : 0;
  LiveEstimate est;
  est.index = k;
  est.time_ns = s.time_ns;
  for (int i = 0; i < kSize; ++i) {
    est.x[i] = ekf_.x()(i);
    est.var[i] = ekf_.P()(i, i);
  }
  est.status = status;
  est.at_rest = at_rest;
  est.rest = rest;
  sink.on_estimate(est);

  if (!config_.smoother.enabled) return;
  const std::uint64_t index = history_.total_pushed();
  // a duplicate repeats the status, but the reset happened once, at the previous step
  history_.push(s.time_ns, dt_s, ekf_.x(), ekf_.P(),
                duplicate ? status & ~kStatusVelocityReset : status,
                duplicate ? 0.0f : ekf_.accel_inflation_var());
  report(segmenter_.update(index, s.time_ns, at_rest, dt_s, history_), sink);
}

bool smooth_segment(RtsSmoother& smoother, const HistoryRing& history, const SegmentJob& job,
                    SmoothedSegment& seg, PipelineEvent* rejected_event) {
  const std::uint64_t first = job.first, last = job.last;
  if (!history.holds(first) || !history.holds(last) || last < first) return false;
  seg.id = job.id;
  seg.first = first;
  seg.last = last;
  seg.truncated = job.truncated;
  seg.smoothed = true;
  seg.rows.resize(static_cast<std::size_t>(last - first + 1));
  // Guard: an RTS correction moves a state by a few filtered sigmas at most. A smoothed state
  // that is not finite or lies beyond kMaxSigmas of the filtered one means the forward run was
  // inconsistent (e.g. uncalibrated sensor errors): keep the filtered estimate and say so.
  constexpr double kMaxSigmas = 20.0;
  // With the moving velocity bound (filter.motion), v and p are held by a pseudo-measurement
  // that a moving hand only satisfies on average: their filtered sigma is the bound's, not the
  // motion's, and the smoother moves them by more (docs/filter.md#gravity-aiding-while-moving).
  // Attitude, a_g and the sensor errors are still guarded.
  const bool bounded = smoother.params().motion.velocity_sigma_mps > 0.0;
  auto guarded = [bounded](int i) {
    if (i < kAccel.offset) return false;
    return !bounded || i < kVel.offset || i >= kPos.end();
  };
  bool diverged = false;
  char why[200] = "";
  smoother.smooth(history, first, last, [&](const SmoothedSample& s) {
    rec::EstimateRow& row = seg.rows[static_cast<std::size_t>(s.index - first)];
    row.time_ns = s.time_ns;
    const HistoryEntry& f = history.at(s.index);
    for (int i = 0; i < kSize; ++i) {
      row.state[i] = static_cast<double>(s.x(i));
      row.var[i] = static_cast<double>(s.var(i));
      const double sigma =
          std::sqrt(std::max(0.0, static_cast<double>(f.P_packed[packed_diagonal_index(i)])));
      const double moved = std::abs(row.state[i] - static_cast<double>(f.x[i]));
      if (!diverged && guarded(i) &&
          (!std::isfinite(row.state[i]) || moved > kMaxSigmas * sigma + 1e-6)) {
        diverged = true;
        std::snprintf(why, sizeof why, "%s moved by %.3g, %g filtered sigmas = %.3g",
                      state::kNames[i], moved, kMaxSigmas, kMaxSigmas * sigma);
      }
    }
  });
  if (diverged) {
    if (rejected_event)
      *rejected_event = {
          seg.rows.front().time_ns, "smoother_rejected",
          "smoothing of segment " + std::to_string(seg.id) + " rejected (" + why +
              "): the filtered estimate is kept; the forward run is inconsistent, e.g. the sensor "
              "errors are not calibrated"};
    seg.smoothed = false;
    for (std::uint64_t k = first; k <= last; ++k) {  // the filtered estimate, for the summary
      const HistoryEntry& f = history.at(k);
      rec::EstimateRow& row = seg.rows[static_cast<std::size_t>(k - first)];
      for (int i = 0; i < kSize; ++i) {
        row.state[i] = static_cast<double>(f.x[i]);
        row.var[i] = static_cast<double>(f.P_packed[packed_diagonal_index(i)]);
      }
    }
  }
  // the forward pass's fusion status of each sample (the history holds x and P only)
  for (std::uint64_t k = first; k <= last; ++k) {
    rec::EstimateRow& row = seg.rows[static_cast<std::size_t>(k - first)];
    row.status = history.status(k);
    row.zero_velocity = (row.status & kStatusZeroVelocity) != 0;
  }
  seg.summary = summarize_segment(seg.id, seg.rows, seg.smoothed, seg.truncated);
  return true;
}

Pipeline::Pipeline(const AppConfig& config) : config_(config) {}

namespace {
/// The batch run's sink: rows and events to the callbacks, each segment smoothed at once.
class BatchSink : public StreamSink {
 public:
  BatchSink(const AppConfig& config, StreamingPipeline& pipeline,
            const Pipeline::EstimateFn& on_estimate, const Pipeline::EventFn& on_event,
            const Pipeline::SegmentFn& on_segment)
      : pipeline_(pipeline),
        smoother_(config.filter, smoother_precision(config), smoother_covariance(config)),
        on_estimate_(on_estimate),
        on_event_(on_event),
        on_segment_(on_segment) {}
  void on_estimate(const LiveEstimate& e) override { on_estimate_(to_row(e)); }
  void on_event(const StreamEvent& e) override { on_event_({e.time_ns, e.kind, e.text}); }
  void on_segment(const SegmentJob& job) override {
    PipelineEvent rejected{0, "", ""};
    if (!smooth_segment(smoother_, pipeline_.history(), job, seg_, &rejected)) return;
    PipelineSummary& summary = pipeline_.summary();
    ++summary.segments;
    if (!seg_.smoothed) {
      on_event_(rejected);
      ++summary.rejected_segments;
    }
    if (on_segment_) on_segment_(seg_);
  }

 private:
  StreamingPipeline& pipeline_;
  RtsSmoother smoother_;
  SmoothedSegment seg_{0, 0, 0, {}, false, true, {}};
  const Pipeline::EstimateFn& on_estimate_;
  const Pipeline::EventFn& on_event_;
  const Pipeline::SegmentFn& on_segment_;
};
}  // namespace

PipelineSummary Pipeline::run(const std::vector<jt::ImuSample>& imu, const EstimateFn& on_estimate,
                              const EventFn& on_event, const SegmentFn& on_segment) {
  // The initialisation interval holds exactly the samples of the first init.duration_s.
  std::size_t init_samples = 0;
  if (!imu.empty()) {
    const std::int64_t end_ns =
        imu.front().time_ns + static_cast<std::int64_t>(config_.init.duration_s * 1e9);
    while (init_samples < imu.size() && imu[init_samples].time_ns <= end_ns) ++init_samples;
  }
  StreamingPipeline p(config_, init_samples, 0);
  if (rest_override_.size() == imu.size()) p.set_rest_override(&rest_override_);
  BatchSink sink(config_, p, on_estimate, on_event, on_segment);
  for (const auto& s : imu) p.push(s, sink);
  p.finish(sink);
  return p.summary();
}

}  // namespace jt::app
