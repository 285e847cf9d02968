// MPU-6050 driver (I2C), pure logic over a RegisterBus, no heap, no exceptions.
// Register facts: hal-facts §2 "MPU-6050 family" unless a comment names another source.
#pragma once

#include <cstdint>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/hal/delay.hpp"
#include "jumptrack/hal/imu_sample.hpp"
#include "jumptrack/hal/status.hpp"

namespace jt::hal {

namespace mpu6050 {
constexpr std::uint8_t kRegSmplrtDiv = 0x19;
constexpr std::uint8_t kRegConfig = 0x1A;
constexpr std::uint8_t kRegGyroConfig = 0x1B;
constexpr std::uint8_t kRegAccelConfig = 0x1C;
constexpr std::uint8_t kRegFifoEn = 0x23;
constexpr std::uint8_t kRegIntStatus = 0x3A;
constexpr std::uint8_t kRegUserCtrl = 0x6A;
constexpr std::uint8_t kRegPwrMgmt1 = 0x6B;
constexpr std::uint8_t kRegFifoCountH = 0x72;
constexpr std::uint8_t kRegFifoRw = 0x74;
constexpr std::uint8_t kRegWhoAmI = 0x75;

constexpr std::uint8_t kWhoAmIValue = 0x68;
constexpr std::uint8_t kPwrReset = 0x80;
constexpr std::uint8_t kPwrPllClock = 0x01;
constexpr std::uint8_t kFifoEnAccelGyro = 0x08 | 0x70;
constexpr std::uint8_t kUserCtrlFifoEn = 0x40;
constexpr std::uint8_t kUserCtrlFifoReset = 0x04;
constexpr std::uint8_t kIntStatusFifoOverflow = 0x10;

constexpr std::uint16_t kPacketBytes = 12;  ///< accel 3 x be16, gyro 3 x be16, no header
/// MPU-6050 datasheet PS-MPU-6000A §7.17 (not in hal-facts).
constexpr std::uint16_t kFifoBytes = 1024;
constexpr std::uint16_t kMaxPackets = kFifoBytes / kPacketBytes;
}  // namespace mpu6050

/// Range codes, bits 4:3 of GYRO_CONFIG / ACCEL_CONFIG (0 = smallest).
enum class Mpu6050AccelRange : std::uint8_t { k2g = 0, k4g = 1, k8g = 2, k16g = 3 };
enum class Mpu6050GyroRange : std::uint8_t { k250dps = 0, k500dps = 1, k1000dps = 2, k2000dps = 3 };

struct Mpu6050Config {
  Mpu6050AccelRange accel_range = Mpu6050AccelRange::k16g;
  Mpu6050GyroRange gyro_range = Mpu6050GyroRange::k2000dps;
  std::uint8_t rate_divider = 4;  ///< rate = 1 kHz / (div + 1) with the filter on: 200 Hz
  std::uint8_t dlpf_code = 2;     ///< CONFIG: 2 = about 100 Hz
};

struct Mpu6050FifoStatus {
  std::uint16_t samples = 0;
  std::uint16_t fifo_bytes = 0;
  bool overflow = false;      ///< INT_STATUS FIFO_OFLOW: batch dropped, FIFO reset
  bool more_pending = false;
};

class Mpu6050 {
 public:
  static constexpr const char* kChipName = "MPU-6050";

  Mpu6050(RegisterBus& bus, Delay& delay) : bus_(bus), delay_(delay) {}

  Status probe();
  Status reset();
  Status configure(const Mpu6050Config& config);
  /// Whole 12-byte packets; the newest is at `read_time_ns`, the others back-dated.
  Status read_fifo(std::int64_t read_time_ns, ImuSample* out, std::uint16_t capacity,
                   Mpu6050FifoStatus& status);

  float accel_lsb_per_g() const { return accel_lsb_per_g_; }
  float gyro_lsb_per_dps() const { return gyro_lsb_per_dps_; }
  std::int64_t period_ns() const { return period_ns_; }

 private:
  Status tag(Status s) const;
  Status fail(ErrorCode code, std::uint8_t reg, std::uint8_t expected, std::uint8_t actual) const;
  Status write_checked(std::uint8_t reg, std::uint8_t value, std::uint8_t mask = 0xFF);

  RegisterBus& bus_;
  Delay& delay_;
  float accel_lsb_per_g_ = 2048.0f;
  float gyro_lsb_per_dps_ = 16.4f;
  std::int64_t period_ns_ = 5000000;
  bool pending_gap_ = false;
  std::uint8_t fifo_[mpu6050::kMaxPackets * mpu6050::kPacketBytes] = {};
};

}  // namespace jt::hal
