// Register-level emulator of the ICM-42688-P (bank 0): register map with reset values,
// soft reset, WHO_AM_I, FIFO in stream mode with 16-byte packets (16-bit timestamp in 1 us
// units, advancing by the output period also over lost packets), overflow with the
// lost-packet counter, INT1 pulses at the FIFO watermark (INT_SOURCE0 bit 2), fed with
// specific force / rate samples in SI that it quantises per the configured ranges. It is a
// jt::hal::RegisterBus, so the real driver runs against it; faults can be injected.
// Register facts from docs/hal.md#register-facts, written out here independently of the
// driver's constants so a wrong driver constant shows up in the tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/host_sim/emulator_faults.hpp"

namespace jt::sim {

class Icm42688Emulator final : public jt::hal::RegisterBus {
 public:
  static constexpr std::size_t kFifoBytes = 2048;
  static constexpr std::size_t kPacketBytes = 16;

  explicit Icm42688Emulator(std::string device = "emulated ICM-42688-P");

  jt::hal::Status read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) override;
  jt::hal::Status write(std::uint8_t reg, std::uint8_t value) override;
  const char* device() const override { return device_.c_str(); }

  /// One output-rate tick: quantises per ACCEL_CONFIG0 / GYRO_CONFIG0 (clamped to +-32767,
  /// -32768 is the invalid marker) and appends a packet if the FIFO is streaming with accel
  /// and gyro on. A packet that does not fit is lost: FIFO_FULL set, lost counter counts it.
  void push_sample(const double accel_sensor_mps2[3], const double rate_sensor_radps[3],
                   double temperature_c);
  /// A packet whose accel reads -32768 (sensor not ready).
  void push_invalid_sample();
  /// Raw bytes straight into the FIFO (bad headers, partial packets).
  void push_raw_fifo(const std::uint8_t* bytes, std::size_t n);

  // Faults
  /// The transfer `after` transfers from now (0 = the next one) fails with `err`.
  void fail_transfer(int after, int err) { faults_.fail_transfer(after, err); }
  void set_who_am_i(std::uint8_t value) {
    who_am_i_ = value;
    regs_[0x75] = value;
  }
  /// Nothing answers: reads return 0xFF, writes are lost.
  void set_disconnected(bool d) { faults_.set_disconnected(d); }
  /// The chip resets itself (power dip): registers back at their defaults, FIFO off and empty.
  void power_on_reset() { reset_registers(); }
  /// Stuck INT line, EIO from the Nth transfer on, pulse counter.
  EmulatorFaults& faults() { return faults_; }
  const EmulatorFaults& faults() const { return faults_; }

  // Inspection
  std::uint8_t reg(std::uint8_t r) const { return regs_[r]; }
  std::size_t fifo_bytes() const { return fifo_.size(); }
  std::uint32_t lost_packets() const { return lost_packets_; }
  int resets() const { return resets_; }
  std::uint64_t transfers() const { return faults_.transfers(); }
  /// Output period of the configured rate (ACCEL_CONFIG0 bits 3:0), 0 for an unknown code.
  std::uint32_t period_us() const;

 private:
  void reset_registers();
  std::uint8_t read_one(std::uint8_t addr);
  bool streaming() const;

  std::string device_;
  std::uint8_t regs_[256] = {};
  std::deque<std::uint8_t> fifo_;
  std::uint8_t who_am_i_ = 0x47;
  std::uint32_t lost_packets_ = 0;
  std::uint16_t timestamp_ = 0;
  int resets_ = 0;
  EmulatorFaults faults_;
};

}  // namespace jt::sim
