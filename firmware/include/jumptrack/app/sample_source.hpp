// An hal::ImuSource over samples held in memory: `jumptrack run --source replay:REC.db` (a
// recording's imu table) and the direct simulator (tests). Paced against CLOCK_MONOTONIC like a
// chip's FIFO (each read waits for the samples whose time has come) or as fast as possible.
// `--source sim:*` goes through host_sim's EmulatedChipSource instead (simulated motion ->
// register-level chip emulator -> the real driver); the run loop sees only hal::ImuSource.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "jumptrack/app/config.hpp"
#include "jumptrack/core/result.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/host_sim/simulator.hpp"

namespace jt::app {

class SampleSource : public hal::ImuSource {
 public:
  /// `paced`: deliver in real time (sample times relative to start()); else at once.
  SampleSource(std::vector<jt::ImuSample> samples, double rate_hz, bool paced, std::string name);

  hal::Status start() override;
  hal::Status read(jt::ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                   hal::SourceRead& result) override;
  bool poll_event(hal::SourceEvent& event) override;
  double nominal_rate_hz() const override { return rate_hz_; }
  const char* name() const override { return name_.c_str(); }
  std::uint64_t lost_samples() const override { return lost_; }

 private:
  std::vector<jt::ImuSample> samples_;
  double rate_hz_;
  bool paced_;
  std::string name_;
  std::size_t next_ = 0;
  std::int64_t start_ns_ = 0;  ///< CLOCK_MONOTONIC at start()
  std::int64_t first_ns_ = 0;  ///< time of the first sample
  std::uint64_t lost_ = 0;
  bool end_reported_ = false, end_pending_ = false;
};

/// A recording's imu table as a source (`--source replay:REC.db` of run and calibrate --live).
struct ReplaySource {
  std::unique_ptr<SampleSource> source;
  std::string sensor_model;  ///< the recording's meta.sensor_model, or "replay"
};
/// Reads `path`'s imu table; the rate is its meta.nominal_rate_hz, else `default_rate_hz`.
/// Errors name the file and what is wrong with it.
Result<ReplaySource> open_replay_source(const std::string& path, double default_rate_hz,
                                        bool paced);

/// The simulator options of `--source sim:<motion>`: the configuration's [sim] table;
/// duration_s > 0 extends the motion (the simulator holds still at the end).
sim::SimOptions sim_options_for_run(const AppConfig& config, const std::string& motion,
                                    double duration_s);

/// Simulates `motion` (cube, jump, static) with sim_options_for_run(). The error names the
/// motion and the fix.
Result<std::vector<jt::ImuSample>> simulate_for_run(const AppConfig& config,
                                                    const std::string& motion, double duration_s);

/// CLOCK_MONOTONIC in nanoseconds.
std::int64_t monotonic_ns();

}  // namespace jt::app
