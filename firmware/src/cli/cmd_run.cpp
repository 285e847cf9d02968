// jumptrack run: the board program (docs/run.md, docs/logging.md).
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/app/board_files.hpp"
#include "jumptrack/app/run_loop.hpp"
#include "jumptrack/app/sim_source.hpp"

namespace jt::cli {
namespace {

struct RunArgs {
  std::string config, out, source;
  bool as_fast_as_possible = false;
  double duration_s = 0.0;
  bool stream = false;
  std::optional<double> stream_rate_hz;
  bool quiet = false;
};

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

extern "C" void on_stop_signal(int) { g_stop.store(true); }

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

/// Part `part` of a fixed output name: RUN.db, RUN-part1.db, RUN-part2.db, ...
std::string part_of(const std::string& path, int part) {
  if (part == 0) return path;
  const std::string stem = path.size() > 3 && path.compare(path.size() - 3, 3, ".db") == 0
                               ? path.substr(0, path.size() - 3) : path;
  return stem + "-part" + std::to_string(part) + ".db";
}

int run_run(const RunArgs& a) {
  auto cfg = config_or_report(a.config);
  if (!cfg) return 1;
  app::AppConfig& c = *cfg;
  if (a.stream_rate_hz) c.run.stream_rate_hz = *a.stream_rate_hz;
  if (a.source.empty() && !c.has_device)
    return fail("nothing to read: give --config device.toml with a [device] table (configs/device-icm42688.toml), "
                "or --source sim:cube|sim:jump|sim:static");
  if (!a.source.empty() && a.source.rfind("sim:", 0) != 0)
    return fail("--source " + a.source + ": expects sim:cube, sim:jump or sim:static");

  // The source, before any file is created: a bad configuration loses nothing.
  std::unique_ptr<hal::ImuSource> source;
  std::string sensor_model, motion;
  if (!a.source.empty()) {
    motion = a.source.substr(4);
    if (motion != "cube" && motion != "jump" && motion != "static")
      return fail("--source " + a.source + ": expects sim:cube, sim:jump or sim:static");
    auto samples = app::simulate_for_run(c, motion, a.duration_s);
    if (!samples.ok()) return fail(samples.error());
    source = std::make_unique<app::SimSource>(std::move(samples.value()), c.sim.rate_hz, !a.as_fast_as_possible,
                                              "simulated " + c.sim.sensor + " (" + motion + ")");
    sensor_model = c.sim.sensor;
    if (a.as_fast_as_possible) c.run.realtime = false;  // SCHED_FIFO on a busy loop would starve the host
  } else {
    auto opened = app::open_device_source(c.device);
    if (!opened.ok()) return fail(c.source_path + ": [device]: " + opened.error());
    source = std::move(opened.value());
    sensor_model = source->name();
  }

  // The recording's name: -o, log.path, or a boot-id name in log.dir (no real-time clock needed).
  std::function<std::string(int)> path_for_part;
  std::string first;
  if (!a.out.empty() || !c.log.path.empty()) {
    const std::string base = !a.out.empty() ? a.out : c.log.path;
    path_for_part = [base](int part) { return part_of(base, part); };
  } else if (!c.log.dir.empty()) {
    const std::string id = app::boot_id8();
    const std::string name = app::next_run_name(c.log.dir, id);
    const int counter = app::run_counter(name.substr(name.rfind('/') + 1));
    const std::string dir = c.log.dir;
    path_for_part = [dir, id, counter](int part) { return app::run_name(dir, id, counter + part); };
  } else {
    return fail("no output: give -o RUN.db, or set log.dir (names run-<bootid>-<counter>.db) or log.path in the "
                "configuration");
  }
  first = path_for_part(0);
  if (exists(first)) return fail(first + " exists: recordings are never overwritten; choose another -o or remove it");
  if (auto s = app::check_free_space(first, c.log.min_free_mb); !s.ok()) return fail(s.error());

  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  signal(SIGXFSZ, SIG_IGN);  // a file-size limit: the write fails (SQLITE_FULL), the run stops cleanly

  const bool sim = !a.source.empty();
  app::RunOptions o;
  o.config = c;
  o.path_for_part = path_for_part;
  o.duration_s = a.duration_s;
  o.stream = a.stream;
  o.stream_rate_hz = c.run.stream_rate_hz;
  o.status_line = !a.quiet && isatty(STDERR_FILENO);
  o.wait_for_queues = sim && a.as_fast_as_possible;
  o.stop = &g_stop;
  const std::string toml = app::to_toml(c), id = app::boot_id8();
  const double rate_hz = source->nominal_rate_hz();
  o.write_meta = [&](rec::RecordingWriter& w) {
    for (const rec::Status& s :
         {w.set_meta(rec::meta_key::kSource, sim ? "sim" : "board"), w.set_meta(rec::meta_key::kSensorModel, sensor_model),
          w.set_meta(rec::meta_key::kNominalRateHz, rate_hz), w.set_meta(rec::meta_key::kConfigToml, toml),
          w.set_meta(rec::meta_key::kSoftwareVersion, JT_SOFTWARE_VERSION), w.set_meta("run_boot_id", id),
          w.set_meta("sim_motion", sim ? motion : std::string())})
      if (!s.ok) return s;
    return rec::Status{};
  };
  const app::RunResult r = app::run_loop(*source, o);
  if (r.exit_code != 0) return fail(r.error);
  std::FILE* out = a.stream ? stderr : stdout;  // stdout carries only the JSON lines
  if (!a.quiet)
    std::fprintf(out, "wrote %s%s: %llu samples, %llu estimates, %llu segments (%llu smoothed rows), %llu events, "
                 "%llu commits; lost in queues: %llu samples, %llu estimates, %llu events; source lost %llu; "
                 "history holes %llu; sample queue peak %zu\n",
                 first.c_str(), r.files > 1 ? (" (+" + std::to_string(r.files - 1) + " parts)").c_str() : "",
                 static_cast<unsigned long long>(r.samples), static_cast<unsigned long long>(r.estimates),
                 static_cast<unsigned long long>(r.segments), static_cast<unsigned long long>(r.smoothed_rows),
                 static_cast<unsigned long long>(r.events), static_cast<unsigned long long>(r.commits),
                 static_cast<unsigned long long>(r.lost_samples_queue),
                 static_cast<unsigned long long>(r.lost_estimates_queue),
                 static_cast<unsigned long long>(r.lost_events_queue),
                 static_cast<unsigned long long>(r.source_lost_samples),
                 static_cast<unsigned long long>(r.history_holes), r.sample_queue_high_water);
  return 0;
}

}  // namespace

Command add_run(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* sub = app.add_subcommand("run", "Record live: real-time EKF, background RTS smoothing, SQLite log");
  sub->add_option("--config", a->config, "TOML configuration with a [device] table (or [sim] for --source sim:*)")
      ->check(CLI::ExistingFile);
  sub->add_option("-o,--output", a->out, "recording file (default: log.path, or run-<bootid>-<counter>.db in log.dir)");
  sub->add_option("--source", a->source, "sim:cube | sim:jump | sim:static: the simulator instead of a chip");
  sub->add_flag("--as-fast-as-possible", a->as_fast_as_possible, "simulated source: not paced in real time");
  sub->add_option("--duration-s", a->duration_s, "stop after this much data (simulated: its length; default: "
                  "until the source ends or SIGINT)")->check(CLI::NonNegativeNumber);
  sub->add_flag("--stream", a->stream, "one JSON line per estimate on stdout, at --stream-rate-hz");
  sub->add_option("--stream-rate-hz", a->stream_rate_hz, "lines per second of --stream (default run.stream_rate_hz = 10)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("-q,--quiet", a->quiet, "no status line, no summary");
  return {sub, [a] { return run_run(*a); }};
}

}  // namespace jt::cli
