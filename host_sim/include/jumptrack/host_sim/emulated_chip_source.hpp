// EmulatedChipSource: a hal::ImuSource whose samples come from the simulator through a
// register-level chip emulator and the real driver (issue 7).
//
//   motion + error model (simulate(), unquantised)  ->  Icm42688Emulator / Mpu6050Emulator
//   (quantises per the configured ranges, FIFO, INT pulses)  ->  EmulatedDataReady
//   ->  hal::Icm42688Source / hal::MpuSource (the same code as on the board)
//
// Usage (e.g. `jumptrack run --source sim:cube`):
//
//   jt::sim::EmulatedChipOptions o;
//   o.sim.motion = "cube";                 // any SimOptions: motion, seed, errors, duration
//   o.device.chip = jt::hal::ChipKind::kIcm42688;   // or kMpu6050 (bus is set to match)
//   o.real_time = true;                    // pace like the chip; false: as fast as possible
//   auto r = jt::sim::EmulatedChipSource::create(o);
//   if (!r.ok) { /* r.message */ }
//   jt::hal::ImuSource& src = *r.value;
//   src.start();
//   jt::ImuSample batch[128];
//   jt::hal::SourceRead got;
//   while (src.read(batch, 128, 100, got).ok() && !got.end_of_data) { /* got.samples */ }
//
// The simulation runs once, at `device.odr_hz` (SimOptions::rate_hz is replaced), without drops
// or timestamp jitter (the chip path has its own timing), on a thread that create() starts and
// that stays ahead of the chip; simulation() waits for it and gives its truth and errors. Output
// times are the simulation's sample times: the emulated data-ready edge is the time of the sample
// that raised it. Host only: allocates in create().
#pragma once

#include <cstdint>
#include <memory>
#include <thread>

#include "jumptrack/hal/chip_source.hpp"
#include "jumptrack/hal/device_config.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/host_sim/emulated_data_ready.hpp"
#include "jumptrack/host_sim/icm42688_emulator.hpp"
#include "jumptrack/host_sim/mpu6050_emulator.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/host_sim/status.hpp"

namespace jt::sim {

struct EmulatedChipOptions {
  SimOptions sim;  ///< motion and error model; rate_hz := device.odr_hz
  /// chip (kIcm42688 or kMpu6050), odr_hz, ranges, watermark_samples,
  /// max_consecutive_failures; the bus, path and data-ready fields are ignored.
  jt::hal::DeviceConfig device;
  bool real_time = false;  ///< pace reads like the real chip (CLOCK_MONOTONIC)
};

class EmulatedChipSource final : public jt::hal::ImuSource {
 public:
  /// Runs the simulation and builds emulator, data-ready and chip source. Errors: a bad
  /// simulation option, a chip other than icm42688 / mpu6050, an unsupported rate or range.
  static Result<std::unique_ptr<EmulatedChipSource>> create(const EmulatedChipOptions& options);
  ~EmulatedChipSource() override;

  jt::hal::Status start() override;
  /// As the chip source; once the simulation is exhausted (and the last partial FIFO batch
  /// read), `end_of_data` is set and one kEndOfData event is queued.
  jt::hal::Status read(jt::ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                       jt::hal::SourceRead& result) override;
  bool poll_event(jt::hal::SourceEvent& event) override;
  double nominal_rate_hz() const override;
  const char* name() const override;
  std::uint64_t lost_samples() const override;

  /// The simulation fed into the emulator (unquantised readings; truth; errors). It is made on
  /// a thread of its own while the chip is read; this waits for the whole of it. Call it from
  /// the thread that owns the source.
  const SimResult& simulation() const;
  /// The emulated chip, for fault injection (EmulatorFaults) in tests.
  EmulatorFaults& faults();
  jt::hal::RegisterBus& emulator();

 private:
  EmulatedChipSource() = default;
  struct Parts;
  std::unique_ptr<Simulation> sim_;
  mutable std::thread maker_;  ///< runs sim_->run(); joined by simulation() or the destructor
  std::unique_ptr<Parts> parts_;
  bool end_reported_ = false;
  bool end_event_pending_ = false;
};

}  // namespace jt::sim
