// jumptrack filter as a library function (use_cases.hpp).
#include <malloc.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <cstdio>
#include <filesystem>
#include <map>
#include <new>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/analysis/calibration.hpp"
#include "jumptrack/recording/atomic_file.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"

#ifndef JT_SOFTWARE_VERSION
#define JT_SOFTWARE_VERSION "0.0.0"
#endif

namespace jt::app {

const char* software_version() { return JT_SOFTWARE_VERSION; }

rec::WriterOptions derived_output_options(bool overwrite, std::vector<std::string> inputs) {
  rec::WriterOptions o;
  o.mode = overwrite ? rec::OpenMode::kOverwrite : rec::OpenMode::kCreateNew;
  // Outputs made from other files (sim, filter) can be made again: no sync per commit (a
  // quarter of filter's time), one at close (RecordingWriter::close). `run` keeps its own.
  o.synchronous = rec::Synchronous::kOff;
  // Nothing at the output path until the file is complete; never over an input.
  o.atomic = true;
  o.inputs = std::move(inputs);
  return o;
}

Status input_failure(Status s) {
  if (s.code == ErrorCode::kFailed) s.code = ErrorCode::kBadInput;
  return s;
}

Result<std::int64_t> first_imu_time_ns(const rec::RecordingReader& reader) {
  std::int64_t t0_ns = 0;
  if (auto s = reader.for_each_imu([&](const jt::ImuSample& x) {
        t0_ns = x.time_ns;
        return false;
      });
      !s.ok())
    return input_failure(s);
  return t0_ns;
}

Status with_context(Status s, const std::string& prefix) {
  s.text = prefix + s.message();
  return s;
}

namespace {

/// What the filter hands to its writer thread: rows in the order of their tables.
struct WriteChunk {
  std::vector<rec::EstimateRow> estimates;
  std::vector<PipelineEvent> events;
  std::vector<SmoothedSegment> segments;
  bool empty() const { return estimates.empty() && events.empty() && segments.empty(); }
};

/// The filter computes on one core while SQLite copies the input's tables and writes the rows
/// on the other (issue 18: a quarter of `filter` was SQLite). Bounded: the filter waits when
/// the writer is kMaxChunks behind.
class WriteQueue {
 public:
  static constexpr std::size_t kChunkRows = 4096;
  static constexpr std::size_t kMaxChunks = 16;

  void push(WriteChunk&& c) {
    std::unique_lock<std::mutex> lock(m_);
    room_.wait(lock, [&] { return q_.size() < kMaxChunks || stopped_; });
    if (stopped_) return;  // the writer failed: the rows have nowhere to go
    q_.push_back(std::move(c));
    ready_.notify_one();
  }
  void finish() {
    std::lock_guard<std::mutex> lock(m_);
    finished_ = true;
    ready_.notify_one();
  }
  /// The writer gave up (a failed write): producers stop waiting.
  void stop() {
    std::lock_guard<std::mutex> lock(m_);
    stopped_ = true;
    q_.clear();
    room_.notify_all();
  }
  /// The output's filter meta (key, value), known once the configuration is final (after the
  /// calibration); the writer waits for it after copying the input's tables.
  using Meta = std::vector<std::pair<std::string, std::string>>;
  void set_meta(Meta meta) {
    std::lock_guard<std::mutex> lock(m_);
    meta_ = std::move(meta);
    has_meta_ = true;
    ready_.notify_one();
  }
  /// false when the run was abandoned before the meta came (stop(), or finish() without it).
  bool wait_meta(Meta& out) {
    std::unique_lock<std::mutex> lock(m_);
    ready_.wait(lock, [&] { return has_meta_ || stopped_ || finished_; });
    if (!has_meta_ || stopped_) return false;
    out = std::move(meta_);
    return true;
  }
  /// false when finished and drained.
  bool pop(WriteChunk& out) {
    std::unique_lock<std::mutex> lock(m_);
    ready_.wait(lock, [&] { return !q_.empty() || finished_; });
    if (q_.empty()) return false;
    out = std::move(q_.front());
    q_.pop_front();
    room_.notify_one();
    return true;
  }

 private:
  std::mutex m_;
  std::condition_variable ready_, room_;
  std::deque<WriteChunk> q_;
  Meta meta_;
  bool has_meta_ = false, finished_ = false, stopped_ = false;
};

/// Joins the writer thread on every way out of filter_recording: an early return (a bad input
/// found after the writer started) stops the queue first, so the writer gives up; the writer's
/// temporary is then removed with it.
class WriterJoin {
 public:
  WriterJoin(WriteQueue& q, std::thread& t) : q_(q), t_(t) {}
  WriterJoin(const WriterJoin&) = delete;
  WriterJoin& operator=(const WriterJoin&) = delete;
  ~WriterJoin() {
    if (!t_.joinable()) return;
    q_.stop();
    q_.finish();
    t_.join();
  }

 private:
  WriteQueue& q_;
  std::thread& t_;
};

}  // namespace

Result<FilterReport> filter_recording(const FilterRequest& a) {
  AppConfig cfg = a.config;
  if (a.no_smoother) cfg.smoother.enabled = false;
  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok()) return input_failure(s);
  if (auto s = reader.check_imu_not_empty(); !s.ok()) return input_failure(s);
  // Refused before the (long) filter run; open() below checks again.
  if (auto s = rec::check_output_not_input(a.out, {a.in, a.calibration}); !s.ok()) return s;
  if (static_cast<int>(a.calibration_from_truth) + static_cast<int>(a.calibrate) +
          static_cast<int>(!a.calibration.empty()) >
      1)
    return Status::failure(
        "use one of --calibration FILE, --calibrate and --calibration-from-truth");
  if (a.original_derivation && (a.calibration_from_truth || a.calibrate || !a.calibration.empty()))
    return Status::failure(
        "--original-derivation is the seed's filter without calibration: it cannot be combined "
        "with "
        "--calibration, --calibrate or --calibration-from-truth");
  if (a.original_derivation) apply_original_derivation(cfg);
  std::optional<CalibrationRecord> calibration;
  if (!a.calibration.empty()) {
    auto c = load_calibration(a.calibration);
    if (!c.ok()) return input_failure(c);
    calibration = c.value();
  }
  if (a.calibration_from_truth) {
    auto errors = reader.true_sensor_errors();
    if (!errors.ok())
      return Status::failure(errors.message() +
                             " (--calibration-from-truth needs a simulated recording)");
    apply_known_sensor_errors(errors.value(), cfg.filter);
  }
  // Destroyed without a successful close() (an error, an exception), the writer removes its
  // temporary: nothing partial reaches a.out.
  rec::RecordingWriter w;
  rec::WriterOptions wo = derived_output_options(a.overwrite, {a.in, a.calibration});
  wo.estimate_detail = cfg.log.estimate_detail == "full" ? rec::EstimateDetail::kFull
                                                         : rec::EstimateDetail::kDefault;
  if (auto s = w.open(a.out, wo); !s.ok()) return s;

  // The writer thread starts before the samples are read: SQLite copies the input's tables (a
  // third of the CPU of `filter`) on the other core while this one reads and prepares them.
  // Then the filter meta (once the configuration is final), then the rows as they come.
  WriteQueue queue;
  rec::Status write_status;
  std::thread writer([&] {
    rec::Status st = w.copy_from(reader);
    WriteQueue::Meta meta;
    if (!queue.wait_meta(meta)) {  // abandoned: a bad input found while copying
      write_status = st;
      return;
    }
    for (const auto& [key, value] : meta)
      if (st.ok()) st = w.set_meta(key, value);
    WriteChunk c;
    while (st.ok() && queue.pop(c)) {
      for (const rec::EstimateRow& row : c.estimates)
        if (st.ok()) st = w.add_estimate(row);
      for (const PipelineEvent& e : c.events)
        if (st.ok()) st = w.add_event(e.time_ns, e.kind, e.text);
      for (const SmoothedSegment& seg : c.segments) {
        if (seg.smoothed)
          for (const auto& row : seg.rows)
            if (st.ok()) st = w.add_smoothed(row, seg.id);
        if (st.ok()) st = w.add_segment(seg.summary);
      }
    }
    if (!st.ok()) queue.stop();
    write_status = st;
  });
  const WriterJoin join_writer(queue, writer);

  auto imu = reader.read_imu();
  if (!imu.ok()) return input_failure(imu);
  std::vector<bool> rest_labels;
  if (a.rest_from_truth) {
    auto truth = reader.read_truth();
    if (!truth.ok()) return input_failure(truth);
    if (truth.value().size() != imu.value().size())
      return Status::failure(
          a.in + ": --rest-from-truth needs one truth row per imu sample (found " +
          std::to_string(truth.value().size()) + " truth rows, " +
          std::to_string(imu.value().size()) +
          " imu samples): use a simulated recording or an import with labels (jumptrack "
          "import pyshoe|broad)");
    for (std::size_t k = 0; k < imu.value().size(); ++k) {
      if (truth.value()[k].time_ns != imu.value()[k].time_ns)
        return Status::failure(a.in + ": --rest-from-truth: truth row " + std::to_string(k) +
                               " is at " + std::to_string(truth.value()[k].time_ns) +
                               " ns, imu sample at " + std::to_string(imu.value()[k].time_ns) +
                               " ns: the truth must be sampled with the imu");
      rest_labels.push_back(truth.value()[k].at_rest);
    }
  }
  if (a.calibrate) {  // pass 1: calibrate from the recording's own rests
    calib::CalibrationOptions co;
    co.gravity_mps2 = cfg.filter.gravity_mps2;
    auto r = calib::calibrate(imu.value(), co);
    if (!r.ok()) return with_context(r, "--calibrate: " + a.in + ": ");
    auto sensor = reader.get_meta("sensor_model");
    calibration = make_record(r.value(), sensor.ok() ? sensor.value() : "unknown", a.in);
    if (a.note) {
      char line[512];
      std::snprintf(line, sizeof line,
                    "calibrated from %d static poses of %s: residual RMS %.5f m/s^2",
                    r.value().poses, a.in.c_str(), r.value().residual_rms_mps2);
      a.note(line);
    }
  }
  if (calibration) {
    apply_calibration(*calibration, cfg.filter, cfg.init);
    correct_samples(calibration->errors, imu.value());
    double t_c = 0.0;
    if (a.warning && calibration->has_temperature && mean_temperature(imu.value(), t_c) &&
        std::abs(t_c - calibration->temperature_c) > a.max_temperature_diff_c) {
      char line[1024];
      std::snprintf(line, sizeof line,
                    "%s was recorded at %.1f C, the calibration at %.1f C (more than %.1f C "
                    "apart): biases drift "
                    "with temperature; calibrate at this temperature",
                    a.in.c_str(), t_c, calibration->temperature_c, a.max_temperature_diff_c);
      a.warning(line);
    }
  }

  queue.set_meta({{"filter_config_toml", to_toml(cfg)},
                  {"filter_software_version", software_version()},
                  {"filter_calibration", a.calibration_from_truth ? "truth"
                                         : a.calibrate            ? "self"
                                         : !a.calibration.empty() ? a.calibration
                                                                  : "none"},
                  {"filter_rest_source", a.rest_from_truth ? "truth" : "detector"},
                  {"filter_model", a.original_derivation ? "original_derivation" : "corrected"},
                  {rec::meta_key::kSmootherCovariance, cfg.smoother.covariance}});

  // Jumps: the detector over the (corrected) samples, the rows around each kept during the run.
  auto recorded_g = reader.get_meta_double(rec::meta_key::kGravity);
  JumpCollector jumps(imu.value(), cfg,
                      recorded_g.ok() ? recorded_g.value() : cfg.filter.gravity_mps2);

  std::size_t done = 0;
  WriteChunk chunk;
  auto hand_over = [&](bool force) {
    if (chunk.empty() || (!force && chunk.estimates.size() < WriteQueue::kChunkRows)) return;
    queue.push(std::move(chunk));
    chunk = WriteChunk{};
    chunk.estimates.reserve(WriteQueue::kChunkRows);
  };
  chunk.estimates.reserve(WriteQueue::kChunkRows);
  // No movement is longer than the recording: a history of its length smooths the same
  // segments as a longer one and does not zero 1.4 kB x capacity up front (30 000 samples:
  // 42 MB, most of a short recording's filter time, issue 18).
  AppConfig run_cfg = cfg;
  run_cfg.smoother.capacity_samples = static_cast<int>(
      std::min<std::size_t>(static_cast<std::size_t>(std::max(cfg.smoother.capacity_samples, 1)),
                            std::max<std::size_t>(imu.value().size(), 1)));
  Pipeline pipeline(run_cfg);
  pipeline.set_rest_override(std::move(rest_labels));
  FilterReport report;
  report.out = a.out;
  try {  // the smoother's history ring is allocated here: name the key when it does not fit
    report.summary = pipeline.run(
        imu.value(),
        [&](const rec::EstimateRow& row) {
          chunk.estimates.push_back(row);
          jumps.add_estimate(row);
          hand_over(false);
          if (a.progress && (++done % 50000) == 0) a.progress(done, imu.value().size());
        },
        [&](const PipelineEvent& e) { chunk.events.push_back(e); },
        [&](const SmoothedSegment& seg) {
          jumps.add_segment(seg);
          chunk.segments.push_back(seg);
          hand_over(true);  // the segment's estimates are in this chunk or an earlier one
        });
  } catch (const std::bad_alloc&) {
    queue.stop();
    queue.finish();
    writer.join();
    (void)w.close();
    const double mb = static_cast<double>(cfg.smoother.capacity_samples) *
                      static_cast<double>(sizeof(HistoryEntry)) / 1e6;
    return Status::failure(
        ErrorCode::kUsage,
        "out of memory for the smoother's history: smoother.capacity_samples = " +
            std::to_string(cfg.smoother.capacity_samples) + " needs " +
            std::to_string(static_cast<long long>(mb)) +
            " MB; lower it (--set smoother.capacity_samples=30000) or turn the smoother off "
            "(--no-smoother)");
  }
  hand_over(true);
  queue.finish();
  writer.join();
  // after the smoother has run: each jump from its smoothed rows where there are
  report.jumps = jumps.measure();
  for (const rec::JumpRow& j : report.jumps)
    if (write_status.ok()) write_status = w.add_jump(j);
  if (write_status.ok())
    write_status = w.set_meta("jumps_detected", static_cast<std::int64_t>(report.jumps.size()));
  if (!write_status.ok()) {
    w.abandon();  // removes the temporary; an existing a.out keeps what it had
    return write_status;
  }
  if (a.warning && report.summary.samples > 0 && report.summary.rest_samples == 0 &&
      !cfg.body_rest.enabled) {
    a.warning("no rest found in " + std::to_string(report.summary.samples) +
              " samples, so velocity and position drift freely: for a sensor worn on the body, "
              "whose rest is standing, use --config configs/body-worn.toml (docs/jumps.md)");
  }
  if (auto s = w.close(); !s.ok()) return s;
  return report;
}

Result<std::vector<std::string>> batch_filter_inputs(const std::vector<std::string>& paths) {
  namespace fs = std::filesystem;
  std::vector<std::string> files;
  for (const std::string& p : paths) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      std::vector<std::string> found;
      for (const auto& e : fs::directory_iterator(p, ec)) {
        std::error_code ec2;
        if (e.path().extension() == ".db" && e.is_regular_file(ec2)) found.push_back(e.path());
      }
      if (ec)
        return Status::failure(ErrorCode::kBadInput,
                               p + ": cannot list the directory: " + ec.message());
      if (found.empty())
        return Status::failure(ErrorCode::kBadInput,
                               p + " is a directory without recordings (*.db): give recordings "
                                   "or a directory that holds them");
      std::sort(found.begin(), found.end());
      files.insert(files.end(), found.begin(), found.end());
    } else {
      files.push_back(p);  // a missing file fails as that input (named, exit 3)
    }
  }
  return files;
}

Result<std::vector<FilterBatchItem>> filter_recordings(const FilterRequest& request,
                                                       const std::vector<std::string>& inputs,
                                                       const std::string& out_dir, unsigned jobs) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out_dir, ec);
  if (ec || !fs::is_directory(out_dir, ec))
    return Status::failure(ErrorCode::kWriteFailed,
                           "-o " + out_dir + ": cannot make the output directory" +
                               (ec ? ": " + ec.message() : std::string(": a file has that name")) +
                               " (several inputs write DIR/<input name>: give a directory)");
  std::vector<FilterBatchItem> items(inputs.size());
  std::map<std::string, std::string> by_name;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const std::string name = fs::path(inputs[i]).filename().string();
    if (auto [it, fresh] = by_name.emplace(name, inputs[i]); !fresh)
      return Status::failure(ErrorCode::kUsage, inputs[i] + " and " + it->second +
                                                    " would both write " + out_dir + "/" + name +
                                                    ": filter them into different directories");
    items[i].in = inputs[i];
    items[i].out = (fs::path(out_dir) / name).string();
  }
  // Each recording allocates its smoother history (1.4 kB per sample, up to 42 MB): kept in the
  // heap when freed, the next recording of the thread reuses the pages instead of faulting in
  // fresh ones (a fifth of a PyShoe batch's time was page faults).
  mallopt(M_MMAP_THRESHOLD, 64 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < items.size(); i = next++) {
      FilterBatchItem& item = items[i];
      FilterRequest r = request;
      r.in = item.in;
      r.out = item.out;
      r.note = nullptr;  // one summary per input, printed by the caller
      r.progress = nullptr;
      r.warning = [&item](const std::string& line) { item.warnings.push_back(line); };
      try {
        item.result = filter_recording(r);
      } catch (const std::exception& e) {  // e.g. bad_alloc outside the history: this input only
        item.result = Status::failure(std::string("out of resources: ") + e.what());
      }
    }
  };
  const unsigned n = std::max(1u, std::min<unsigned>(jobs, static_cast<unsigned>(items.size())));
  std::vector<std::thread> threads;
  for (unsigned t = 1; t < n; ++t) threads.emplace_back(worker);
  worker();
  for (std::thread& t : threads) t.join();
  return items;
}

}  // namespace jt::app
