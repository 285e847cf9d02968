// jumptrack run: the board program (docs/run.md, docs/logging.md).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <memory>
#include <string>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"

namespace jt::cli {
namespace {

struct RunArgs {
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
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

int run_run(const RunArgs& a) {
  auto cfg = config_or_report(a.config, a.overrides);
  if (!cfg) return kExitUsage;
  app::AppConfig& c = *cfg;
  if (a.stream_rate_hz) c.run.stream_rate_hz = *a.stream_rate_hz;
  app::RunRequest r;
  r.config = c;
  r.out = a.out;
  r.source = a.source;
  r.as_fast_as_possible = a.as_fast_as_possible;
  r.duration_s = a.duration_s;
  r.stream = a.stream;
  r.status_line = !a.quiet && isatty(STDERR_FILENO);
  r.stop = &g_stop;
  r.before_loop = [] {
    struct sigaction sa {};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    // Ctrl-C, systemctl stop and a dropped SSH session all stop the run cleanly: final commit,
    // final meta, exit 0 (docs/run.md#stopping).
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    sigaction(SIGHUP, &sa, nullptr);
    // A --stream reader that goes away (`| head`) must not kill the recorder: the write fails
    // with EPIPE instead and only the stream stops.
    signal(SIGPIPE, SIG_IGN);
    signal(SIGXFSZ,
           SIG_IGN);  // a file-size limit: the write fails (SQLITE_FULL), the run stops cleanly
  };
  if (!a.quiet)
    r.note = [](const std::string& line) { std::fprintf(stderr, "jumptrack: %s\n", line.c_str()); };
  const auto report = app::run_device(r);
  if (!report.ok()) return fail(report);
  const app::RunResult& run = report.value().result;
  const std::string& first = report.value().first;
  std::FILE* out = a.stream ? stderr : stdout;  // stdout carries only the JSON lines
  if (!a.quiet)
    std::fprintf(out,
                 "wrote %s%s: %llu samples, %llu estimates, %llu segments (%llu smoothed rows), "
                 "%llu events, "
                 "%llu commits; lost in queues: %llu samples, %llu estimates, %llu events; source "
                 "lost %llu; "
                 "history holes %llu; sample queue peak %zu; per-sample time median %.1f us, 99.9 "
                 "%% %.1f us, "
                 "max %.1f us\n",
                 first.c_str(),
                 run.files > 1 ? (" (+" + std::to_string(run.files - 1) + " parts)").c_str() : "",
                 static_cast<unsigned long long>(run.samples),
                 static_cast<unsigned long long>(run.estimates),
                 static_cast<unsigned long long>(run.segments),
                 static_cast<unsigned long long>(run.smoothed_rows),
                 static_cast<unsigned long long>(run.events),
                 static_cast<unsigned long long>(run.commits),
                 static_cast<unsigned long long>(run.lost_samples_queue),
                 static_cast<unsigned long long>(run.lost_estimates_queue),
                 static_cast<unsigned long long>(run.lost_events_queue),
                 static_cast<unsigned long long>(run.source_lost_samples),
                 static_cast<unsigned long long>(run.history_holes), run.sample_queue_high_water,
                 run.latency_median_us, run.latency_p999_us, run.latency_max_us);
  return 0;
}

}  // namespace

Command add_run(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* sub =
      app.add_subcommand("run", "Record live: real-time EKF, background RTS smoothing, SQLite log");
  sub->add_option("--config", a->config,
                  "TOML configuration with a [device] table (or [sim] for --source sim:*)")
      ->check(CLI::ExistingFile);
  add_set_option(sub, a->overrides);
  sub->add_option("-o,--output", a->out,
                  "recording file (default: log.path, or run-<bootid>-<counter>.db in log.dir)");
  sub->add_option("--source", a->source,
                  "sim:cube | sim:jump | sim:static: the simulator through the emulated chip and "
                  "the real driver; "
                  "replay:REC.db: a recording's imu table");
  sub->add_flag("--as-fast-as-possible", a->as_fast_as_possible,
                "simulated source: not paced in real time");
  sub->add_option("--duration-s", a->duration_s,
                  "stop after this much data (simulated: its length; default: "
                  "until the source ends or SIGINT)")
      ->check(CLI::NonNegativeNumber);
  sub->add_flag("--stream", a->stream, "one JSON line per estimate on stdout, at --stream-rate-hz");
  sub->add_option("--stream-rate-hz", a->stream_rate_hz,
                  "lines per second of --stream (default run.stream_rate_hz = 10)")
      ->check(CLI::PositiveNumber);
  sub->add_flag("-q,--quiet", a->quiet, "no status line, no summary");
  return {sub, [a] { return run_run(*a); }};
}

}  // namespace jt::cli
