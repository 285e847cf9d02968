#include "jumptrack/app/sample_source.hpp"

#include <time.h>

#include <algorithm>
#include <utility>

#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::app {

std::int64_t monotonic_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

SampleSource::SampleSource(std::vector<jt::ImuSample> samples, double rate_hz, bool paced,
                           std::string name)
    : samples_(std::move(samples)), rate_hz_(rate_hz), paced_(paced), name_(std::move(name)) {}

hal::Status SampleSource::start() {
  start_ns_ = monotonic_ns();
  first_ns_ = samples_.empty() ? 0 : samples_.front().time_ns;
  return Status::success();
}

hal::Status SampleSource::read(jt::ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                               hal::SourceRead& result) {
  result = {};
  if (next_ >= samples_.size()) {
    result.end_of_data = true;
    if (!end_reported_) end_pending_ = true;
    return Status::success();
  }
  if (paced_) {
    // Like a FIFO watermark: wait until the next sample is due (at most timeout_ms).
    const std::int64_t due_ns = start_ns_ + (samples_[next_].time_ns - first_ns_);
    const std::int64_t wake_ns =
        std::min(due_ns, monotonic_ns() + std::int64_t{timeout_ms} * 1'000'000);
    timespec ts{static_cast<time_t>(wake_ns / 1'000'000'000),
                static_cast<long>(wake_ns % 1'000'000'000)};
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0) {
    }
  }
  const std::int64_t now_ns = monotonic_ns();
  std::uint16_t n = 0;
  while (n < capacity && next_ < samples_.size() &&
         (!paced_ || start_ns_ + (samples_[next_].time_ns - first_ns_) <= now_ns)) {
    out[n] = samples_[next_++];
    if (out[n].flags & jt::kFlagGapBefore) ++lost_;
    ++n;
  }
  result.samples = n;
  return Status::success();
}

bool SampleSource::poll_event(hal::SourceEvent& event) {
  if (!end_pending_) return false;
  end_pending_ = false;
  end_reported_ = true;
  event = {};
  event.kind = hal::SourceEventKind::kEndOfData;
  event.time_ns = samples_.empty() ? 0 : samples_.back().time_ns;
  return true;
}

sim::SimOptions sim_options_for_run(const AppConfig& config, const std::string& motion,
                                    double duration_s) {
  sim::SimOptions o;
  o.motion = motion;
  o.seed = config.sim.seed;
  o.rate_hz = config.sim.rate_hz;
  o.duration_s = duration_s > 0 ? duration_s : config.sim.duration_s;
  o.sensor = config.sim.sensor;
  o.gravity_mps2 = config.filter.gravity_mps2;
  o.jump.count = config.sim.jumps;
  o.jump.height_m = config.sim.jump_height_m;
  o.timestamp_jitter_s = config.sim.timestamp_jitter_s;
  o.drop_probability = config.sim.drop_probability;
  o.imu.accel_range_g = config.sim.accel_range_g;
  o.interval_mean = config.sim.interval_mean;
  const SimJumpConfig& j = config.sim.jump;  // [sim.jump] (docs/simulator.md)
  o.jump.type = j.type;
  o.jump.mount = j.mount;
  o.jump.squat_hold_s = j.squat_hold_s;
  o.jump.hop_contact_s = j.hop_contact_s;
  o.jump.hop_depth_m = j.hop_depth_m;
  o.jump.box_height_m = j.box_height_m;
  o.jump.drop_contact_s = j.drop_contact_s;
  o.jump.sway = j.sway;
  o.jump.sway_m = j.sway_m;
  o.jump.sway_vertical_m = j.sway_vertical_m;
  o.jump.sway_angle_deg = j.sway_angle_deg;
  o.jump.sway_fade_s = j.sway_fade_s;
  o.jump.wobble = j.wobble;
  o.jump.wobble_hz = j.wobble_hz;
  o.jump.wobble_mps2 = j.wobble_mps2;
  o.jump.wobble_decay_s = j.wobble_decay_s;
  o.jump.landing_peak_g = j.landing_peak_g;
  o.jump.initial_rest_s = j.initial_rest_s;
  o.jump.rest_s = j.rest_s;
  o.jump.squat_depth_m = j.squat_depth_m;
  return o;
}

Result<std::vector<jt::ImuSample>> simulate_for_run(const AppConfig& config,
                                                    const std::string& motion, double duration_s) {
  auto r = sim::simulate(sim_options_for_run(config, motion, duration_s));
  if (!r.ok()) return Status::failure("--source sim:" + motion + ": " + r.message());
  return std::move(r.value().imu);
}

Result<ReplaySource> open_replay_source(const std::string& path, double default_rate_hz,
                                        bool paced) {
  rec::RecordingReader reader;
  if (auto s = reader.open(path); !s.ok()) return Status::failure(s.message());
  auto imu = reader.read_imu();
  if (!imu.ok()) return Status::failure(imu.message());
  auto rate = reader.get_meta_double(rec::meta_key::kNominalRateHz);
  auto model = reader.get_meta(rec::meta_key::kSensorModel);
  ReplaySource r;
  r.source = std::make_unique<SampleSource>(
      std::move(imu.value()), rate.ok() && rate.value() > 0 ? rate.value() : default_rate_hz, paced,
      "replay of " + path);
  r.sensor_model = model.ok() ? model.value() : "replay";
  return r;
}

}  // namespace jt::app
