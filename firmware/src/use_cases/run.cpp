// jumptrack run as a library function (use_cases.hpp): the source (board, simulated or replay),
// the calibration, the recording's name and meta around the run loop (docs/run.md).
#include <sys/stat.h>

#include <cstdio>
#include <functional>
#include <memory>
#include <string>

#include "jumptrack/app/board_files.hpp"
#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/app/run_loop.hpp"
#include "jumptrack/app/sample_source.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/host_sim/emulated_chip_source.hpp"
#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/recording/writer.hpp"

namespace jt::app {
namespace {

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

/// Part `part` of a fixed output name: RUN.db, RUN-part1.db, RUN-part2.db, ...
std::string part_of(const std::string& path, int part) {
  if (part == 0) return path;
  const std::string stem = path.size() > 3 && path.compare(path.size() - 3, 3, ".db") == 0
                               ? path.substr(0, path.size() - 3)
                               : path;
  return stem + "-part" + std::to_string(part) + ".db";
}

/// A simulated run's ground truth (the samples it holds) and true sensor errors, appended
/// after the run so that `jumptrack eval` can compare; the live loop never waits for it.
rec::Status append_truth(const std::string& path, const sim::SimResult& sim) {
  std::int64_t first_ns = 0, last_ns = -1;
  {
    rec::RecordingReader reader;
    if (auto s = reader.open(path); !s.ok()) return s;
    auto range = reader.time_range(rec::Table::kImu);  // from the index: no rows read
    if (!range.ok()) return range;
    if (range.value().second < range.value().first) return rec::Status{};
    first_ns = range.value().first;
    last_ns = range.value().second;
  }
  rec::RecordingWriter w;
  rec::WriterOptions o;
  o.mode = rec::OpenMode::kAppend;
  // The truth can be simulated again: one transaction, no sync per commit (close() syncs).
  o.synchronous = rec::Synchronous::kOff;
  o.batch_rows = 0;
  if (auto s = w.open(path, o); !s.ok()) return s;
  if (auto s = w.set_true_sensor_errors(sim.errors); !s.ok()) return s;
  for (const auto& t : sim.truth) {
    if (t.time_ns < first_ns || t.time_ns > last_ns) continue;
    if (auto s = w.add_truth(t); !s.ok()) return s;
  }
  return w.close();
}

}  // namespace

Result<RunReport> run_device(const RunRequest& a) {
  AppConfig c = a.config;
  if (a.source.empty() && !c.has_device)
    return Status::failure(ErrorCode::kUsage,
                           "nothing to read: give --config device.toml with a [device] table "
                           "(configs/device-icm42688.toml), "
                           "or --source sim:cube|sim:jump|sim:static, or --source replay:REC.db");
  const bool is_sim = a.source.rfind("sim:", 0) == 0, is_replay = a.source.rfind("replay:", 0) == 0;
  if (!a.source.empty() && !is_sim && !is_replay)
    return Status::failure(
        ErrorCode::kUsage,
        "--source " + a.source + ": expects sim:cube, sim:jump, sim:static or replay:REC.db");

  // The source, before any file is created: a bad configuration loses nothing.
  std::unique_ptr<hal::ImuSource> source;
  const sim::EmulatedChipSource* emulated = nullptr;  // --source sim:*, for its truth
  std::string sensor_model, motion;
  if (is_sim) {
    // The simulated motion through the register-level emulator of the [sim] sensor's chip and
    // the real driver: the code path of the board, without the board.
    motion = a.source.substr(4);
    if (motion != "cube" && motion != "jump" && motion != "static")
      return Status::failure(ErrorCode::kUsage,
                             "--source " + a.source + ": expects sim:cube, sim:jump or sim:static");
    sim::EmulatedChipOptions eo;
    eo.sim = sim_options_for_run(c, motion, a.duration_s);
    if (c.sim.sensor == "icm42688") {
      eo.device.chip = hal::ChipKind::kIcm42688;
    } else if (c.sim.sensor == "mpu6050") {
      eo.device.chip = hal::ChipKind::kMpu6050;
    } else {
      return Status::failure(
          "--source " + a.source + ": sim.sensor = '" + c.sim.sensor +
          "' has no emulated chip: use sim.sensor = \"icm42688\" or \"mpu6050\"");
    }
    eo.device.odr_hz = static_cast<std::uint32_t>(c.sim.rate_hz);
    eo.real_time = !a.as_fast_as_possible;
    auto created = sim::EmulatedChipSource::create(eo);
    if (!created.ok()) return Status::failure("--source " + a.source + ": " + created.message());
    emulated = created.value().get();
    source = std::move(created.value());
    sensor_model = c.sim.sensor;
    if (a.as_fast_as_possible)
      c.run.realtime = false;  // SCHED_FIFO on a busy loop would starve the host
  } else if (is_replay) {
    // A recording's imu table through the same loop, paced by its own time stamps.
    auto replay = open_replay_source(a.source.substr(7), c.sim.rate_hz, !a.as_fast_as_possible);
    if (!replay.ok())
      return Status::failure(ErrorCode::kBadInput,
                             "--source " + a.source + ": " + replay.message());
    sensor_model = replay.value().sensor_model;
    source = std::move(replay.value().source);
    if (a.as_fast_as_possible) c.run.realtime = false;
  } else {
    auto opened = open_device_source(c.device);
    if (!opened.ok()) {  // keeps the HAL's cause (exit 6)
      Status failed = opened;
      failed.text = c.source_path + ": [device]: " + opened.message();
      return failed;
    }
    source = std::move(opened.value());
    sensor_model = source->name();
  }

  // The sensor's calibration (run.calibration): states' x0 / P0, and the samples corrected for
  // what has no state, as `jumptrack filter --calibration` does.
  std::unique_ptr<CalibratedSource> calibrated;
  if (!c.run.calibration.empty()) {
    std::string path = c.run.calibration;
    const std::size_t slash = c.source_path.rfind('/');
    if (path.front() != '/' && slash != std::string::npos)
      path = c.source_path.substr(0, slash + 1) + path;
    auto cal = load_calibration(path);
    if (!cal.ok())
      return Status::failure(ErrorCode::kBadInput,
                             c.source_path + ": key 'run.calibration': " + cal.message());
    apply_calibration(cal.value(), c.filter, c.init);
    if (needs_sample_correction(cal.value().errors)) {
      calibrated = std::make_unique<CalibratedSource>(*source, cal.value().errors);
    }
    if (a.note) {
      char line[1024];
      std::snprintf(line, sizeof line, "calibration %s applied (%d poses, %s)", path.c_str(),
                    cal.value().poses, cal.value().date_utc.c_str());
      a.note(line);
    }
  }
  hal::ImuSource& input = calibrated ? static_cast<hal::ImuSource&>(*calibrated) : *source;

  // The recording's name: -o, log.path, or a boot-id name in log.dir (no real-time clock needed).
  std::function<std::string(int)> path_for_part;
  std::string first;
  if (!a.out.empty() || !c.log.path.empty()) {
    const std::string base = !a.out.empty() ? a.out : c.log.path;
    path_for_part = [base](int part) { return part_of(base, part); };
  } else if (!c.log.dir.empty()) {
    const std::string id = boot_id8();
    const std::string name = next_run_name(c.log.dir, id);
    const int counter = run_counter(name.substr(name.rfind('/') + 1));
    const std::string dir = c.log.dir;
    path_for_part = [dir, id, counter](int part) { return run_name(dir, id, counter + part); };
  } else {
    return Status::failure(
        ErrorCode::kUsage,
        "no output: give -o RUN.db, or set log.dir (names run-<bootid>-<counter>.db) or log.path "
        "in the "
        "configuration");
  }
  first = path_for_part(0);
  if (exists(first))
    return Status::failure(
        ErrorCode::kOutputRefused,
        first + " exists: recordings are never overwritten; choose another -o or remove it");
  if (auto s = check_free_space(first, c.log.min_free_mb); !s.ok())
    return Status::failure(ErrorCode::kWriteFailed, s.message());

  if (a.before_loop) a.before_loop();

  const bool sim = is_sim;
  RunOptions o;
  o.config = c;
  o.path_for_part = path_for_part;
  o.duration_s = a.duration_s;
  o.stream = a.stream;
  o.stream_rate_hz = c.run.stream_rate_hz;
  o.status_line = a.status_line;
  o.wait_for_queues = (is_sim || is_replay) && a.as_fast_as_possible;
  o.stop = a.stop;
  const std::string toml = to_toml(c), id = boot_id8();
  const double rate_hz = source->nominal_rate_hz();
  o.write_meta = [&](rec::RecordingWriter& w) {
    for (const rec::Status& s :
         {w.set_meta(rec::meta_key::kSource, sim         ? "sim"
                                             : is_replay ? "replay"
                                                         : "board"),
          w.set_meta(rec::meta_key::kSensorModel, sensor_model),
          w.set_meta(rec::meta_key::kNominalRateHz, rate_hz),
          w.set_meta(rec::meta_key::kConfigToml, toml),
          w.set_meta(rec::meta_key::kSoftwareVersion, software_version()),
          w.set_meta(rec::meta_key::kSmootherCovariance, o.config.smoother.covariance),
          w.set_meta("run_boot_id", id), w.set_meta("sim_motion", sim ? motion : std::string())})
      if (!s.ok()) return s;
    return rec::Status{};
  };
  const RunResult r = run_loop(input, o);
  if (r.exit_code != 0) return Status::failure(r.error_code, r.error);
  if (emulated) {
    for (int part = 0; part < r.files; ++part) {
      if (auto s = append_truth(path_for_part(part), emulated->simulation()); !s.ok())
        return Status::failure(s.message());
    }
  }
  return RunReport{first, r};
}

}  // namespace jt::app
