#include "jumptrack/app/run_loop.hpp"
#include "jumptrack/analysis/json.hpp"

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <new>
#include <thread>
#include <vector>

#include "jumptrack/analysis/jump_metrics.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/app/sample_source.hpp"
#include "jumptrack/core/jump_detector.hpp"
#include "jumptrack/core/quaternion.hpp"
#include "jumptrack/core/spsc_queue.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::app {

bool parse_synchronous(const std::string& name, rec::Synchronous& out) {
  if (name == "off")
    out = rec::Synchronous::kOff;
  else if (name == "normal")
    out = rec::Synchronous::kNormal;
  else if (name == "full")
    out = rec::Synchronous::kFull;
  else if (name == "extra")
    out = rec::Synchronous::kExtra;
  else
    return false;
  return true;
}

namespace {

using namespace jt::state;

/// What the smoother thread hands the logger: a smoothed row, a segment summary or an event.
struct SmoothedItem {
  enum Kind : std::uint8_t { kRow, kSegment, kEvent } kind = kRow;
  std::int64_t segment_id = 0;
  LiveEstimate row;
  rec::SegmentRow segment;
  StreamEvent event;
};

void copy_text(char (&dst)[sizeof(StreamEvent::text)], const char* src) {
  std::snprintf(dst, sizeof dst, "%s", src);
}

void sleep_ms(int ms) { std::this_thread::sleep_for(std::chrono::milliseconds(ms)); }

constexpr std::uint16_t kReadBatch = 64;  ///< samples per source read (a FIFO watermark's worth)

/// A landed jump from the real-time thread: the detection and the filtered vertical velocity at
/// its take-off (NaN when the estimate of that instant was not there).
struct LiveJump {
  JumpDetection detection;
  float takeoff_velocity_mps = 0.0f;
  float var_takeoff_velocity = 0.0f;
  bool held_squat = false;  ///< the push started from a held squat (VelocityRing::held_squat)
};

/// The recent filtered vertical velocities (the real-time thread's, for the take-off velocity of
/// a landed jump): a fixed ring, no heap after construction.
class VelocityRing {
 public:
  explicit VelocityRing(std::size_t capacity) : entries_(std::max<std::size_t>(capacity, 2)) {}
  void push(std::int64_t time_ns, float vz_mps, float var, float z_m, bool at_rest) {
    entries_[head_] = {time_ns, vz_mps, var, z_m, at_rest};
    head_ = (head_ + 1) % entries_.size();
    size_ = std::min(size_ + 1, entries_.size());
  }
  /// v_z (and its variance) at t_ns, linear between the entries around it; false when t_ns is
  /// not within the held entries.
  bool at(std::int64_t t_ns, float& vz_mps, float& var) const {
    for (std::size_t k = 1; k < size_; ++k) {  // newest first
      const Entry& b = entries_[(head_ + entries_.size() - k) % entries_.size()];
      const Entry& a = entries_[(head_ + entries_.size() - k - 1) % entries_.size()];
      if (a.time_ns <= t_ns && t_ns <= b.time_ns) {
        const float w = b.time_ns > a.time_ns
                            ? static_cast<float>(static_cast<double>(t_ns - a.time_ns) /
                                                 static_cast<double>(b.time_ns - a.time_ns))
                            : 1.0f;
        vz_mps = a.vz + w * (b.vz - a.vz);
        var = a.var + w * (b.var - a.var);
        return true;
      }
    }
    return false;
  }
  /// The take-off velocity that a flight's held entries imply: the mean of v_z + g (t - takeoff)
  /// over the entries in [from_ns, to_ns] (in free fall each is the take-off velocity), or false
  /// when none is held.
  bool flight_mean(std::int64_t from_ns, std::int64_t to_ns, std::int64_t takeoff_ns,
                   double gravity_mps2, double& vz_mps) const {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t k = 1; k <= size_; ++k) {  // newest first
      const Entry& e = entries_[(head_ + entries_.size() - k) % entries_.size()];
      if (e.time_ns < from_ns) break;
      if (e.time_ns > to_ns) continue;
      sum += static_cast<double>(e.vz) +
             gravity_mps2 * static_cast<double>(e.time_ns - takeoff_ns) * 1e-9;
      ++n;
    }
    if (n == 0) return false;
    vz_mps = sum / static_cast<double>(n);
    return true;
  }

  /// Whether the push before takeoff_ns started from a held squat, as measure_jump decides it
  /// from the smoothed rows (analysis/src/jump_metrics.cpp): back from the take-off through the
  /// push (|v_z| >= quiet), the quiet hold before it lasts hold_s or more, and it lies
  /// kSquatMinDepth_m or more below the standing before it: the mean height over standing_s of
  /// the latest rest (the filter's at_rest) before the hold. Not a quiet stretch, as the smoothed
  /// rows allow: the filtered v_z drifts by centimetres per second through a descent and a
  /// hold's first half second, and crosses the quiet band there. False when the ring does not
  /// reach back to that rest.
  bool held_squat(std::int64_t takeoff_ns, const JumpMetricOptions& o) const {
    if (!(o.squat_hold_s > 0.0) || size_ < 2) return false;
    const auto quiet = [&](std::size_t k) {
      return std::abs(static_cast<double>(entry(k).vz)) < o.quiet_speed_mps;
    };
    std::size_t k = 1;  // newest first: skip the flight
    while (k <= size_ && entry(k).time_ns > takeoff_ns) ++k;
    while (k <= size_ && !quiet(k)) ++k;  // the push
    if (k > size_) return false;
    const Entry& hold_end = entry(k);
    while (k < size_ && quiet(k + 1)) ++k;  // the hold
    if (static_cast<double>(hold_end.time_ns - entry(k).time_ns) * 1e-9 < o.squat_hold_s)
      return false;
    while (k <= size_ && entry(k).rest) ++k;   // the hold's own rest, if it reached back here
    while (k <= size_ && !entry(k).rest) ++k;  // back to the standing
    if (k > size_) return false;
    const std::int64_t standing_end = entry(k).time_ns;
    double sum = 0.0;
    std::size_t n = 0;
    for (; k <= size_ && entry(k).rest &&
           static_cast<double>(standing_end - entry(k).time_ns) * 1e-9 <= o.standing_s;
         ++k, ++n)
      sum += static_cast<double>(entry(k).z);
    return sum / static_cast<double>(n) - static_cast<double>(hold_end.z) > kSquatMinDepth_m;
  }

 private:
  struct Entry {
    std::int64_t time_ns = 0;
    float vz = 0.0f, var = 0.0f, z = 0.0f;
    bool rest = false;  ///< the filter's at_rest (strict or body)
  };
  /// The k-th newest entry (k = 1: the newest).
  const Entry& entry(std::size_t k) const {
    return entries_[(head_ + entries_.size() - k) % entries_.size()];
  }
  std::vector<Entry> entries_;
  std::size_t head_ = 0, size_ = 0;
};

/// Everything the three threads share; allocated in full before any thread starts.
/// Per-sample processing time of the real-time thread (source sample -> pipeline done), in
/// 0.1 us bins up to 10 ms (longer ones in the last bin). Allocated at start-up; record() is a
/// counter increment.
class LatencyHistogram {
 public:
  static constexpr std::int64_t kBinNs = 100;
  static constexpr std::size_t kBins = 100001;
  LatencyHistogram() : counts_(kBins, 0) {}
  void record(std::int64_t ns) {
    const std::int64_t bin = ns < 0 ? 0 : ns / kBinNs;
    ++counts_[static_cast<std::size_t>(std::min<std::int64_t>(bin, kBins - 1))];
    ++total_;
    max_ns_ = std::max(max_ns_, ns);
  }
  /// The smallest time (us, bin upper edge) below which a fraction p of the samples lie.
  double percentile_us(double p) const {
    if (total_ == 0) return 0.0;
    const double want = p * static_cast<double>(total_);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < kBins; ++i) {
      seen += counts_[i];
      if (static_cast<double>(seen) >= want)
        return static_cast<double>((static_cast<std::int64_t>(i) + 1) * kBinNs) / 1e3;
    }
    return static_cast<double>(max_ns_) / 1e3;
  }
  double max_us() const { return static_cast<double>(max_ns_) / 1e3; }

 private:
  std::vector<std::uint32_t> counts_;
  std::uint64_t total_ = 0;
  std::int64_t max_ns_ = 0;
};

struct Shared {
  explicit Shared(const RunOptions& o)
      : options(o),
        config(o.config),
        pipeline(o.config, static_cast<std::size_t>(o.config.init.duration_s * 2000.0) + 4096,
                 static_cast<std::size_t>(o.config.run.smoother_headroom_samples)),
        samples(static_cast<std::size_t>(o.config.run.sample_queue_capacity)),
        estimates(static_cast<std::size_t>(o.config.run.estimate_queue_capacity)),
        events(static_cast<std::size_t>(o.config.run.event_queue_capacity)),
        jobs(HistoryRing::kMaxPinned),
        smoothed(static_cast<std::size_t>(o.config.run.smoothed_queue_capacity)),
        smoother(o.config.filter, smoother_precision(o.config), smoother_covariance(o.config)),
        jump_detector(jump_detector_params(o.config.jumps)),
        jumps(64),
        velocities(8192) {
    segment.rows.reserve(static_cast<std::size_t>(o.config.smoother.capacity_samples));
  }
  const RunOptions& options;
  const AppConfig& config;
  StreamingPipeline pipeline;
  SpscQueue<jt::ImuSample> samples;
  SpscQueue<LiveEstimate> estimates;
  SpscQueue<StreamEvent> events;
  SpscQueue<SegmentJob> jobs;
  SpscQueue<SmoothedItem> smoothed;
  RtsSmoother smoother;
  SmoothedSegment segment{0, 0, 0, {}, false, true, {}};
  JumpDetector jump_detector;  ///< the real-time thread's, on the raw samples
  SpscQueue<LiveJump> jumps;   ///< landed jumps to the logger
  VelocityRing velocities;     ///< filtered v_z of the last 8192 estimates (real-time thread)
  jt::ImuSample read_buf[kReadBatch];
  LatencyHistogram latency;  ///< written by the real-time thread; read once rt_done is set

  std::atomic<bool> rt_done{false}, smoother_done{false}, fatal{false};
  // live status (written by the real-time thread, read by the status line)
  std::atomic<std::uint64_t> live_samples{0}, live_lost{0};
  std::atomic<float> live_pos[3] = {{0.0f}, {0.0f}, {0.0f}};
  std::atomic<bool> live_rest{false};
  // counters
  std::atomic<std::uint64_t> lost_samples{0}, lost_estimates{0}, lost_events{0}, segments{0},
      overruns{0}, lost_jumps{0};
  std::uint64_t smoothed_rows = 0, commits = 0, events_written = 0, samples_written = 0,
                estimates_written = 0;
  int files = 0;
  std::string error;  ///< first fatal error (set by one thread before `fatal`)
  ErrorCode error_code = ErrorCode::kFailed;  ///< its category (exit code)
  std::uint64_t lost_at_write_failure = 0;    ///< journal rows that did not fit when it gave up
  std::uint64_t write_recoveries = 0;         ///< failed writes recovered by smaller commits
};

/// The real-time thread's sink: every output goes to a queue, never waits.
class RtSink : public StreamSink {
 public:
  explicit RtSink(Shared& sh) : sh_(sh) {}
  void on_estimate(const LiveEstimate& e) override {
    if (!sh_.estimates.try_push(e)) sh_.lost_estimates.fetch_add(1, std::memory_order_relaxed);
    sh_.estimates.note_fill();
    for (int i = 0; i < 3; ++i)
      sh_.live_pos[i].store(e.x[kPos.offset + i], std::memory_order_relaxed);
    sh_.live_rest.store(e.at_rest, std::memory_order_relaxed);
    sh_.velocities.push(e.time_ns, e.x[kVel.offset + 2], e.var[kVel.offset + 2],
                        e.x[kPos.offset + 2], e.at_rest);
  }
  void on_event(const StreamEvent& e) override {
    if (!sh_.events.try_push(e)) sh_.lost_events.fetch_add(1, std::memory_order_relaxed);
  }
  void on_segment(const SegmentJob& job) override {
    // Pin first (the smoother may read as soon as the job is queued); the job queue holds
    // kMaxPinned, so a pinned job always fits.
    if (!sh_.pipeline.history().note_handed(job.first) || !sh_.jobs.try_push(job)) {
      StreamEvent e;
      e.time_ns = sh_.pipeline.history().at(job.last).time_ns;
      e.kind = "smoother_queue_full";
      std::snprintf(e.text, sizeof e.text,
                    "segment %lld (samples %llu..%llu) not smoothed: %zu segments wait for "
                    "the smoother",
                    static_cast<long long>(job.id), static_cast<unsigned long long>(job.first),
                    static_cast<unsigned long long>(job.last), HistoryRing::kMaxPinned);
      on_event(e);
      return;
    }
    sh_.segments.fetch_add(1, std::memory_order_relaxed);
  }

 private:
  Shared& sh_;
};

/// Reports queue losses as events once there is room again (the count is never lost: it is
/// also in the run summary and the meta table).
void report_losses(Shared& sh, std::uint64_t& reported_samples, std::uint64_t& reported_estimates,
                   std::int64_t time_ns, std::int64_t& reported_ns, bool final) {
  if (!final && time_ns - reported_ns < 1'000'000'000) return;  // at most one event a second
  const std::uint64_t ls = sh.lost_samples.load(std::memory_order_relaxed);
  const std::uint64_t le = sh.lost_estimates.load(std::memory_order_relaxed);
  if (ls == reported_samples && le == reported_estimates) return;
  StreamEvent e;
  e.time_ns = time_ns;
  e.kind = "queue_overflow";
  std::snprintf(e.text, sizeof e.text,
                "%llu raw samples and %llu estimates not recorded: the logger queue was full "
                "(disk too slow); the filter did not miss them",
                static_cast<unsigned long long>(ls - reported_samples),
                static_cast<unsigned long long>(le - reported_estimates));
  if (sh.events.try_push(e)) {
    reported_ns = time_ns;
    reported_samples = ls;
    reported_estimates = le;
  }
}

/// A landed jump to the logger, with the filtered take-off velocity (real-time thread): read from
/// the flight's estimates held so far (the middle 80 % of the flight, as measure_jump reads the
/// smoothed ones), plus the model's right-sum offset g dt / 2 (docs/jumps.md#metrics; none with
/// right_sum_offset); the
/// estimate at the take-off instant when none of the flight is held yet. Its variance: the
/// estimate's at the take-off. And whether it was pushed from a held squat.
void hand_jump(Shared& sh, const JumpDetection& d) {
  LiveJump j;
  j.detection = d;
  JumpMetricOptions kind_options;
  kind_options.squat_hold_s = sh.config.jumps.squat_hold_s;
  j.held_squat = sh.velocities.held_squat(d.takeoff_ns, kind_options);
  if (!sh.velocities.at(d.takeoff_ns, j.takeoff_velocity_mps, j.var_takeoff_velocity)) {
    j.takeoff_velocity_mps = std::numeric_limits<float>::quiet_NaN();
    j.var_takeoff_velocity = std::numeric_limits<float>::quiet_NaN();
  }
  const double g = sh.config.filter.gravity_mps2;
  const std::int64_t edge_ns = (d.landing_ns - d.takeoff_ns) / 10;
  double v_flight = 0.0;
  const double offset_mps =
      right_sum_offset(sh.config) ? 0.5 * g * static_cast<double>(d.sample_period_s) : 0.0;
  if (std::isfinite(j.var_takeoff_velocity) &&
      sh.velocities.flight_mean(d.takeoff_ns + edge_ns, d.landing_ns - edge_ns, d.takeoff_ns, g,
                                v_flight))
    j.takeoff_velocity_mps = static_cast<float>(v_flight + offset_mps);
  if (!sh.jumps.try_push(j)) sh.lost_jumps.fetch_add(1, std::memory_order_relaxed);
}

void realtime_thread(Shared& sh, hal::ImuSource& source) {
  const RunOptions& o = sh.options;
  RtSink sink(sh);
  if (o.on_rt_start) o.on_rt_start();
  const std::int64_t duration_ns = static_cast<std::int64_t>(o.duration_s * 1e9);
  bool have_first = false;
  std::int64_t first_ns = 0, last_ns = 0;
  std::uint64_t reported_samples = 0, reported_estimates = 0;
  std::int64_t reported_ns = INT64_MIN / 2;
  hal::SourceEvent se;
  while (!(o.stop && o.stop->load(std::memory_order_relaxed)) &&
         !sh.fatal.load(std::memory_order_relaxed)) {
    if (o.wait_for_queues) {
      // Room for one read and the estimates it can release (the init interval's burst too).
      const std::size_t need = std::size_t{kReadBatch} + 4096;
      while (!sh.fatal.load(std::memory_order_relaxed) &&
             (sh.samples.capacity() - sh.samples.size() < kReadBatch ||
              sh.estimates.capacity() - sh.estimates.size() <
                  std::min(need, sh.estimates.capacity() / 2) ||
              sh.events.capacity() - sh.events.size() < sh.events.capacity() / 2))
        sleep_ms(1);
    }
    hal::SourceRead r;
    const hal::Status st = source.read(sh.read_buf, kReadBatch, 100, r);
    if (!st.ok()) {
      StreamEvent e;
      e.time_ns = last_ns;
      e.kind = "source_error";
      char why[160];
      std::snprintf(e.text, sizeof e.text, "%s: %s; the run stops", source.name(),
                    hal::format_status(st, why, sizeof why));
      sink.on_event(e);
      break;
    }
    bool past_end = false;
    for (std::uint16_t i = 0; i < r.samples; ++i) {
      const jt::ImuSample& s = sh.read_buf[i];
      if (!have_first) {
        have_first = true;
        first_ns = s.time_ns;
      }
      if (duration_ns > 0 && s.time_ns - first_ns >= duration_ns) {
        past_end = true;
        break;
      }
      last_ns = s.time_ns;
      if (!sh.samples.try_push(s)) sh.lost_samples.fetch_add(1, std::memory_order_relaxed);
      sh.samples.note_fill();
      const std::int64_t t0_ns = monotonic_ns();
      sh.pipeline.push(s, sink);
      JumpDetection jump;
      if (sh.jump_detector.update(s, jump)) hand_jump(sh, jump);
      sh.latency.record(monotonic_ns() - t0_ns);
      sh.live_samples.fetch_add(1, std::memory_order_relaxed);
    }
    while (source.poll_event(se)) {
      StreamEvent e;
      e.time_ns = se.time_ns;
      e.kind = hal::source_event_name(se.kind);
      char why[160] = "";
      if (!se.status.ok()) hal::format_status(se.status, why, sizeof why);
      std::snprintf(e.text, sizeof e.text, "%s: %s (%u samples lost)%s%s", source.name(), e.kind,
                    static_cast<unsigned>(se.lost_samples), why[0] ? ": " : "", why);
      sink.on_event(e);
    }
    sh.live_lost.store(source.lost_samples(), std::memory_order_relaxed);
    report_losses(sh, reported_samples, reported_estimates, last_ns, reported_ns, false);
    if (past_end || r.end_of_data) break;
  }
  sh.pipeline.finish(sink);  // the delayed samples and the open movement
  JumpDetection jump;
  if (sh.jump_detector.finish(jump)) hand_jump(sh, jump);  // landed, window still open
  report_losses(sh, reported_samples, reported_estimates, last_ns, reported_ns, true);
  if (o.on_rt_stop) o.on_rt_stop();
  sh.rt_done.store(true, std::memory_order_release);
}

void smoother_thread(Shared& sh) {
  SegmentJob job;
  SmoothedItem item;
  auto hand = [&](const SmoothedItem& it) {  // the smoother may wait; the logger drains
    while (!sh.smoothed.try_push(it)) sleep_ms(1);
  };
  for (;;) {
    if (!sh.jobs.try_pop(job)) {
      if (sh.rt_done.load(std::memory_order_acquire) && sh.jobs.empty()) break;
      sleep_ms(2);
      continue;
    }
    PipelineEvent rejected{0, "", ""};
    const bool held =
        smooth_segment(sh.smoother, sh.pipeline.history(), job, sh.segment, &rejected);
    sh.pipeline.history().note_done();  // the rows are copied: the ring entries may be reused
    if (!held) continue;
    if (!sh.segment.smoothed) {
      item.kind = SmoothedItem::kEvent;
      item.event.time_ns = rejected.time_ns;
      item.event.kind = "smoother_rejected";
      copy_text(item.event.text, rejected.text.c_str());
      hand(item);
    } else {
      item.kind = SmoothedItem::kRow;
      item.segment_id = sh.segment.id;
      for (const rec::EstimateRow& row : sh.segment.rows) {
        item.row.time_ns = row.time_ns;
        for (int i = 0; i < kSize; ++i) {
          item.row.x[i] = static_cast<float>(row.state[i]);  // float in the smoother: exact
          item.row.var[i] = static_cast<float>(row.var[i]);
        }
        item.row.status = row.status;
        hand(item);
      }
    }
    item.kind = SmoothedItem::kSegment;
    item.segment = sh.segment.summary;
    hand(item);
  }
  sh.smoother_done.store(true, std::memory_order_release);
}

/// Body-frame attitude: q_global_body = q_global_sensor * conj(q_body_sensor).
Vec4<double> mounting_quat(const MountingConfig& m) {
  auto axis = [](int i, double angle_rad) {
    Vec4<double> q(std::cos(angle_rad / 2), 0.0, 0.0, 0.0);
    q(1 + i) = std::sin(angle_rad / 2);
    return q;
  };
  // q_body_sensor = yaw (x) pitch (x) roll: rotates sensor-frame vectors into the body frame
  return quat_multiply(
      quat_multiply(axis(2, m.yaw_deg * kDegToRad), axis(1, m.pitch_deg * kDegToRad)),
      axis(0, m.roll_deg * kDegToRad));
}

class Logger {
 public:
  explicit Logger(Shared& sh) : sh_(sh), q_body_sensor_(mounting_quat(sh.config.mounting)) {
    jump_options_.gravity_mps2 = sh.config.filter.gravity_mps2;
    jump_options_.fall_velocity_mps = sh.config.jumps.fall_velocity_mps;
    jump_options_.squat_hold_s = sh.config.jumps.squat_hold_s;
    jump_options_.right_sum = right_sum_offset(sh.config);
  }

  void run() {
    const RunOptions& o = sh_.options;
    const auto interval = std::chrono::duration<double>(sh_.config.log.commit_interval_s);
    const double stream_period_ns = 1e9 / o.stream_rate_hz;
    auto last_commit = std::chrono::steady_clock::now();
    bool ok = open_part();
    for (;;) {
      const bool producers_done = sh_.rt_done.load(std::memory_order_acquire) &&
                                  sh_.smoother_done.load(std::memory_order_acquire);
      // What is queued now, estimates counted first: an estimate is queued after its sample, so
      // every estimate of this pass has its sample in this pass or an earlier one (what a full
      // disk keeps stays paired).
      const std::size_t estimates_now = std::min<std::size_t>(sh_.estimates.size(), 8192);
      const std::size_t samples_now = std::min<std::size_t>(sh_.samples.size(), 8192);
      std::size_t n = 0;
      jt::ImuSample s;
      // Landed jumps before this pass's estimates: a jump handed over before an estimate was made
      // is journaled (so committed and streamed) no later than that estimate (docs/run.md).
      LiveJump lj;
      std::size_t jumps_popped = 0;
      for (; jumps_popped < 64 && sh_.jumps.try_pop(lj); ++jumps_popped) {
        if (!ok) continue;
        const double v = static_cast<double>(lj.takeoff_velocity_mps);
        const double sigma = std::sqrt(std::max(0.0, static_cast<double>(lj.var_takeoff_velocity)));
        rec::JumpRow row =
            quick_jump(lj.detection, v, std::isfinite(v) ? sigma : v,
                       any_jump_ ? &previous_jump_ : nullptr, jump_options_, lj.held_squat);
        previous_jump_ = row;
        any_jump_ = true;
        ++jumps_detected_;
        ok = add(Journaled::kJump, [&] { jumps_.push_back(std::move(row)); });
      }
      for (; n < samples_now && sh_.samples.try_pop(s); ++n)
        if (ok) ok = add(Journaled::kImu, [&] { imu_.push_back(s); });
      n += jumps_popped;
      LiveEstimate e;
      for (std::size_t k = 0; k < estimates_now && sh_.estimates.try_pop(e); ++k, ++n) {
        if (ok) ok = add(Journaled::kEstimate, [&] { estimates_.push_back(e); });
        if (o.stream && static_cast<double>(e.time_ns - last_stream_ns_) >= stream_period_ns) {
          last_stream_ns_ = e.time_ns;
          if (!stream_closed_) due_.push_back(e);  // streamed once committed
        }
      }
      StreamEvent ev;
      for (std::size_t k = 0; k < 1024 && sh_.events.try_pop(ev); ++k, ++n)
        if (ok) ok = add(Journaled::kEvent, [&] { events_.push_back(ev); });
      SmoothedItem it;
      for (std::size_t k = 0; k < 8192 && sh_.smoothed.try_pop(it); ++k, ++n) {
        if (!ok) continue;
        if (it.kind == SmoothedItem::kRow) {
          ok = add(Journaled::kSmoothed, [&] { smoothed_.push_back({it.row, it.segment_id}); });
        } else if (it.kind == SmoothedItem::kSegment) {
          ok = add(Journaled::kSegment, [&] { segments_.push_back(it.segment); });
        } else {
          ok = add(Journaled::kEvent, [&] { events_.push_back(it.event); });
        }
      }
      const auto now = std::chrono::steady_clock::now();
      if (ok && now - last_commit >= interval) {
        ok = commit();
        if (ok && stream_closed_ && !stream_close_recorded_) {
          stream_close_recorded_ = true;
          ok = add(Journaled::kEvent, [&] { events_.push_back(stream_closed_event()); });
        }
        if (o.on_logger_commit) o.on_logger_commit();
        last_commit = std::chrono::steady_clock::now();
        if (ok && rotation_due()) ok = open_part();
      }
      if (n == 0) {
        if (producers_done && sh_.samples.empty() && sh_.estimates.empty() && sh_.events.empty() &&
            sh_.smoothed.empty() && sh_.jumps.empty())
          break;
        sleep_ms(5);
      }
    }
    if (ok) ok = commit();
    if (ok) {
      const std::uint64_t lost = sh_.lost_events.load();
      if (lost > 0)
        ok = check(
            w_.add_event(0, "queue_overflow",
                         std::to_string(lost) + " events not recorded: the event queue was full"));
      if (ok && sh_.lost_jumps.load() > 0)
        ok = check(w_.add_event(0, "queue_overflow",
                                std::to_string(sh_.lost_jumps.load()) +
                                    " jumps not recorded: the jump queue was full"));
      if (ok) ok = check(w_.set_meta("jumps_detected", jumps_detected_));
      if (ok)
        ok = check(w_.set_meta("run_lost_samples_queue", sh_.lost_samples.load())) &&
             check(w_.set_meta("run_lost_estimates_queue", sh_.lost_estimates.load())) &&
             check(w_.set_meta("run_lost_events_queue", lost));
      // rt_done was read with acquire above (producers_done): the histogram is complete.
      if (ok)
        ok = check(w_.set_meta("run_latency_median_us", sh_.latency.percentile_us(0.5))) &&
             check(w_.set_meta("run_latency_p999_us", sh_.latency.percentile_us(0.999))) &&
             check(w_.set_meta("run_latency_max_us", sh_.latency.max_us()));
    }
    if (w_.is_open()) {
      if (ok && (ok = check(w_.close()))) ++sh_.commits;
      if (!ok) (void)w_.close();
    }
  }

 private:
  /// The rows added since the last commit, in the order they were added, so that a failed
  /// insert or commit (a full disk) can be retried in smaller batches (docs/logging.md#full-disk).
  /// Cleared by every commit; its vectors keep their capacity (no allocation in the steady state).
  struct Journaled {
    enum Kind : std::uint8_t { kImu, kEstimate, kEvent, kSmoothed, kSegment, kJump } kind;
    std::uint32_t index;  ///< into the vector of its kind
  };
  struct SmoothedJournaled {
    LiveEstimate row;
    std::int64_t segment_id;
  };
  /// Rows per commit at most: bounds the journal (and what one failed commit puts at risk) when
  /// the logger runs as fast as possible; paced, the interval commits long before.
  static constexpr std::size_t kMaxJournalRows = 2048;

  /// Journals one row (`keep` appends it to its vector) and inserts it; a failed insert starts
  /// the recovery.
  template <class Keep>
  bool add(Journaled::Kind kind, Keep keep) {
    keep();
    order_.push_back({kind, static_cast<std::uint32_t>(count(kind) - 1)});
    const rec::Status s = insert(order_.back());
    if (!s.ok()) return recover(s);
    // A transaction needs its size twice on disk (WAL, then the checkpoint into the file): a
    // small one keeps a filling disk usable to the end.
    return order_.size() < kMaxJournalRows || commit();
  }

  std::size_t count(Journaled::Kind kind) const {
    switch (kind) {
      case Journaled::kImu:
        return imu_.size();
      case Journaled::kEstimate:
        return estimates_.size();
      case Journaled::kEvent:
        return events_.size();
      case Journaled::kSmoothed:
        return smoothed_.size();
      case Journaled::kSegment:
        return segments_.size();
      case Journaled::kJump:
        return jumps_.size();
    }
    return 0;
  }

  rec::Status insert(const Journaled& j) {
    switch (j.kind) {
      case Journaled::kImu:
        return w_.add_imu(imu_[j.index]);
      case Journaled::kEstimate:
        return w_.add_estimate(to_row(estimates_[j.index]));
      case Journaled::kEvent: {
        const StreamEvent& ev = events_[j.index];
        return w_.add_event(ev.time_ns, ev.kind, ev.text);
      }
      case Journaled::kSmoothed:
        return w_.add_smoothed(to_row(smoothed_[j.index].row), smoothed_[j.index].segment_id);
      case Journaled::kSegment:
        return w_.add_segment(segments_[j.index]);
      case Journaled::kJump:
        return w_.add_jump(jumps_[j.index]);
    }
    return rec::Status::success();
  }

  /// The journal's rows [first, last) are committed: count them, stream what they made safe.
  void committed(std::size_t first, std::size_t last) {
    for (std::size_t k = first; k < last; ++k) {
      switch (order_[k].kind) {
        case Journaled::kImu:
          ++sh_.samples_written;
          committed_sample_ns_ = imu_[order_[k].index].time_ns;
          break;
        case Journaled::kEstimate:
          ++sh_.estimates_written;
          committed_estimate_ns_ = estimates_[order_[k].index].time_ns;
          break;
        case Journaled::kEvent:
          ++sh_.events_written;
          break;
        case Journaled::kSmoothed:
          ++sh_.smoothed_rows;
          break;
        case Journaled::kSegment:
          break;
        case Journaled::kJump:
          // a landed jump is streamed once its row is in the file (docs/run.md#--stream)
          if (sh_.options.stream && !stream_closed_) stream_jump(jumps_[order_[k].index]);
          break;
      }
    }
    ++sh_.commits;
    // A streamed estimate is in the file, with its sample (docs/run.md#--stream): what another
    // program saw live survives a kill.
    std::size_t streamed = 0;
    while (!stream_closed_ && streamed < due_.size() &&
           due_[streamed].time_ns <= committed_sample_ns_ &&
           due_[streamed].time_ns <= committed_estimate_ns_)
      stream(due_[streamed++]);
    if (stream_closed_) {
      due_.clear();
    } else {
      due_.erase(due_.begin(), due_.begin() + static_cast<std::ptrdiff_t>(streamed));
    }
  }

  StreamEvent stream_closed_event() const {
    StreamEvent ev;
    ev.time_ns = committed_sample_ns_;
    ev.kind = "stream_closed";
    copy_text(ev.text, "--stream: stdout was closed (EPIPE): streaming stopped, recording goes on");
    std::fprintf(stderr, "jumptrack: %s\n", ev.text);
    return ev;
  }

  void clear_journal() {
    order_.clear();
    imu_.clear();
    estimates_.clear();
    events_.clear();
    smoothed_.clear();
    segments_.clear();
    jumps_.clear();
  }

  /// Commits the journal; a failure starts the recovery.
  bool commit() {
    if (order_.empty()) return true;
    const rec::Status s = w_.flush();
    if (!s.ok()) return recover(s);
    committed(0, order_.size());
    clear_journal();
    return true;
  }

  /// After a failed insert or commit: roll back and commit the journal again in halves, quarters
  /// ... down to single rows, so that a disk that fills up keeps every row that still fits. Gives
  /// up (the run stops, everything committed so far stays) when one row does not fit.
  bool recover(const rec::Status& first_failure) {
    if (!w_.rollback().ok()) return check(first_failure);
    // The raw samples first: they are the recording; estimates can be made again (`filter`).
    std::stable_partition(order_.begin(), order_.end(),
                          [](const Journaled& j) { return j.kind == Journaled::kImu; });
    std::size_t done = 0, chunk = std::max<std::size_t>(order_.size() / 2, 1);
    rec::Status last = first_failure;
    while (done < order_.size()) {
      chunk = std::min(chunk, order_.size() - done);
      rec::Status s;
      for (std::size_t k = done; k < done + chunk && s.ok(); ++k) s = insert(order_[k]);
      if (s.ok()) s = w_.flush();
      if (s.ok()) {
        committed(done, done + chunk);
        done += chunk;
        continue;
      }
      last = s;
      if (!w_.rollback().ok() || chunk == 1) {
        sh_.lost_at_write_failure = order_.size() - done;
        return check(last);
      }
      chunk /= 2;
    }
    ++sh_.write_recoveries;
    clear_journal();
    return true;
  }

  bool check(const rec::Status& s) {
    if (s.ok()) return true;
    if (!sh_.fatal.load()) {
      sh_.error = s.message() + " (the recording up to the last commit is kept)";
      sh_.error_code = s.code;
      sh_.fatal.store(true);
    }
    return false;
  }

  bool open_part() {
    if (w_.is_open() && !(commit() && check(w_.close()))) return false;
    const std::string path = sh_.options.path_for_part(sh_.files);
    rec::WriterOptions wo;
    wo.mode = rec::OpenMode::kCreateNew;
    wo.batch_rows = 0;  // commits only on the interval
    // Paced, a commit holds a tenth of a second of rows: small pages keep what each commit
    // rewrites small (the card's writes); as fast as possible, commits are full and 8 KiB
    // pages save CPU (docs/recording-format.md#journal-batching-and-durability).
    wo.page_size_bytes = sh_.options.wait_for_queues ? 8192 : 4096;
    (void)parse_synchronous(sh_.config.log.synchronous, wo.synchronous);
    wo.estimate_detail = sh_.config.log.estimate_detail == "full" ? rec::EstimateDetail::kFull
                                                                  : rec::EstimateDetail::kDefault;
    if (!check(w_.open(path, wo))) return false;
    path_ = path;
    opened_ = std::chrono::steady_clock::now();
    ++sh_.files;
    if (sh_.options.write_meta && !check(sh_.options.write_meta(w_))) return false;
    return check(w_.set_meta("run_part", sh_.files - 1)) && check(w_.flush());
  }

  bool rotation_due() const {
    const LogConfig& l = sh_.config.log;
    if (l.rotate_duration_s > 0 && std::chrono::steady_clock::now() - opened_ >=
                                       std::chrono::duration<double>(l.rotate_duration_s))
      return true;
    if (l.rotate_size_mb > 0) {
      double bytes = 0;
      struct stat st {};
      if (::stat(path_.c_str(), &st) == 0) bytes += static_cast<double>(st.st_size);
      if (::stat((path_ + "-wal").c_str(), &st) == 0) bytes += static_cast<double>(st.st_size);
      if (bytes >= l.rotate_size_mb * 1e6) return true;
    }
    return false;
  }

  void stream(const LiveEstimate& e) {
    Vec4<double> q(
        static_cast<double>(e.x[kQuat.offset]), static_cast<double>(e.x[kQuat.offset + 1]),
        static_cast<double>(e.x[kQuat.offset + 2]), static_cast<double>(e.x[kQuat.offset + 3]));
    const bool body = sh_.config.mounting.report_body_frame;
    if (body) q = quat_multiply(q, quat_conjugate(q_body_sensor_));  // q_global_body
    // The logger thread, never the real-time one: the line is built on the heap (docs/run.md).
    const json::NumberFormat quat{7, true, false}, metres{5, true, false};
    json::Writer w(json::Spacing::kCompact);
    w.begin_object().member("index", static_cast<unsigned long long>(e.index));
    w.member("time_ns", static_cast<long long>(e.time_ns))
        .member("frame", body ? "body" : "sensor");
    w.key("q")
        .begin_array()
        .value(q(0), quat)
        .value(q(1), quat)
        .value(q(2), quat)
        .value(q(3), quat)
        .end_array();
    auto xyz = [&](const char* name, int offset) {
      w.key(name).begin_array();
      for (int i = 0; i < 3; ++i) w.value(static_cast<double>(e.x[offset + i]), metres);
      w.end_array();
    };
    xyz("pos_global_m", kPos.offset);
    xyz("vel_global_mps", kVel.offset);
    w.member("at_rest", e.at_rest).end_object();
    // SIGPIPE is ignored (cli/cmd_run.cpp): a reader that went away gives EPIPE here, which
    // stops the stream, not the recording (docs/run.md#--stream).
    if (std::printf("%s\n", w.str().c_str()) < 0 || std::fflush(stdout) != 0) {
      stream_closed_ = true;
    }
  }

  /// One --stream line per landed jump: {"type":"jump", ...} (docs/run.md#--stream).
  void stream_jump(const rec::JumpRow& j) {
    const json::NumberFormat metres{5, true, false}, ms{1, true, false};
    json::Writer w(json::Spacing::kCompact);
    w.begin_object().member("type", "jump").member("jump_id", static_cast<long long>(j.jump_id));
    w.member("kind", j.kind)
        .member("takeoff_ns", static_cast<long long>(j.takeoff_ns))
        .member("landing_ns", static_cast<long long>(j.landing_ns));
    w.member("flight_time_ms", j.flight_time_s * 1e3, ms)
        .member("height_flight_m", j.height_flight_m, metres)
        .member("height_velocity_m", j.height_velocity_m, metres)
        .member("takeoff_velocity_mps", j.takeoff_velocity_mps, metres)
        .member("peak_landing_g", j.peak_landing_accel_mps2 / kStandardGravity_mps2, ms)
        .member("landing_saturated", j.landing_saturated)
        .member("contact_time_ms", j.contact_time_s * 1e3, ms)
        .member("rsi", j.rsi, metres)
        .member("heights_agree", height_agreement(j).agree);
    w.end_object();
    if (std::printf("%s\n", w.str().c_str()) < 0 || std::fflush(stdout) != 0) stream_closed_ = true;
  }

  Shared& sh_;
  rec::RecordingWriter w_;
  std::string path_;
  std::chrono::steady_clock::time_point opened_;
  std::int64_t last_stream_ns_ = INT64_MIN / 2;
  Vec4<double> q_body_sensor_;
  // The journal (rows since the last commit) and the estimates waiting to be streamed.
  std::vector<Journaled> order_;
  std::vector<jt::ImuSample> imu_;
  std::vector<LiveEstimate> estimates_;
  std::vector<StreamEvent> events_;
  std::vector<SmoothedJournaled> smoothed_;
  std::vector<rec::SegmentRow> segments_;
  std::vector<rec::JumpRow> jumps_;
  std::vector<LiveEstimate> due_;
  JumpMetricOptions jump_options_;
  rec::JumpRow previous_jump_;
  bool any_jump_ = false;
  std::int64_t jumps_detected_ = 0;
  std::int64_t committed_sample_ns_ = INT64_MIN, committed_estimate_ns_ = INT64_MIN;
  bool stream_closed_ = false, stream_close_recorded_ = false;
};

/// SCHED_FIFO for the calling thread; false (and why) when not permitted.
bool make_realtime(int priority, std::string& why) {
  sched_param sp{};
  sp.sched_priority = priority;
  const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  if (rc == 0) return true;
  why = std::strerror(rc);
  return false;
}

}  // namespace

RunResult run_loop(hal::ImuSource& source, const RunOptions& options) {
  RunResult result;
  // Every buffer, before locking memory and before the recording exists: a board without the
  // memory for the configured sizes gets a message naming them, and no file.
  std::unique_ptr<Shared> sh;
  try {
    sh = std::make_unique<Shared>(options);
  } catch (const std::bad_alloc&) {
    const RunConfig& rc = options.config.run;
    result.exit_code = 1;
    result.error_code = ErrorCode::kUsage;
    result.error =
        "not enough memory for the run's buffers: lower smoother.capacity_samples (" +
        std::to_string(options.config.smoother.capacity_samples) +
        "), run.smoother_headroom_samples (" + std::to_string(rc.smoother_headroom_samples) +
        ") or the run.*_queue_capacity sizes (docs/configuration.md#accepted-ranges-and-limits)";
    return result;
  }
  if (const hal::Status st = source.start(); !st.ok()) {
    char why[200];
    result.exit_code = 1;
    result.error_code = st.code;
    result.error = std::string(source.name()) + ": " + hal::format_status(st, why, sizeof why);
    return result;
  }
  const bool realtime = options.config.run.realtime;
  if (realtime) {
    if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) {
      result.memory_locked = true;
    } else {
      rlimit rl{};
      getrlimit(RLIMIT_MEMLOCK, &rl);
      std::fprintf(stderr,
                   "jumptrack: warning: mlockall failed (%s, RLIMIT_MEMLOCK %llu kB): memory not "
                   "locked, page "
                   "faults can delay samples; run as root or set LimitMEMLOCK=infinity\n",
                   std::strerror(errno), static_cast<unsigned long long>(rl.rlim_cur / 1024));
    }
  }
  std::thread logger([&] { Logger(*sh).run(); });
  std::thread smoother([&] { smoother_thread(*sh); });
  std::thread rt([&] {
    if (realtime) {
      std::string why;
      result.realtime_scheduling = make_realtime(options.config.run.realtime_priority, why);
      if (!result.realtime_scheduling)
        std::fprintf(
            stderr,
            "jumptrack: warning: SCHED_FIFO refused (%s): the real-time thread runs with normal "
            "priority; run as root or give jumptrack CAP_SYS_NICE\n",
            why.c_str());
    }
    realtime_thread(*sh, source);
  });
  // Live status line on the calling thread (reads atomics only).
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t prev_samples = 0;
  auto prev_t = t0;
  while (!sh->rt_done.load(std::memory_order_acquire)) {
    sleep_ms(options.status_line ? 250 : 20);
    if (!options.status_line) continue;
    const auto now = std::chrono::steady_clock::now();
    const std::uint64_t n = sh->live_samples.load();
    const double rate =
        static_cast<double>(n - prev_samples) / std::chrono::duration<double>(now - prev_t).count();
    prev_samples = n;
    prev_t = now;
    std::fprintf(
        stderr,
        "\r%8.1f s  %7.0f Hz  %llu samples  drops %llu  %-6s  p = (%+.2f, %+.2f, %+.2f) m   ",
        std::chrono::duration<double>(now - t0).count(), rate, static_cast<unsigned long long>(n),
        static_cast<unsigned long long>(sh->live_lost.load() + sh->lost_samples.load()),
        sh->live_rest.load() ? "rest" : "moving", static_cast<double>(sh->live_pos[0].load()),
        static_cast<double>(sh->live_pos[1].load()), static_cast<double>(sh->live_pos[2].load()));
  }
  rt.join();
  smoother.join();
  logger.join();
  if (options.status_line) std::fprintf(stderr, "\n");
  if (result.memory_locked) munlockall();

  const PipelineSummary& ps = sh->pipeline.summary();
  result.samples = ps.samples;
  result.estimates = sh->estimates_written;
  result.events = sh->events_written;
  result.segments = sh->segments.load();
  result.smoothed_rows = sh->smoothed_rows;
  result.lost_samples_queue = sh->lost_samples.load();
  result.lost_estimates_queue = sh->lost_estimates.load();
  result.lost_events_queue = sh->lost_events.load();
  result.source_lost_samples = source.lost_samples();
  result.history_holes = sh->pipeline.history().holes();
  result.commits = sh->commits;
  result.files = sh->files;
  result.sample_queue_high_water = sh->samples.high_water();
  result.estimate_queue_high_water = sh->estimates.high_water();
  result.latency_median_us = sh->latency.percentile_us(0.5);
  result.latency_p999_us = sh->latency.percentile_us(0.999);
  result.latency_max_us = sh->latency.max_us();
  result.write_recoveries = sh->write_recoveries;
  result.lost_at_write_failure = sh->lost_at_write_failure;
  if (sh->fatal.load()) {
    result.exit_code = 1;
    result.error_code = sh->error_code;
    result.error = sh->error;
  }
  return result;
}

}  // namespace jt::app
