#include "jumptrack/app/pipeline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "jumptrack/app/segment_summary.hpp"

namespace jt::app {

namespace {
bool same_sample(const hal::ImuSample& a, const hal::ImuSample& b) {
  for (int i = 0; i < 3; ++i) {
    if (a.accel_sensor_mps2[i] != b.accel_sensor_mps2[i] || a.rate_sensor_radps[i] != b.rate_sensor_radps[i])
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
  for (int i = 0; i < 3; ++i) {
    params.initial.x0[kBiasAccel.offset + i] = errors.bias_accel_mps2[i];
    params.initial.x0[kBiasRate.offset + i] = errors.bias_rate_radps[i];
    params.initial.x0[kScaleAccel.offset + i] = errors.scale_accel[i];
  }
  for (int i = kBiasAccel.offset; i < kSize; ++i)
    params.initial.sigma0[i] = 0.01 * seed_defaults.sigma0[i];
}

void apply_original_derivation(AppConfig& config) {
  config.filter.variant = ModelVariant::kOriginalDerivation;
  config.filter.initial = InitialState();  // the defaults are the seed's x0 and P0
  config.init.align_from_rest = false;
  config.init.gyro_bias_from_first_rest = false;
}

Pipeline::Pipeline(const AppConfig& config)
    : config_(config),
      ekf_(config.filter),
      detector_(config.rest),
      ring_(config.smoother.enabled ? static_cast<std::size_t>(config.smoother.capacity_samples) : 1),
      smoother_(config.filter),
      status_ring_(ring_.capacity(), 0u) {}

void Pipeline::close_segment(std::uint64_t first, std::uint64_t last, bool truncated,
                             const SegmentFn& on_segment, const EventFn& on_event, PipelineSummary& summary) {
  SmoothedSegment seg{static_cast<std::int64_t>(summary.segments), first, last, {}, truncated, true, {}};
  seg.rows.resize(static_cast<std::size_t>(last - first + 1));
  // Guard: an RTS correction moves a state by a few filtered sigmas at most. A smoothed state
  // that is not finite or lies beyond kMaxSigmas of the filtered one means the forward run was
  // inconsistent (e.g. uncalibrated sensor errors): keep the filtered estimate and say so.
  constexpr double kMaxSigmas = 20.0;
  bool diverged = false;
  char why[200] = "";
  smoother_.smooth(ring_, first, last, [&](const SmoothedSample& s) {
    rec::EstimateRow& row = seg.rows[static_cast<std::size_t>(s.index - first)];
    row.time_ns = s.time_ns;
    const HistoryEntry& f = ring_.at(s.index);
    for (int i = 0; i < kSize; ++i) {
      row.state[i] = static_cast<double>(s.x(i));
      row.var[i] = static_cast<double>(s.var(i));
      const int diag = i * kSize - i * (i - 1) / 2;  // (i, i) in the packed upper triangle
      const double sigma = std::sqrt(std::max(0.0, static_cast<double>(f.P_packed[diag])));
      const double moved = std::abs(row.state[i] - static_cast<double>(f.x[i]));
      if (!diverged && i >= kAccel.offset && (!std::isfinite(row.state[i]) || moved > kMaxSigmas * sigma + 1e-6)) {
        diverged = true;
        std::snprintf(why, sizeof why, "%s moved by %.3g, %g filtered sigmas = %.3g", state::kNames[i], moved,
                      kMaxSigmas, kMaxSigmas * sigma);
      }
    }
  });
  ++summary.segments;
  if (diverged) {
    on_event({seg.rows.front().time_ns, "smoother_rejected",
              "smoothing of segment " + std::to_string(seg.id) + " rejected (" + why +
                  "): the filtered estimate is kept; the forward run is inconsistent, e.g. the sensor "
                  "errors are not calibrated"});
    ++summary.rejected_segments;
    seg.smoothed = false;
    for (std::uint64_t k = first; k <= last; ++k) {  // the filtered estimate, for the summary
      const HistoryEntry& f = ring_.at(k);
      rec::EstimateRow& row = seg.rows[static_cast<std::size_t>(k - first)];
      for (int i = 0; i < kSize; ++i) {
        row.state[i] = static_cast<double>(f.x[i]);
        row.var[i] = static_cast<double>(f.P_packed[i * kSize - i * (i - 1) / 2]);
      }
    }
  }
  // the forward pass's fusion status of each sample (the history ring holds x and P only)
  for (std::uint64_t k = first; k <= last; ++k) {
    rec::EstimateRow& row = seg.rows[static_cast<std::size_t>(k - first)];
    row.status = status_ring_[static_cast<std::size_t>(k % status_ring_.size())];
    row.zero_velocity = (row.status & kStatusZeroVelocity) != 0;
  }
  seg.summary = summarize_segment(seg.id, seg.rows, seg.smoothed, truncated);
  if (on_segment) on_segment(seg);
}

void Pipeline::initialise(const std::vector<hal::ImuSample>& imu, const EventFn& on_event) {
  ekf_.reset();
  detector_.reset();
  if (imu.empty() || (!config_.init.align_from_rest && !config_.init.gyro_bias_from_first_rest)) return;
  const std::int64_t end_ns =
      imu.front().time_ns + static_cast<std::int64_t>(config_.init.duration_s * 1e9);
  Vec3<double> sum_a = Vec3<double>::Zero(), sum_w = Vec3<double>::Zero();
  Vec3<double> sum_w2 = Vec3<double>::Zero();
  std::size_t n = 0;
  for (const auto& s : imu) {
    if (s.time_ns > end_ns) break;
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
    char text[200];
    std::snprintf(text, sizeof text,
                  "the first %.2f s are not at rest (rate spread %.3f rad/s): initial tilt and "
                  "gyro bias may be wrong; start recordings with the sensor held still",
                  config_.init.duration_s, rate_spread);
    on_event({imu.front().time_ns, "init", text});
  }
  Ekf::StateVec x = ekf_.x();
  if (config_.init.gyro_bias_from_first_rest)
    x.segment<3>(kBiasRate.offset) = mean_w.cast<float>();
  ekf_.set_state(x, ekf_.P());
  if (config_.init.align_from_rest)
    ekf_.align_from_rest((sum_a / static_cast<double>(n)).cast<float>());
}

PipelineSummary Pipeline::run(const std::vector<hal::ImuSample>& imu, const EstimateFn& on_estimate,
                              const EventFn& on_event, const SegmentFn& on_segment) {
  PipelineSummary summary;
  initialise(imu, on_event);
  ring_.clear();
  // Movement segments: open at the first moving sample (minus the margin), close once the
  // sensor has been at rest for the margin again.
  const bool smoothing = config_.smoother.enabled;
  bool moving = false, open = false, before_first_rest = true, first_truncated = false;
  std::uint64_t segment_first = 0, rest_since = 0, previous_last = 0;
  bool any_closed = false;
  std::int64_t rest_start_ns = 0;
  const std::int64_t margin_ns = static_cast<std::int64_t>(config_.smoother.margin_s * 1e9);
  std::int64_t previous_ns = imu.empty() ? 0 : imu.front().time_ns;
  const float max_dt_s = static_cast<float>(config_.filter.safeguards.max_dt_s);
  // The detector sees samples corrected by the current bias and scale estimates.
  const std::size_t lookahead = static_cast<std::size_t>(std::max(0, config_.rest.lookahead_samples));
  std::size_t detector_next = 0;
  auto feed_detector = [&](std::size_t j) {
    if (j > 0 && same_sample(imu[j], imu[j - 1])) return;  // no new measurement (see below)
    const Ekf::StateVec& x = ekf_.x();
    const Vec3<float> accel_corrected = (vec(imu[j].accel_sensor_mps2) - x.segment<3>(kBiasAccel.offset))
                                            .cwiseQuotient(x.segment<3>(kScaleAccel.offset));
    const Vec3<float> rate_corrected = vec(imu[j].rate_sensor_radps) - x.segment<3>(kBiasRate.offset);
    const std::int64_t before_ns = j > 0 ? imu[j - 1].time_ns : imu[j].time_ns;
    const float dt_s = std::min(static_cast<float>(static_cast<double>(imu[j].time_ns - before_ns) * 1e-9),
                                static_cast<float>(config_.filter.safeguards.max_dt_s));
    detector_.update(accel_corrected, rate_corrected, dt_s);
  };
  unsigned previous_status = kStatusOk;
  for (std::size_t k = 0; k < imu.size(); ++k) {
    const hal::ImuSample& s = imu[k];
    float dt_s = static_cast<float>(static_cast<double>(s.time_ns - previous_ns) * 1e-9);
    previous_ns = s.time_ns;
    if (dt_s > max_dt_s) {
      char text[160];
      std::snprintf(text, sizeof text, "gap of %.3f s before this sample (more than max_dt_s = %.3f s): "
                    "predicting over max_dt_s only", static_cast<double>(dt_s), static_cast<double>(max_dt_s));
      on_event({s.time_ns, "gap", text});
      dt_s = max_dt_s;
    }
    const Vec3<float> accel = vec(s.accel_sensor_mps2), rate = vec(s.rate_sensor_radps);
    // The detector runs `lookahead` samples ahead of the filter (see RestDetectorParams).
    while (detector_next < imu.size() && detector_next <= k + lookahead) feed_detector(detector_next++);
    const bool at_rest = rest_override_.size() == imu.size() ? bool(rest_override_[k]) : detector_.at_rest();
    const unsigned skip = s.flags & (hal::kFlagSaturatedAccelX | hal::kFlagSaturatedAccelY |
                                     hal::kFlagSaturatedAccelZ);
    // An exact copy of the previous sample (same time, same values: a logging artefact, x-io's
    // short_walk has 205) is no new measurement. Fusing it again counts it twice, and with
    // hard zero-velocity updates that drives P indefinite in float (errata item 9): on x-io the
    // result then depended on rounding (0.06 to 2.3 m for a 1e-4 change of one noise value).
    const bool duplicate = k > 0 && same_sample(s, imu[k - 1]);
    const unsigned status = duplicate ? previous_status : ekf_.step(dt_s, accel, rate, at_rest, skip);
    previous_status = status;
    summary.duplicate_samples += duplicate ? 1 : 0;
    if (status & kStatusRejectedInput) {
      ++summary.rejected_samples;
      on_event({s.time_ns, "rejected_sample", "sample not finite or bad time step: not fused"});
    }
    if (s.flags & hal::kFlagGapBefore) on_event({s.time_ns, "dropped_samples", "samples lost before this one"});
    ++summary.samples;
    summary.rest_samples += at_rest ? 1 : 0;
    rec::EstimateRow row;
    row.time_ns = s.time_ns;
    for (int i = 0; i < kSize; ++i) {
      row.state[i] = static_cast<double>(ekf_.x()(i));
      row.var[i] = static_cast<double>(ekf_.P()(i, i));
    }
    row.zero_velocity = (status & kStatusZeroVelocity) != 0;
    row.status = status;
    on_estimate(row);

    if (!smoothing) continue;
    const std::uint64_t index = ring_.total_pushed();
    ring_.push(s.time_ns, dt_s, ekf_.x(), ekf_.P());
    status_ring_[static_cast<std::size_t>(index % status_ring_.size())] = status;
    if (before_first_rest) {
      // The detector reports motion until its window has filled and min_rest_s has passed: a
      // start at rest is no movement. A recording that starts moving gets its first segment
      // (from the oldest sample held) when the first rest comes.
      if (!at_rest) continue;
      before_first_rest = false;
      const double warmup_s = static_cast<double>(config_.rest.window_samples) * static_cast<double>(dt_s) +
                              config_.rest.min_rest_s + config_.smoother.margin_s;
      if (static_cast<double>(s.time_ns - imu.front().time_ns) * 1e-9 > warmup_s) {
        open = true;
        segment_first = ring_.oldest_index();
        rest_since = index;
        rest_start_ns = s.time_ns;
        first_truncated = segment_first > 0;
        if (first_truncated)
          on_event({s.time_ns, "smoother_overflow", "the recording starts moving for longer than the smoother "
                    "history: only its last " + std::to_string(ring_.capacity()) + " samples are smoothed"});
      }
    } else if (!at_rest && !moving) {  // a movement starts
      moving = true;
      if (!open) {
        open = true;
        // back to the margin before the movement, but not into the last smoothed segment
        std::uint64_t first = index;
        while (first > ring_.oldest_index() && s.time_ns - ring_.at(first - 1).time_ns <= margin_ns &&
               (!any_closed || first - 1 > previous_last))
          --first;
        segment_first = first;
      }
    } else if (at_rest && moving) {
      moving = false;
      rest_since = index;
      rest_start_ns = s.time_ns;
    }
    if (open && !moving && s.time_ns - rest_start_ns >= margin_ns && index >= rest_since) {
      close_segment(segment_first, index, first_truncated, on_segment, on_event, summary);
      first_truncated = false;
      open = false;
      any_closed = true;
      previous_last = index;
    } else if (open && index - segment_first + 1 >= ring_.capacity()) {
      // Longer than the ring: smooth what is held (fixed lag) and carry on with a new part.
      char text[200];
      std::snprintf(text, sizeof text, "movement longer than the smoother history (%zu samples): "
                    "smoothed the last %zu samples only; raise smoother.capacity_samples",
                    ring_.capacity(), ring_.capacity());
      on_event({s.time_ns, "smoother_overflow", text});
      close_segment(segment_first, index, true, on_segment, on_event, summary);
      any_closed = true;
      previous_last = index;
      segment_first = index + 1;
    }
  }
  if (smoothing && open && ring_.total_pushed() > segment_first + 1 && ring_.holds(segment_first)) {
    close_segment(segment_first, ring_.total_pushed() - 1, false, on_segment, on_event, summary);  // end of run
  }
  if (summary.duplicate_samples > 0) {
    on_event({imu.back().time_ns, "duplicate_samples",
              std::to_string(summary.duplicate_samples) +
                  " samples were exact copies of the previous one (same time and values): not fused again"});
  }
  summary.counters = ekf_.counters();
  return summary;
}

}  // namespace jt::app
