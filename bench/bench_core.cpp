// Per-step cost of the float EKF and of the double reference (docs/performance.md).
// Run: build/release/bench/bench_core --benchmark_repetitions=5
// --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include "jumptrack/core/ekf.hpp"
#include "jumptrack/analysis/ekf_reference.hpp"
#include "jumptrack/core/rest_detector.hpp"
#include "jumptrack/core/smoother.hpp"

namespace {

using namespace jt;

// A filter in a realistic moving state (rates, tilt, correlated P) after a warm-up.
template <typename Filter, typename S>
Filter warmed_up() {
  Filter f;
  for (int k = 0; k < 2000; ++k) {
    const S t = static_cast<S>(k) * S(1e-3);
    const Vec3<S> rate(S(0.5) * std::sin(t), S(0.3), S(-0.2) * std::cos(t));
    const Vec3<S> accel(S(0.3) * std::sin(S(3) * t), S(0.2), S(9.8));
    f.step(S(1e-3), accel, rate, k % 4 == 0);
  }
  return f;
}

template <typename Filter, typename S>
void BM_Predict(benchmark::State& state) {
  Filter f = warmed_up<Filter, S>();
  const Filter start = f;
  int n = 0;
  for (auto _ : state) {
    f.predict(S(1e-3));
    benchmark::ClobberMemory();
    if (++n == 1000) {
      state.PauseTiming();
      f = start;
      n = 0;
      state.ResumeTiming();
    }
  }
}

template <typename Filter, typename S>
void BM_FuseImu(benchmark::State& state) {
  Filter f = warmed_up<Filter, S>();
  const Vec3<S> accel(S(0.1), S(0.2), S(9.81)), rate(S(0.1), S(0.3), S(-0.2));
  for (auto _ : state) {
    f.fuse_imu(accel, rate);
    benchmark::ClobberMemory();
  }
}

template <typename Filter, typename S>
void BM_FuseZeroVelocity(benchmark::State& state) {
  Filter f = warmed_up<Filter, S>();
  for (auto _ : state) {
    f.fuse_zero_velocity();
    benchmark::ClobberMemory();
  }
}

// predict + accelerometer + gyroscope: one IMU sample while moving.
template <typename Filter, typename S>
void BM_ImuStep(benchmark::State& state) {
  Filter f = warmed_up<Filter, S>();
  const Vec3<S> accel(S(0.1), S(0.2), S(9.81)), rate(S(0.1), S(0.3), S(-0.2));
  for (auto _ : state) {
    f.step(S(1e-3), accel, rate, false);
    benchmark::ClobberMemory();
  }
}

// predict + accelerometer + gyroscope + zero-velocity pseudo-measurement: one sample at rest.
template <typename Filter, typename S>
void BM_ImuStepZeroVelocity(benchmark::State& state) {
  Filter f = warmed_up<Filter, S>();
  const Vec3<S> accel(S(0.1), S(0.2), S(9.81)), rate(S(0.001), S(0.002), S(-0.001));
  for (auto _ : state) {
    f.step(S(1e-3), accel, rate, true);
    benchmark::ClobberMemory();
  }
}

// One backward RTS step (the smoothed state and covariance of one sample), over a 2 s history
// with a movement and zero-velocity rests. An iteration smooths the whole history (1999
// steps); the counter time_per_step is the CPU time per backward step. Argument: 0 runs the
// backward pass in double, 1 in float (smoother.precision).
void BM_SmootherStep(benchmark::State& state) {
  constexpr int kSteps = 2000;
  Ekf f;
  HistoryRing ring(kSteps);
  for (int k = 0; k < kSteps; ++k) {
    const float t = static_cast<float>(k) * 1e-3f;
    const bool rest = k < 500 || k > 1500;
    const Vec3<float> rate =
        rest ? Vec3<float>::Zero() : Vec3<float>(0.5f * std::sin(t), 0.3f, -0.2f);
    const Vec3<float> accel(rest ? 0.0f : 0.3f * std::sin(3.0f * t), 0.0f, 9.8f);
    const float dt = k ? 1e-3f : 0.0f;
    f.step(dt, accel, rate, rest);
    ring.push(k, dt, f.x(), f.P());
  }
  RtsSmoother smoother{
      FilterParams(), state.range(0) ? SmootherPrecision::kFloat : SmootherPrecision::kDouble,
      state.range(1) ? SmootherCovariance::kSmoothed : SmootherCovariance::kFiltered};
  float sink = 0.0f;
  for (auto _ : state) {
    smoother.smooth(ring, 0, kSteps - 1, [&](const SmoothedSample& s) { sink += s.x(0); });
    benchmark::DoNotOptimize(sink);
  }
  state.SetItemsProcessed(state.iterations() * (kSteps - 1));
  // steps per CPU second, inverted: seconds per step (printed as e.g. 7.5us)
  state.counters["time_per_step"] = benchmark::Counter(
      kSteps - 1, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["bytes_per_step"] = static_cast<double>(sizeof(HistoryEntry));
}
BENCHMARK(BM_SmootherStep)
    ->ArgNames({"float", "cov"})
    ->ArgsProduct({{0, 1}, {1, 0}})
    ->Unit(benchmark::kMillisecond);

// One rest-detector update as configs/pyshoe.toml runs it (SHOE over 5 samples, the adaptive
// threshold over 200), without (cap:0) and with (cap:1) the adaptive cap's rolling maximum, and
// (cap:2) with the cap and the motion-intensity floor as configs/pyshoe.toml has them, at 200 Hz
// on alternating stance and swing.
void BM_RestDetector(benchmark::State& state) {
  RestDetectorParams p;
  p.window_samples = 5;
  p.sigma_accel_mps2 = 0.00098;
  p.sigma_rate_radps = 8.7266463e-5;
  p.threshold = 3e6;
  p.adaptive_factor = 3.0;
  p.min_rest_s = 0.0;
  p.adaptive_cap_ratio = state.range(0) ? 100.0 : 0.0;
  p.threshold_per_radps = state.range(0) == 2 ? 1e6 : 0.0;
  p.intensity_time_constant_s = 2.0;
  RestDetector d(p);
  int k = 0;
  for (auto _ : state) {
    const float t = static_cast<float>(k) * 0.005f;
    const float amp = (k / 40) % 2 ? 3.0f : 1e-3f;
    const Vec3<float> accel(amp * std::sin(7.0f * t), amp * std::cos(5.0f * t), 9.8f);
    const Vec3<float> rate(amp * std::sin(3.0f * t), 0.1f * amp, -amp * std::cos(t));
    benchmark::DoNotOptimize(d.update(accel, rate, 0.005f));
    ++k;
  }
}
BENCHMARK(BM_RestDetector)->Arg(0)->Arg(1)->Arg(2)->ArgName("cap");

BENCHMARK_TEMPLATE(BM_Predict, Ekf, float);
BENCHMARK_TEMPLATE(BM_FuseImu, Ekf, float);
BENCHMARK_TEMPLATE(BM_FuseZeroVelocity, Ekf, float);
BENCHMARK_TEMPLATE(BM_ImuStep, Ekf, float);
BENCHMARK_TEMPLATE(BM_ImuStepZeroVelocity, Ekf, float);
BENCHMARK_TEMPLATE(BM_Predict, EkfReference, double);
BENCHMARK_TEMPLATE(BM_FuseImu, EkfReference, double);
BENCHMARK_TEMPLATE(BM_FuseZeroVelocity, EkfReference, double);
BENCHMARK_TEMPLATE(BM_ImuStep, EkfReference, double);
BENCHMARK_TEMPLATE(BM_ImuStepZeroVelocity, EkfReference, double);

}  // namespace

BENCHMARK_MAIN();
