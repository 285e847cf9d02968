// Recording write/read throughput (Google Benchmark). Target: >= 200 000 imu rows/s written
// with the default options (WAL, synchronous=NORMAL, 1024-row batches).
//   ./build/bench/bench_recording --benchmark_filter=WriteImu
// Files go to $TMPDIR (default /tmp); put TMPDIR on the storage you care about (SD card).
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/writer.hpp"

namespace {

std::string temp_path(const char* name) {
  const char* dir = std::getenv("TMPDIR");
  return std::string(dir != nullptr && *dir != '\0' ? dir : "/tmp") + "/jt_bench_" +
         std::to_string(getpid()) + "_" + name + ".db";
}

void remove_recording(const std::string& path) {
  for (const char* suffix : {"", "-wal", "-shm"}) std::remove((path + suffix).c_str());
}

jt::ImuSample sample(std::int64_t i) {
  jt::ImuSample s;
  s.time_ns = i * 1'000'000;
  const float f = static_cast<float>(i % 1000) * 1e-3f;
  s.accel_sensor_mps2[0] = 0.1f + f;
  s.accel_sensor_mps2[1] = -0.2f - f;
  s.accel_sensor_mps2[2] = 9.81f + f;
  s.rate_sensor_radps[0] = 0.01f * f;
  s.rate_sensor_radps[1] = -0.02f * f;
  s.rate_sensor_radps[2] = 0.5f - f;
  s.has_temperature = true;
  s.temperature_c = 31.5f;
  s.flags = (i % 100 == 0) ? jt::kFlagGapBefore : jt::kFlagNone;
  return s;
}

/// Writes range(0) imu rows to a new file per iteration (open + rows + close, timed together).
void BM_WriteImu(benchmark::State& state) {
  const auto rows = state.range(0);
  jt::rec::WriterOptions options;
  options.mode = jt::rec::OpenMode::kOverwrite;
  options.batch_rows = static_cast<std::uint32_t>(state.range(1));
  const std::string path = temp_path("write_imu");
  for (auto _ : state) {
    jt::rec::RecordingWriter w;
    if (auto s = w.open(path, options); !s.ok()) {
      state.SkipWithError(s.message().c_str());
      break;
    }
    for (std::int64_t i = 0; i < rows; ++i) {
      if (auto s = w.add_imu(sample(i)); !s.ok()) {
        state.SkipWithError(s.message().c_str());
        break;
      }
    }
    if (auto s = w.close(); !s.ok()) state.SkipWithError(s.message().c_str());
  }
  state.SetItemsProcessed(state.iterations() * rows);
  remove_recording(path);
}
BENCHMARK(BM_WriteImu)
    ->ArgNames({"rows", "batch"})
    ->Args({100'000, 1024})
    ->Args({100'000, 8192})
    ->Args({100'000, 100})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The board's steady state: one imu row and one estimate row per sample; range(1): the
/// estimate's detail (0 full REAL columns, 1 the packed default).
void BM_WriteImuAndEstimate(benchmark::State& state) {
  const auto rows = state.range(0);
  jt::rec::WriterOptions options;
  options.mode = jt::rec::OpenMode::kOverwrite;
  options.estimate_detail =
      state.range(1) != 0 ? jt::rec::EstimateDetail::kDefault : jt::rec::EstimateDetail::kFull;
  const std::string path = temp_path("write_est");
  jt::rec::EstimateRow est;
  for (int k = 0; k < jt::state::kSize; ++k) {
    est.state[k] = 0.1 * k;
    est.var[k] = 1e-4 * (k + 1);
  }
  for (auto _ : state) {
    jt::rec::RecordingWriter w;
    if (auto s = w.open(path, options); !s.ok()) {
      state.SkipWithError(s.message().c_str());
      break;
    }
    for (std::int64_t i = 0; i < rows; ++i) {
      est.time_ns = i * 1'000'000;
      if (!w.add_imu(sample(i)).ok() || !w.add_estimate(est).ok()) {
        state.SkipWithError("insert failed");
        break;
      }
    }
    if (auto s = w.close(); !s.ok()) state.SkipWithError(s.message().c_str());
  }
  state.SetItemsProcessed(state.iterations() * rows);  // samples (each = 2 rows)
  remove_recording(path);
}
BENCHMARK(BM_WriteImuAndEstimate)
    ->ArgNames({"rows", "packed"})
    ->Args({50'000, 0})
    ->Args({50'000, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// Reads range(0) imu rows back (streaming).
void BM_ReadImu(benchmark::State& state) {
  const auto rows = state.range(0);
  const std::string path = temp_path("read_imu");
  {
    jt::rec::WriterOptions options;
    options.mode = jt::rec::OpenMode::kOverwrite;
    jt::rec::RecordingWriter w;
    bool ok = w.open(path, options).ok();
    for (std::int64_t i = 0; ok && i < rows; ++i) ok = w.add_imu(sample(i)).ok();
    if (!ok || !w.close().ok()) {
      state.SkipWithError("could not write the input recording");
      return;
    }
  }
  for (auto _ : state) {
    jt::rec::RecordingReader r;
    if (auto s = r.open(path); !s.ok()) {
      state.SkipWithError(s.message().c_str());
      break;
    }
    double sum = 0.0;
    auto s = r.for_each_imu([&](const jt::ImuSample& x) {
      sum += static_cast<double>(x.accel_sensor_mps2[2]);
      return true;
    });
    if (!s.ok()) state.SkipWithError(s.message().c_str());
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(state.iterations() * rows);
  remove_recording(path);
}
BENCHMARK(BM_ReadImu)->Arg(100'000)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
