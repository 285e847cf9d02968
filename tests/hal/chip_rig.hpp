// Test rigs: a register-level emulator fed one sample per emulated output period, its INT
// output driving an EmulatedDataReady, and the real chip source on top. Sample k carries k in
// accel x (k LSB at +-16 g, 2048 LSB/g per docs/hal.md#register-facts), so a test can tell exactly
// which samples arrived and which were lost. Create rigs inside a TEST body (leak check per test).
#pragma once

#include <cmath>
#include <cstdint>
#include <optional>
#include <string>

#include "jumptrack/hal/chip_source.hpp"
#include "jumptrack/hal/delay.hpp"
#include "jumptrack/host_sim/emulated_data_ready.hpp"
#include "jumptrack/host_sim/icm42688_emulator.hpp"
#include "jumptrack/host_sim/mpu6050_emulator.hpp"
#include "jumptrack/core/constants.hpp"
#include "hal_test_util.hpp"

namespace jt::hal::test {

inline double index_accel_mps2(std::int64_t k) {
  return static_cast<double>(k) * kStandardGravity_mps2 / 2048.0;
}
inline std::int64_t sample_index(const ImuSample& s) {
  return std::lround(static_cast<double>(s.accel_sensor_mps2[0]) * 2048.0 / kStandardGravity_mps2);
}

/// Emulator `E` (Icm42688Emulator or Mpu6050Emulator) + chip source `S`.
template <class E, class S>
struct Rig {
  E emu;
  std::int64_t next = 0;  ///< index of the next sample the chip takes
  std::int64_t period_ns = 1000000;
  sim::EmulatedDataReady dr;
  FakeDelay delay;
  DeviceConfig config;
  std::optional<S> src;

  Rig(E emulator, std::uint16_t edges_per_wait, const DeviceConfig& c)
      : emu(std::move(emulator)),
        dr(
            emu.faults(), [this](std::int64_t& t) { return tick(t); }, edges_per_wait),
        config(c) {
    period_ns = 1000000000LL / config.odr_hz;
    src.emplace(emu, dr, delay, config);
  }

  bool tick(std::int64_t& t) {
    const double a[3] = {index_accel_mps2(next), 0.0, kStandardGravity_mps2};
    const double w[3] = {0.0, 0.0, 0.0};
    emu.push_sample(a, w, 25.0);
    t = next * period_ns;
    ++next;
    return true;
  }

  /// One read into `out`: the samples, or -1 on an error (kept in `last_error`).
  int read(ImuSample* out, std::uint16_t capacity = 128) {
    SourceRead got;
    last_error = src->read(out, capacity, 0, got);
    return last_error.ok() ? got.samples : -1;
  }
  Status last_error;
};

inline DeviceConfig icm_config(std::uint16_t watermark = 8) {
  DeviceConfig c;
  c.chip = ChipKind::kIcm42688;
  c.bus = BusKind::kSpi;
  c.watermark_samples = watermark;
  c.max_consecutive_failures = 3;
  c.data_ready.timeout_ms = 100;
  return c;
}

inline DeviceConfig mpu_config(std::uint16_t watermark = 8) {
  DeviceConfig c;
  c.chip = ChipKind::kMpu6050;
  c.bus = BusKind::kI2c;
  c.watermark_samples = watermark;
  c.max_consecutive_failures = 3;
  c.data_ready.timeout_ms = 100;
  return c;
}

using IcmRig = Rig<sim::Icm42688Emulator, Icm42688Source>;
using MpuRig = Rig<sim::Mpu6050Emulator, MpuSource>;

inline IcmRig* make_icm_rig(const DeviceConfig& c = icm_config()) {
  return new IcmRig(sim::Icm42688Emulator("/dev/spidev0.0"), 1, c);
}
inline MpuRig* make_mpu_rig(const DeviceConfig& c = mpu_config(),
                            sim::MpuModel model = sim::MpuModel::kMpu6050) {
  return new MpuRig(sim::Mpu6050Emulator("/dev/i2c-1", model), c.watermark_samples, c);
}

/// Pops every pending event.
template <std::size_t N>
int drain_events(ImuSource& src, SourceEvent (&events)[N]) {
  int n = 0;
  SourceEvent e;
  while (src.poll_event(e)) {
    if (static_cast<std::size_t>(n) < N) events[n] = e;
    ++n;
  }
  return n;
}

}  // namespace jt::hal::test
