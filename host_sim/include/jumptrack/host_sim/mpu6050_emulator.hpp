// Register-level emulator of the MPU-6050 (hal-facts §2 "MPU-6050 family"): register map,
// reset (PWR_MGMT_1 = 0x40, asleep), WHO_AM_I, a 1024-byte FIFO of 12-byte accel + gyro
// packets that overwrites its oldest bytes when full and sets FIFO_OFLOW. A RegisterBus, so
// the real driver runs against it. Constants written out independently of the driver's.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <string>

#include "jumptrack/hal/bus.hpp"

namespace jt::sim {

class Mpu6050Emulator final : public jt::hal::RegisterBus {
 public:
  static constexpr std::size_t kFifoBytes = 1024;

  explicit Mpu6050Emulator(std::string device = "emulated MPU-6050");

  jt::hal::Status read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) override;
  jt::hal::Status write(std::uint8_t reg, std::uint8_t value) override;
  const char* device() const override { return device_.c_str(); }

  /// One sample tick, quantised per GYRO_CONFIG / ACCEL_CONFIG, clamped to the int16 range.
  void push_sample(const double accel_sensor_mps2[3], const double rate_sensor_radps[3]);

  void fail_transfer(int after, int err);
  void set_who_am_i(std::uint8_t value) { who_am_i_ = value; regs_[0x75] = value; }
  void set_disconnected(bool d) { disconnected_ = d; }

  std::uint8_t reg(std::uint8_t r) const { return regs_[r]; }
  std::size_t fifo_bytes() const { return fifo_.size(); }
  int resets() const { return resets_; }

 private:
  void reset_registers();
  std::uint8_t read_one(std::uint8_t addr);

  std::string device_;
  std::uint8_t regs_[256] = {};
  std::deque<std::uint8_t> fifo_;
  std::uint8_t who_am_i_ = 0x68;
  int resets_ = 0;
  bool disconnected_ = false;
  std::uint64_t transfers_ = 0;
  std::int64_t fail_at_ = -1;
  int fail_errno_ = 0;
};

}  // namespace jt::sim
