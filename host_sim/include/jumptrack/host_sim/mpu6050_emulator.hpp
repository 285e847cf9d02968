// Register-level emulator of the MPU-6050 family (docs/hal.md#register-facts "MPU-6050 family"):
// register map, reset (PWR_MGMT_1 = 0x40, asleep), WHO_AM_I, TEMP_OUT, a FIFO of 12-byte accel +
// gyro packets (14 bytes with the temperature on the ICM-20602) that overwrites its oldest bytes
// when full and sets FIFO_OFLOW, and a data-ready pulse per sample when INT_ENABLE bit 0 is
// set. Variants: MPU-6050 (WHO_AM_I 0x68, 1024-byte FIFO), MPU-6500 (0x70) and MPU-9250
// (0x71) with 512 bytes, ICM-20602 (0x12) with 1008 bytes. A RegisterBus, so the real driver
// runs against it. Constants written out independently of the driver's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/host_sim/emulator_faults.hpp"

namespace jt::sim {

enum class MpuModel : std::uint8_t { kMpu6050, kMpu6500, kMpu9250, kIcm20602 };

class Mpu6050Emulator final : public jt::hal::RegisterBus {
 public:
  static constexpr std::size_t kFifoBytes = 1024;  ///< MPU-6050

  explicit Mpu6050Emulator(std::string device = "emulated MPU-6050",
                           MpuModel model = MpuModel::kMpu6050);

  jt::hal::Status read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) override;
  jt::hal::Status write(std::uint8_t reg, std::uint8_t value) override;
  const char* device() const override { return device_.c_str(); }

  /// One sample tick, quantised per GYRO_CONFIG / ACCEL_CONFIG, clamped to the int16 range;
  /// TEMP_OUT follows `temperature_c`.
  void push_sample(const double accel_sensor_mps2[3], const double rate_sensor_radps[3],
                   double temperature_c = 25.0);

  void fail_transfer(int after, int err) { faults_.fail_transfer(after, err); }
  void set_who_am_i(std::uint8_t value) {
    who_am_i_ = value;
    regs_[0x75] = value;
  }
  void set_disconnected(bool d) { faults_.set_disconnected(d); }
  /// The chip resets itself (power dip): registers at their defaults, asleep, FIFO off.
  void power_on_reset() { reset_registers(); }
  EmulatorFaults& faults() { return faults_; }
  const EmulatorFaults& faults() const { return faults_; }

  std::uint8_t reg(std::uint8_t r) const { return regs_[r]; }
  std::size_t fifo_bytes() const { return fifo_.size(); }
  std::size_t fifo_capacity() const { return fifo_capacity_; }
  int resets() const { return resets_; }
  /// Output period: 1 kHz / (SMPLRT_DIV + 1) with the filter on.
  std::uint32_t period_us() const { return 1000u * (regs_[0x19] + 1u); }

 private:
  void reset_registers();
  std::uint8_t read_one(std::uint8_t addr);

  std::string device_;
  std::uint8_t regs_[256] = {};
  std::deque<std::uint8_t> fifo_;
  MpuModel model_;
  std::uint8_t who_am_i_ = 0x68;
  std::size_t fifo_capacity_ = kFifoBytes;
  int resets_ = 0;
  EmulatorFaults faults_;
};

}  // namespace jt::sim
