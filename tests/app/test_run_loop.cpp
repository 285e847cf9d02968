// The run loop's hand-offs: the history ring's pins as the pipeline uses them (the ring's own
// tests are tests/core/test_history.cpp), a smoother that falls behind, and a disk stall that fills
// the logger queue (losses counted and recorded, the run goes on).
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/app/run_loop.hpp"
#include "jumptrack/app/sample_source.hpp"
#include "jumptrack/host_sim/emulated_chip_source.hpp"
#include "jumptrack/recording/reader.hpp"

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {
/// Collects what the streaming pipeline hands out; pins every segment and never finishes one
/// (a smoother that has stalled).
class StalledSmootherSink : public StreamSink {
 public:
  explicit StalledSmootherSink(StreamingPipeline& p) : p_(p) {}
  void on_estimate(const LiveEstimate&) override { ++estimates; }
  void on_event(const StreamEvent& e) override {
    overruns += std::string(e.kind) == "smoother_overrun";
  }
  void on_segment(const SegmentJob& job) override {
    // every job handed out lies after any hole (entries the writer had to skip)
    if (p_.history().has_hole() && job.first <= p_.history().hole_last()) ++jobs_into_hole;
    if (jobs.empty()) CHECK_TRUE(p_.history().note_handed(job.first));
    jobs.push_back(job);
  }
  StreamingPipeline& p_;
  std::vector<SegmentJob> jobs;
  int estimates = 0, overruns = 0, jobs_into_hole = 0;
};
}  // namespace

TEST_GROUP(RunLoop){};

TEST(RunLoop, StalledSmootherLeavesHolesAndNoSegmentStartsInOne) {
  AppConfig config;
  config.smoother.capacity_samples = 4000;
  config.sim.jump.sway = false;  // still rests: one movement per jump, as before the realism
  config.sim.jump.wobble = false;
  auto samples = simulate_for_run(config, "jump", 0.0);
  CHECK_TRUE(samples.ok());
  StreamingPipeline p(config, 1000, 1000);  // 5000 entries: the jump's 3 movements need more
  StalledSmootherSink sink(p);
  for (const auto& s : samples.value()) p.push(s, sink);
  p.finish(sink);
  LONGS_EQUAL(static_cast<long>(samples.value().size()),
              sink.estimates);  // the filter never waited
  CHECK_TRUE(p.history().has_hole());
  // The first movement stays pinned for good: the other two (of the jump's three) fall into
  // the hole, each reported, none handed out.
  LONGS_EQUAL(1, static_cast<long>(sink.jobs.size()));
  LONGS_EQUAL(2, sink.overruns);
  LONGS_EQUAL(0, sink.jobs_into_hole);
}

TEST(RunLoop, DiskStallFillsTheQueueLossesAreCountedAndRecordedAndTheRunGoesOn) {
  AppConfig config;
  config.run.realtime = false;
  config.run.sample_queue_capacity = 256;
  config.run.estimate_queue_capacity = 256;
  auto samples = simulate_for_run(config, "static", 3.0);
  CHECK_TRUE(samples.ok());
  const std::size_t n = samples.value().size();
  SampleSource source(std::move(samples.value()), config.sim.rate_hz, true, "sim static");
  char dir[] = "/tmp/jt_run_stall_XXXXXX";
  CHECK_TRUE(mkdtemp(dir) != nullptr);
  const std::string path = std::string(dir) + "/stall.db";
  RunOptions o;
  o.config = config;
  o.path_for_part = [&](int) { return path; };
  int commits = 0;
  o.on_logger_commit = [&] {  // the third commit takes 1 s: an SD card stall
    if (++commits == 3) std::this_thread::sleep_for(std::chrono::seconds(1));
  };
  const RunResult r = run_loop(source, o);
  LONGS_EQUAL(0, r.exit_code);
  UNSIGNED_LONGS_EQUAL(n, r.samples);  // the filter saw every sample
  // 1 s at 1 kHz into 256 slots: about 700 lost, never silently
  CHECK_TRUE(r.lost_samples_queue > 500);
  rec::RecordingReader reader;
  CHECK_TRUE(reader.open(path).ok());
  auto imu = reader.read_imu();
  CHECK_TRUE(imu.ok());
  UNSIGNED_LONGS_EQUAL(n, imu.value().size() + r.lost_samples_queue);
  auto events = reader.read_events();
  CHECK_TRUE(events.ok());
  unsigned long long lost_in_events = 0;
  for (const auto& e : events.value()) {
    unsigned long long samples_lost = 0, estimates_lost = 0;
    if (e.kind == "queue_overflow" &&
        std::sscanf(e.text.c_str(), "%llu raw samples and %llu estimates", &samples_lost,
                    &estimates_lost) == 2)
      lost_in_events += samples_lost;
  }
  UNSIGNED_LONGS_EQUAL(r.lost_samples_queue, lost_in_events);
  auto lost_meta = reader.get_meta_int("run_lost_samples_queue");
  CHECK_TRUE(lost_meta.ok());
  UNSIGNED_LONGS_EQUAL(r.lost_samples_queue, static_cast<unsigned long long>(lost_meta.value()));
  reader.close();
  std::remove((path + "-wal").c_str());
  std::remove((path + "-shm").c_str());
  std::remove(path.c_str());
  rmdir(dir);
}

namespace {
/// A smoother that finishes each segment `lag` samples after it was handed out.
class SlowSmootherSink : public StreamSink {
 public:
  SlowSmootherSink(StreamingPipeline& p, int lag) : p_(p), lag_(lag) {}
  void on_estimate(const LiveEstimate&) override {
    if (busy_ && --left_ == 0) {
      p_.history().note_done();
      busy_ = false;
    }
  }
  void on_event(const StreamEvent& e) override {
    overruns += std::string(e.kind) == "smoother_overrun";
  }
  void on_segment(const SegmentJob& job) override {
    CHECK_FALSE(busy_);
    CHECK_TRUE(p_.history().note_handed(job.first));
    busy_ = true;
    left_ = lag_;
    ++jobs;
  }
  StreamingPipeline& p_;
  int lag_, left_ = 0, jobs = 0, overruns = 0;
  bool busy_ = false;
};
}  // namespace

TEST(RunLoop, HeadroomCoversASmootherThatTakesItsTime) {
  AppConfig config;
  config.smoother.capacity_samples = 4000;
  config.sim.jump.sway = false;  // still rests: one movement per jump, as before the realism
  config.sim.jump.wobble = false;
  auto samples = simulate_for_run(config, "jump", 0.0);
  CHECK_TRUE(samples.ok());
  {
    StreamingPipeline p(config, 1000, 1000);  // 1000 entries of headroom, the smoother needs 800
    SlowSmootherSink sink(p, 800);
    for (const auto& s : samples.value()) p.push(s, sink);
    p.finish(sink);
    LONGS_EQUAL(3, sink.jobs);
    LONGS_EQUAL(0, sink.overruns);
    CHECK_FALSE(p.history().has_hole());
  }
  {
    // No headroom and a smoother that takes 5000 samples: the 3000-entry ring wraps onto the
    // pinned movement before it is done; those slots become a hole, reported as an overrun.
    config.smoother.capacity_samples = 3000;
    StreamingPipeline p(config, 1000, 0);
    SlowSmootherSink sink(p, 5000);
    for (const auto& s : samples.value()) p.push(s, sink);
    p.finish(sink);
    CHECK_TRUE(p.history().has_hole());
    CHECK_TRUE(sink.overruns >= 1);
  }
}

namespace {
class CollectSink : public StreamSink {
 public:
  void on_estimate(const LiveEstimate& e) override { estimates.push_back(e); }
  void on_event(const StreamEvent& e) override { kinds.push_back(e.kind); }
  void on_segment(const SegmentJob&) override {}
  int count(const std::string& kind) const {
    int n = 0;
    for (const auto& k : kinds) n += k == kind;
    return n;
  }
  std::vector<LiveEstimate> estimates;
  std::vector<std::string> kinds;
};
}  // namespace

// NaN, a saturated axis, time going backwards and a gap: each flagged, none fused where it
// must not be, one estimate per sample, and the filter stays finite with a unit quaternion.
TEST(RunLoop, BadSamplesAreFlaggedAndTheFilterStaysFinite) {
  AppConfig config;
  auto sim = simulate_for_run(config, "static", 4.0);
  CHECK_TRUE(sim.ok());
  std::vector<jt::ImuSample> imu = sim.value();
  imu[1000].accel_sensor_mps2[0] = std::nanf("");
  imu[1500].flags |= jt::kFlagSaturatedAccelZ;
  imu[1500].accel_sensor_mps2[2] = 160.0f;     // clipped at full scale: not fused
  imu[1700].flags |= jt::kFlagSaturatedRateX;  // a clipped rate: fused with the clip's wide σ
  imu[1700].rate_sensor_radps[0] = 34.9f;
  imu[2000].time_ns = imu[1998].time_ns;  // backwards by one period
  for (std::size_t k = 2500; k < imu.size(); ++k) imu[k].time_ns += 3'000'000'000;  // a 3 s gap
  imu[2500].flags |= jt::kFlagGapBefore;
  StreamingPipeline p(config, 1000, 0);
  CollectSink sink;
  for (const auto& s : imu) p.push(s, sink);
  p.finish(sink);
  LONGS_EQUAL(static_cast<long>(imu.size()), static_cast<long>(sink.estimates.size()));
  CHECK_TRUE(sink.count("rejected_sample") >= 2);  // the NaN and the step backwards
  LONGS_EQUAL(1, sink.count("gap"));
  LONGS_EQUAL(1, sink.count("dropped_samples"));
  CHECK_TRUE((sink.estimates[1000].status & kStatusRejectedInput) != 0);
  CHECK_TRUE((sink.estimates[2000].status & kStatusRejectedInput) != 0);
  CHECK_TRUE((sink.estimates[1500].status & kStatusSkippedSaturated) != 0);
  CHECK_TRUE((sink.estimates[1700].status & kStatusSkippedSaturated) != 0);  // the driver's flag
  CHECK_TRUE((sink.estimates[1699].status & kStatusSkippedSaturated) == 0);
  double worst = 0.0;
  for (const auto& e : sink.estimates) {
    double q2 = 0.0;
    for (int i = 0; i < state::kSize; ++i)
      CHECK_TRUE(std::isfinite(e.x[i]) && std::isfinite(e.var[i]));
    for (int i = 0; i < 4; ++i) q2 += static_cast<double>(e.x[i]) * static_cast<double>(e.x[i]);
    worst = std::max(worst, std::abs(std::sqrt(q2) - 1.0));
  }
  CHECK_TRUE(worst <= 1e-6);
  // at rest all along: the saturated sample did not pull the position away
  DOUBLES_EQUAL(0.0, sink.estimates.back().x[state::kPos.offset + 2], 0.01);
}

namespace {
/// The emulated chip with bus faults injected from the real-time thread itself (the thread
/// that drives the emulator): one transient EIO at read `single`, and EIO on the first
/// transfer of `burst` consecutive reads from read `burst_from` (enough to make the chip source
/// re-initialise the chip).
class FaultingSource : public hal::ImuSource {
 public:
  FaultingSource(sim::EmulatedChipSource& chip, int single, int burst_from, int burst)
      : chip_(chip), single_(single), burst_from_(burst_from), burst_(burst) {}
  hal::Status start() override { return chip_.start(); }
  hal::Status read(jt::ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                   hal::SourceRead& result) override {
    const int n = reads_++;
    if (n == single_ || (n >= burst_from_ && n < burst_from_ + burst_))
      chip_.faults().fail_transfer(0, EIO);
    return chip_.read(out, capacity, timeout_ms, result);
  }
  bool poll_event(hal::SourceEvent& event) override { return chip_.poll_event(event); }
  double nominal_rate_hz() const override { return chip_.nominal_rate_hz(); }
  const char* name() const override { return chip_.name(); }
  std::uint64_t lost_samples() const override { return chip_.lost_samples(); }

 private:
  sim::EmulatedChipSource& chip_;
  int reads_ = 0;
  const int single_, burst_from_, burst_;
};
}  // namespace

TEST(RunLoop, BusFaultsDuringARunAreReportedRecoveredAndCounted) {
  // issue 8: the HAL's injected bus faults during a run are reported, recovered and counted,
  // and the run goes on. ICM-42688-P through its emulator, 6 s of sim static at 1 kHz.
  sim::EmulatedChipOptions eo;
  eo.sim.motion = "static";
  eo.sim.duration_s = 6.0;
  eo.device.chip = hal::ChipKind::kIcm42688;
  eo.device.odr_hz = 1000;
  auto chip = sim::EmulatedChipSource::create(eo);
  CHECK_TEXT(chip.ok(), chip.message().c_str());
  const std::size_t n = chip.value()->simulation().imu.size();
  const int max_failures = eo.device.max_consecutive_failures;
  FaultingSource source(*chip.value(), 100, 300, max_failures);
  AppConfig config;
  config.run.realtime = false;
  char dir[] = "/tmp/jt_run_faults_XXXXXX";
  CHECK_TRUE(mkdtemp(dir) != nullptr);
  const std::string path = std::string(dir) + "/faults.db";
  RunOptions o;
  o.config = config;
  o.path_for_part = [&](int) { return path; };
  o.wait_for_queues = true;
  const RunResult r = run_loop(source, o);
  LONGS_EQUAL(0, r.exit_code);

  rec::RecordingReader reader;
  CHECK_TRUE(reader.open(path).ok());
  auto imu = reader.read_imu();
  auto events = reader.read_events();
  CHECK_TRUE(imu.ok() && events.ok());
  int bus_errors = 0, reinitialised = 0;
  for (const auto& e : events.value()) {
    bus_errors += e.kind == "bus_error";
    reinitialised += e.kind == "chip_reinitialised";
  }
  const std::string msg = std::to_string(bus_errors) + " bus_error, " +
                          std::to_string(reinitialised) + " chip_reinitialised events; " +
                          std::to_string(imu.value().size()) + " of " + std::to_string(n) +
                          " samples recorded, source lost " + std::to_string(r.source_lost_samples);
  UT_PRINT(msg.c_str());
  LONGS_EQUAL_TEXT(1 + max_failures, bus_errors, msg.c_str());  // every failed transfer reported
  LONGS_EQUAL_TEXT(1, reinitialised, msg.c_str());              // the burst re-initialised the chip
  // The run went on to the end of the simulation, and what was lost is counted, not hidden.
  CHECK_TEXT(imu.value().back().time_ns >= static_cast<std::int64_t>(5.9e9), msg.c_str());
  UNSIGNED_LONGS_EQUAL(n, imu.value().size() + r.source_lost_samples);
  bool gap_flagged = false;
  for (const auto& s : imu.value())
    gap_flagged = gap_flagged || (s.flags & jt::kFlagGapBefore) != 0;
  CHECK_TEXT(r.source_lost_samples == 0 || gap_flagged, msg.c_str());
  reader.close();
  std::remove(path.c_str());
  rmdir(dir);
}
