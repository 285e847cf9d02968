// The real-time thread of `jumptrack run` does not allocate after start-up (issue 8), over a
// long host run: global operator new is replaced here and counts calls made on a thread whose
// thread_local flag is set; run_loop's on_rt_start hook sets it on the real-time thread, after
// start-up. A plain program, not CppUTest: CppUTest replaces operator new itself.
//   jt_run_alloc_test [SECONDS_OF_SAMPLES]
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <string>
#include <unistd.h>
#include <vector>

#include "jumptrack/app/run_loop.hpp"
#include "jumptrack/app/sample_source.hpp"
#include "jumptrack/recording/reader.hpp"

namespace {
thread_local bool t_counting = false;
std::atomic<std::uint64_t> g_counted{0};

void* counted_alloc(std::size_t n) {
  if (t_counting) g_counted.fetch_add(1, std::memory_order_relaxed);
  void* p = std::malloc(n ? n : 1);
  if (!p) throw std::bad_alloc();
  return p;
}
}  // namespace

void* operator new(std::size_t n) { return counted_alloc(n); }
void* operator new[](std::size_t n) { return counted_alloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (t_counting) g_counted.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 300.0;
  int failures = 0;
  auto expect = [&](bool ok, const std::string& what) {
    std::printf("%s: %s\n", ok ? "ok  " : "FAIL", what.c_str());
    failures += ok ? 0 : 1;
  };

  // The counter itself works: an allocation on a counting thread is seen.
  t_counting = true;
  auto* probe = new std::vector<int>(100);
  t_counting = false;
  delete probe;
  expect(g_counted.load() >= 1, "the replaced operator new counts allocations of a flagged thread");
  g_counted = 0;

  jt::app::AppConfig config;
  config.run.realtime = false;  // a host test: no SCHED_FIFO, no mlockall
  auto samples = jt::app::simulate_for_run(config, "jump", seconds);
  if (!samples.ok()) {
    std::fprintf(stderr, "%s\n", samples.message().c_str());
    return 1;
  }
  const std::size_t n = samples.value().size();
  jt::app::SampleSource source(std::move(samples.value()), config.sim.rate_hz, false, "sim jump");

  char dir[] = "/tmp/jt_run_alloc_XXXXXX";
  if (!mkdtemp(dir)) return 1;
  const std::string path = std::string(dir) + "/run.db";
  jt::app::RunOptions o;
  o.config = config;
  o.path_for_part = [&](int part) { return part == 0 ? path : path + std::to_string(part); };
  o.wait_for_queues = true;
  std::atomic<bool> started{false}, stopped{false};
  // Resident memory after each commit (logger thread): it must level off, not grow with the run.
  std::vector<long> rss_pages;
  rss_pages.reserve(1 << 16);
  o.on_logger_commit = [&] {
    long size = 0, resident = 0;
    if (std::FILE* f = std::fopen("/proc/self/statm", "r")) {
      if (std::fscanf(f, "%ld %ld", &size, &resident) == 2) rss_pages.push_back(resident);
      std::fclose(f);
    }
  };
  o.on_rt_start = [&] {
    t_counting = true;
    started = true;
  };
  o.on_rt_stop = [&] {
    t_counting = false;
    stopped = true;
  };
  const jt::app::RunResult r = jt::app::run_loop(source, o);

  expect(r.exit_code == 0, "run_loop exit 0 " + r.error);
  expect(started && stopped, "the real-time thread ran its loop");
  expect(g_counted.load() == 0,
         "real-time thread allocations after start-up: " + std::to_string(g_counted.load()) +
             " over " + std::to_string(n) + " samples");
  expect(r.samples == n,
         "samples filtered " + std::to_string(r.samples) + " of " + std::to_string(n));
  expect(r.lost_samples_queue == 0 && r.lost_estimates_queue == 0, "nothing lost in the queues");
  expect(r.segments >= 3, "segments closed and smoothed: " + std::to_string(r.segments));
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer keeps freed blocks in its quarantine (256 MB by default) before reusing
  // them, so resident memory grows with every free in any thread: no measure of a leak there.
  std::printf(
      "note: resident-memory check skipped under AddressSanitizer (its quarantine grows)\n");
  rss_pages.clear();
#endif
  if (rss_pages.size() >= 8) {
    // From a quarter of the run to its end: SQLite's page cache and the queues are warm by then.
    const double page_mb = static_cast<double>(sysconf(_SC_PAGESIZE)) / 1e6;
    const long quarter = rss_pages[rss_pages.size() / 4];
    long peak = 0;
    for (std::size_t i = rss_pages.size() / 4; i < rss_pages.size(); ++i)
      peak = std::max(peak, rss_pages[i]);
    const double growth_mb = static_cast<double>(peak - quarter) * page_mb;
    char rss[160];
    std::snprintf(rss, sizeof rss,
                  "resident memory levels off: %.1f MB at a quarter of the run, peak %.1f MB after "
                  "(growth %.1f MB, limit 16 MB; %zu commits)",
                  static_cast<double>(quarter) * page_mb, static_cast<double>(peak) * page_mb,
                  growth_mb, rss_pages.size());
    expect(growth_mb < 16.0, rss);
  }

  // The recording: every sample and estimate, the last estimate finite with a unit quaternion.
  jt::rec::RecordingReader reader;
  expect(reader.open(path).ok(), "the recording opens");
  auto imu = reader.read_imu();
  expect(imu.ok() && imu.value().size() == n, "imu rows = samples");
  auto est = reader.read_estimates();
  bool finite = est.ok() && est.value().size() == n;
  double worst_norm = 0.0;
  if (finite)
    for (const auto& row : est.value()) {
      double q2 = 0.0;
      for (int i = 0; i < jt::state::kSize; ++i) finite = finite && std::isfinite(row.state[i]);
      for (int i = 0; i < 4; ++i) q2 += row.state[i] * row.state[i];
      worst_norm = std::max(worst_norm, std::abs(std::sqrt(q2) - 1.0));
    }
  expect(finite,
         "every estimate finite (" + std::to_string(est.ok() ? est.value().size() : 0) + " rows)");
  char text[64];
  std::snprintf(text, sizeof text, "%.2g", worst_norm);
  expect(worst_norm <= 1e-6, std::string("| |q| - 1 | <= 1e-6: worst ") + text);
  std::remove((path + "-wal").c_str());
  std::remove((path + "-shm").c_str());
  std::remove(path.c_str());
  rmdir(dir);
  std::printf("%d failures\n", failures);
  return failures == 0 ? 0 : 1;
}
