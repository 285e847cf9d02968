// MPU-6050 family driver: the MPU-6050 (I2C) and the MPU-6500 / MPU-9250 / ICM-20602 (SPI,
// read bit 0x80), one register map and one WHO_AM_I table; pure logic over a RegisterBus, no
// heap, no exceptions. Register facts: docs/hal.md#register-facts "MPU-6050 family" unless a
// comment names another source.
#pragma once

#include <cstdint>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/hal/delay.hpp"
#include "jumptrack/hal/device_config.hpp"
#include "jumptrack/hal/imu_sample.hpp"
#include "jumptrack/hal/status.hpp"

namespace jt::hal {

namespace mpu6050 {
constexpr std::uint8_t kRegSmplrtDiv = 0x19;
constexpr std::uint8_t kRegConfig = 0x1A;
constexpr std::uint8_t kRegGyroConfig = 0x1B;
constexpr std::uint8_t kRegAccelConfig = 0x1C;
constexpr std::uint8_t kRegFifoEn = 0x23;
constexpr std::uint8_t kRegIntPinCfg = 0x37;
constexpr std::uint8_t kRegIntEnable = 0x38;
constexpr std::uint8_t kRegIntStatus = 0x3A;
constexpr std::uint8_t kRegTempOutH = 0x41;
constexpr std::uint8_t kRegUserCtrl = 0x6A;
constexpr std::uint8_t kRegPwrMgmt1 = 0x6B;
constexpr std::uint8_t kRegFifoCountH = 0x72;
constexpr std::uint8_t kRegFifoRw = 0x74;
constexpr std::uint8_t kRegWhoAmI = 0x75;

constexpr std::uint8_t kWhoAmIValue = 0x68;  ///< MPU-6050; the family table is in mpu_variant()
constexpr std::uint8_t kPwrReset = 0x80;
constexpr std::uint8_t kPwrPllClock = 0x01;
constexpr std::uint8_t kFifoEnAccelGyro = 0x08 | 0x70;
constexpr std::uint8_t kUserCtrlFifoEn = 0x40;
constexpr std::uint8_t kUserCtrlFifoReset = 0x04;
constexpr std::uint8_t kIntStatusFifoOverflow = 0x10;
constexpr std::uint8_t kIntEnableDataReady = 0x01;
constexpr std::uint8_t kIntPinActiveLow = 0x80;
/// USER_CTRL I2C_IF_DIS: SPI only (Linux inv_mpu_spi.c sets it; not in the register sources of
/// docs/hal.md#register-facts).
constexpr std::uint8_t kUserCtrlI2cIfDis = 0x10;

constexpr std::uint16_t kPacketBytes = 12;  ///< accel 3 x be16, gyro 3 x be16, no header
/// MPU-6050 datasheet PS-MPU-6000A §7.17 (not in the register sources of
/// docs/hal.md#register-facts).
constexpr std::uint16_t kFifoBytes = 1024;
constexpr std::uint16_t kMaxPackets = kFifoBytes / kPacketBytes;
}  // namespace mpu6050

/// What differs between the members of the family.
struct MpuVariant {
  ChipKind chip;
  const char* name;         ///< for messages, e.g. "MPU-6500"
  std::uint8_t who_am_i;    ///< docs/hal.md#register-facts
  bool spi;                 ///< true: SPI (read bit 0x80); false: I2C
  float temp_lsb_per_degc;  ///< degC = raw / lsb + offset
  float temp_offset_degc;
  std::uint16_t fifo_bytes;    ///< FIFO size (datasheets, not in the register sources of
                               ///< docs/hal.md#register-facts)
  std::uint16_t packet_bytes;  ///< 12, or 14 with the temperature between accel and gyro
};

/// The family table: MPU-6050 0x68 (I2C), MPU-6500 0x70, MPU-9250 0x71, ICM-20602 0x12 (SPI);
/// nullptr for a chip that is not in the family (the ICM-42688-P).
const MpuVariant* mpu_variant(ChipKind chip);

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
  bool overflow = false;  ///< INT_STATUS FIFO_OFLOW: batch dropped, FIFO reset
  bool more_pending = false;
};

class Mpu6050 {
 public:
  static constexpr const char* kChipName = "MPU-6050";

  /// `chip` selects the family member (mpu_variant); a non-family chip falls back to the
  /// MPU-6050.
  Mpu6050(RegisterBus& bus, Delay& delay, ChipKind chip = ChipKind::kMpu6050);

  const MpuVariant& variant() const { return variant_; }
  /// WHO_AM_I must read the variant's id; 0xFF means nothing answers.
  Status probe();
  Status reset();
  /// Rate, filter, ranges, FIFO (accel + gyro), data-ready interrupt (INT_ENABLE 0x01,
  /// INT_PIN_CFG active-low for a falling edge), all read back.
  Status configure(const Mpu6050Config& config, EdgeKind int_edge = EdgeKind::kRising);
  /// Checks that the chip still holds its configuration (PWR_MGMT_1, USER_CTRL FIFO enable,
  /// FIFO_EN): a chip that reset itself reads back its defaults. kChipReset if not.
  Status verify_configuration();
  /// Whole packets; the newest is at `read_time_ns`, the others back-dated. The temperature
  /// (TEMP_OUT once per batch, or the FIFO's on the ICM-20602) goes into every sample.
  Status read_fifo(std::int64_t read_time_ns, ImuSample* out, std::uint16_t capacity,
                   Mpu6050FifoStatus& status);

  float accel_lsb_per_g() const { return accel_lsb_per_g_; }
  float gyro_lsb_per_dps() const { return gyro_lsb_per_dps_; }
  std::int64_t period_ns() const { return period_ns_; }

 private:
  Status tag(Status s) const;
  Status fail(ErrorCode code, std::uint8_t reg, std::uint8_t expected, std::uint8_t actual) const;
  Status write_checked(std::uint8_t reg, std::uint8_t value, std::uint8_t mask = 0xFF);
  std::uint8_t user_ctrl() const;

  RegisterBus& bus_;
  Delay& delay_;
  MpuVariant variant_;
  float accel_lsb_per_g_ = 2048.0f;
  float gyro_lsb_per_dps_ = 16.4f;
  std::int64_t period_ns_ = 5000000;
  bool pending_gap_ = false;
  std::uint8_t fifo_[mpu6050::kFifoBytes] = {};
};

}  // namespace jt::hal
