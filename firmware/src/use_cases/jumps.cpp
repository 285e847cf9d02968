// Jumps of a recording (use_cases.hpp): the detector pre-pass and row collection of `filter`,
// and `jumptrack jumps`.
#include <algorithm>
#include <string>
#include <vector>

#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::app {

std::vector<JumpDetection> detect_jumps(const std::vector<jt::ImuSample>& imu,
                                        const JumpsConfig& config) {
  JumpDetector detector(jump_detector_params(config));
  std::vector<JumpDetection> out;
  JumpDetection d;
  for (const jt::ImuSample& s : imu)
    if (detector.update(s, d)) out.push_back(d);
  if (detector.finish(d)) out.push_back(d);
  return out;
}

JumpCollector::JumpCollector(const std::vector<jt::ImuSample>& imu, const AppConfig& config,
                             double gravity_mps2)
    : detections_(detect_jumps(imu, config.jumps)) {
  options_.gravity_mps2 = gravity_mps2;
  options_.fall_velocity_mps = config.jumps.fall_velocity_mps;
  options_.squat_hold_s = config.jumps.squat_hold_s;
  options_.right_sum = right_sum_offset(config);
  for (const JumpDetection& d : detections_) {
    Window w;
    w.from_ns = d.takeoff_ns - static_cast<std::int64_t>(kJumpRowsBefore_s * 1e9);
    w.to_ns = d.landing_ns + static_cast<std::int64_t>(kJumpRowsAfter_s * 1e9);
    windows_.push_back(std::move(w));
  }
}

void JumpCollector::add_estimate(const rec::EstimateRow& row) {
  while (first_open_ < windows_.size() && windows_[first_open_].to_ns < row.time_ns) ++first_open_;
  for (std::size_t k = first_open_; k < windows_.size() && windows_[k].from_ns <= row.time_ns; ++k)
    if (row.time_ns <= windows_[k].to_ns) windows_[k].filtered.push_back(row);
}

void JumpCollector::add_segment(const SmoothedSegment& seg) {
  if (!seg.smoothed || seg.rows.empty()) return;
  for (std::size_t k = 0; k < windows_.size(); ++k) {
    Window& w = windows_[k];
    if (seg.rows.front().time_ns > w.to_ns || seg.rows.back().time_ns < w.from_ns) continue;
    const JumpDetection& d = detections_[k];
    // the whole flight and its take-off and landing in this segment
    if (seg.rows.front().time_ns <= d.takeoff_ns && seg.rows.back().time_ns >= d.landing_ns)
      w.flight_smoothed = true;
    for (const rec::EstimateRow& r : seg.rows)
      if (r.time_ns >= w.from_ns && r.time_ns <= w.to_ns) w.smoothed[r.time_ns] = r;
  }
}

std::vector<rec::JumpRow> JumpCollector::measure() const {
  std::vector<rec::JumpRow> out;
  std::vector<rec::EstimateRow> rows;
  for (std::size_t k = 0; k < detections_.size(); ++k) {
    const Window& w = windows_[k];
    // With the flight smoothed, every row of the window that a smoothed segment holds is the
    // smoothed one, the others filtered: a held squat before a squat jump is a rest, so the
    // flight's segment starts there, and the standing before the squat is in the previous one.
    rows.clear();
    for (const rec::EstimateRow& f : w.filtered) {
      const auto it = w.flight_smoothed ? w.smoothed.find(f.time_ns) : w.smoothed.end();
      rows.push_back(it != w.smoothed.end() ? it->second : f);
    }
    out.push_back(measure_jump(detections_[k], rows, w.flight_smoothed,
                               out.empty() ? nullptr : &out.back(), options_));
  }
  return out;
}

Result<JumpsReport> jumps_of_recording(const std::string& in) {
  rec::RecordingReader reader;
  if (auto s = reader.open(in); !s.ok()) return input_failure(s);
  if (!reader.has_table(rec::Table::kJump)) {
    return Status::failure(in + " has format_version " + std::to_string(reader.format_version()) +
                           ", which has no jump table: run `jumptrack filter " + in +
                           " -o OUT.db` on it to detect and measure its jumps");
  }
  JumpsReport report;
  auto jumps = reader.read_jumps(rec::Table::kJump);
  if (!jumps.ok()) return input_failure(jumps);
  report.jumps = std::move(jumps.value());
  if (report.jumps.empty() && !reader.get_meta("jumps_detected").ok()) {
    return Status::failure(in +
                           " has no jump rows and was not filtered by a version that detects "
                           "jumps: run `jumptrack filter " +
                           in + " -o OUT.db` first, then `jumptrack jumps OUT.db`");
  }
  auto truth = reader.read_jumps(rec::Table::kTruthJump);
  if (!truth.ok()) return input_failure(truth);
  report.truth = std::move(truth.value());
  auto t0 = first_imu_time_ns(reader);
  if (!t0.ok()) return Status(t0);
  report.t0_ns = t0.value();
  if (auto rate = reader.get_meta_double(rec::meta_key::kNominalRateHz); rate.ok())
    report.nominal_rate_hz = rate.value();
  if (auto cov = reader.get_meta(rec::meta_key::kSmootherCovariance); cov.ok())
    report.sigmas_filtered = cov.value() == "filtered";
  return report;
}

}  // namespace jt::app
