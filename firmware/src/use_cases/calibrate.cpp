// jumptrack calibrate (a recording, or --live) as library functions (use_cases.hpp).
#include <sys/stat.h>

#include <cstdio>
#include <string>
#include <vector>

#include "jumptrack/app/board_files.hpp"
#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/app/live_calibration.hpp"
#include "jumptrack/app/sample_source.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/host_sim/pose_sequence.hpp"
#include "jumptrack/recording/atomic_file.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::app {
namespace {

/// The files calibrate reads: the output must never be one of them.
std::vector<std::string> inputs_of(const CalibrateRequest& a) {
  std::vector<std::string> inputs = {a.in, a.config};
  if (a.source.rfind("replay:", 0) == 0) inputs.push_back(a.source.substr(7));
  return inputs;
}

/// Refused before the fit (which can take long): an input as output, an existing output.
Status check_output(const CalibrateRequest& a) {
  if (auto s = rec::check_output_not_input(a.out, inputs_of(a)); !s.ok()) return s;
  struct stat st {};
  if (!a.overwrite && ::lstat(a.out.c_str(), &st) == 0)
    return Status::failure(ErrorCode::kOutputRefused, rec::already_exists_message(a.out));
  return Status::success();
}

calib::CalibrationOptions fit_options(const CalibrateRequest& a) {
  calib::CalibrationOptions o;
  o.gravity_mps2 = a.gravity_mps2;
  o.min_static_s = a.min_static_s;
  o.observable_only = a.observable_only;
  o.fit_misalignment = a.misalignment;
  return o;
}

Result<CalibrateReport> finish(const CalibrateRequest& a, const calib::CalibrationResult& res,
                               const std::string& sensor_id, const std::string& source) {
  CalibrateReport report{make_record(res, sensor_id, source), res};
  if (auto s = save_calibration(a.out, report.record, a.overwrite, inputs_of(a)); !s.ok()) return s;
  return report;
}

LiveCalibrationOptions live_options(const CalibrateRequest& a) {
  LiveCalibrationOptions lo;
  lo.fit = fit_options(a);
  return lo;
}

void show(const CalibrateRequest& a, const LiveEvent& e) {
  if (a.live_event) a.live_event(e);
}

// Live with the simulated person, who turns to whatever face is asked for.
Result<CalibrateReport> live_simulated(const CalibrateRequest& a) {
  sim::PoseSequenceOptions po;
  po.seed = a.seed;
  po.gravity_mps2 = a.gravity_mps2;
  auto source = sim::PoseSequenceSource::create(po);
  if (!source.ok()) return Status(source);
  LiveCalibration live(live_options(a));
  show(a, live.start());
  source.value()->turn_to_face(live.requested().axis, live.requested().sign);
  const long max_samples =
      static_cast<long>(a.timeout_s * 1000.0);  // the simulated person runs at 1 kHz
  for (long k = 0;
       k < max_samples && live.phase() != LivePhase::kDone && live.phase() != LivePhase::kFailed;
       ++k) {
    const LiveEvent e = live.update(source.value()->next());
    show(a, e);
    if (e.kind == LiveEvent::kPrompt) source.value()->turn_to_face(e.face.axis, e.face.sign);
  }
  if (live.phase() == LivePhase::kFailed) return Status::failure(live.result().message());
  if (live.phase() != LivePhase::kDone)
    return Status::failure("live calibration did not finish in " +
                           std::to_string(static_cast<int>(a.timeout_s)) + " s");
  return finish(a, live.result().value(), "simulated " + po.sensor, "live");
}

// Live from a sensor source: the board's chip, or a recording replayed through the same loop.
Result<CalibrateReport> live_source(const CalibrateRequest& a, hal::ImuSource& source,
                                    const std::string& sensor) {
  if (const hal::Status st = source.start(); !st.ok()) {
    char why[160];
    return Status::failure(std::string(source.name()) + ": " +
                           hal::format_status(st, why, sizeof why) +
                           " (docs/board-setup.md has the wiring and permissions)");
  }
  LiveCalibration live(live_options(a));
  show(a, live.start());
  constexpr std::uint16_t kBatch = 64;
  jt::ImuSample batch[kBatch];
  bool have_first = false, ended = false;
  std::int64_t first_ns = 0, last_ns = 0;
  constexpr std::int32_t kWaitMs = 500;
  int empty_reads =
      0;  // a sensor that sends nothing (INT not wired, wrong line) must not hang here
  while (live.phase() != LivePhase::kDone && live.phase() != LivePhase::kFailed && !ended) {
    hal::SourceRead r;
    if (const hal::Status st = source.read(batch, kBatch, kWaitMs, r); !st.ok()) {
      char why[160];
      return Status::failure(std::string(source.name()) + ": " +
                             hal::format_status(st, why, sizeof why) +
                             "; live calibration stopped after " +
                             std::to_string(live.faces_done().size()) + " of 6 faces");
    }
    empty_reads = r.samples == 0 && !r.end_of_data ? empty_reads + 1 : 0;
    if (empty_reads * kWaitMs >= 10000)
      return Status::failure(std::string(source.name()) +
                             ": no samples for 10 s: check the data-ready (INT) wiring and "
                             "[device] keys (docs/board-setup.md); nothing was written");
    for (std::uint16_t i = 0;
         i < r.samples && live.phase() != LivePhase::kDone && live.phase() != LivePhase::kFailed;
         ++i) {
      if (!have_first) {
        have_first = true;
        first_ns = batch[i].time_ns;
      }
      last_ns = batch[i].time_ns;
      show(a, live.update(batch[i]));
    }
    hal::SourceEvent se;
    while (source.poll_event(se)) {
      if (se.kind == hal::SourceEventKind::kEndOfData) continue;
      if (a.source_event)
        a.source_event(std::string(source.name()) + ": " + hal::source_event_name(se.kind) + " (" +
                       std::to_string(static_cast<unsigned>(se.lost_samples)) + " samples lost)");
    }
    ended = r.end_of_data ||
            (have_first && static_cast<double>(last_ns - first_ns) * 1e-9 > a.timeout_s);
  }
  if (live.phase() == LivePhase::kFailed) return Status::failure(live.result().message());
  if (live.phase() != LivePhase::kDone) {
    const std::string why =
        (have_first && static_cast<double>(last_ns - first_ns) * 1e-9 > a.timeout_s)
            ? "did not finish in " + std::to_string(static_cast<int>(a.timeout_s)) +
                  " s (--timeout-s)"
            : "ran out of samples";
    return Status::failure("live calibration " + why + " with " +
                           std::to_string(live.faces_done().size()) +
                           " of 6 faces done: hold the sensor still on each face asked for");
  }
  return finish(a, live.result().value(), sensor, "live");
}

}  // namespace

Result<CalibrateReport> calibrate_recording(const CalibrateRequest& a) {
  if (auto s = check_output(a); !s.ok()) return s;
  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok()) return input_failure(s);
  if (auto s = reader.check_imu_not_empty(); !s.ok()) return input_failure(s);
  auto imu = reader.read_imu();
  if (!imu.ok()) return input_failure(imu);
  auto r = calib::calibrate(imu.value(), fit_options(a));
  if (!r.ok()) return with_context(r, a.in + ": ");
  auto sensor = reader.get_meta("sensor_model");
  return finish(a, r.value(), sensor.ok() ? sensor.value() : "unknown", a.in);
}

Result<CalibrateReport> calibrate_live(const CalibrateRequest& a) {
  if (auto s = check_output(a); !s.ok()) return s;
  if (!a.config.empty() && !a.source.empty())
    return Status::failure("calibrate --live: give --config or --source, not both");
  if (!a.source.empty()) {
    if (a.source.rfind("replay:", 0) != 0)
      return Status::failure("--source " + a.source + ": expects replay:REC.db");
    auto replay = open_replay_source(a.source.substr(7), 1000.0, false);  // as fast as it reads
    if (!replay.ok()) return input_failure(with_context(replay, "--source " + a.source + ": "));
    return live_source(a, *replay.value().source, replay.value().sensor_model);
  }
  if (a.config.empty()) return live_simulated(a);
  auto cfg = load_config(a.config);
  if (!cfg.ok()) return Status(cfg);  // keeps the category (usage)
  if (!cfg.value().has_device)
    return Status::failure(
        a.config +
        ": no [device] table: calibrate --live reads the board's sensor "
        "(configs/device-icm42688.toml); without --config a simulated person is used");
  auto opened = open_device_source(cfg.value().device);
  if (!opened.ok()) return with_context(opened, a.config + ": [device]: ");
  return live_source(a, *opened.value(), opened.value()->name());
}

}  // namespace jt::app
