#include "jumptrack/host_sim/icm42688_emulator.hpp"
#include "jumptrack/core/constants.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>

namespace jt::sim {

namespace {
// Bank-0 addresses (docs/hal.md#register-facts).
constexpr std::uint8_t kDeviceConfig = 0x11, kFifoConfig = 0x16, kIntStatus = 0x2D,
                       kFifoCountH = 0x2E, kFifoCountL = 0x2F, kFifoData = 0x30,
                       kSignalPathReset = 0x4B, kPwrMgmt0 = 0x4E, kGyroConfig0 = 0x4F,
                       kAccelConfig0 = 0x50, kFifoConfig1 = 0x5F, kFifoConfig2 = 0x60,
                       kFifoConfig3 = 0x61, kIntConfig1 = 0x64, kIntSource0 = 0x65,
                       kLostPkt0 = 0x6C, kLostPkt1 = 0x6D, kWhoAmI = 0x75;

std::int16_t quantise(double value, double lsb_per_unit) {
  const double raw = std::round(value * lsb_per_unit);
  return static_cast<std::int16_t>(std::clamp(raw, -32767.0, 32767.0));
}
}  // namespace

Icm42688Emulator::Icm42688Emulator(std::string device) : device_(std::move(device)) {
  reset_registers();
  resets_ = 0;
}

void Icm42688Emulator::reset_registers() {
  std::fill(std::begin(regs_), std::end(regs_), std::uint8_t{0});
  regs_[kWhoAmI] = who_am_i_;
  regs_[kGyroConfig0] = 0x06;   // +-2000 dps, 1 kHz
  regs_[kAccelConfig0] = 0x06;  // +-16 g, 1 kHz
  regs_[kIntConfig1] = 0x10;    // ASYNC_RESET set after reset
  regs_[kIntStatus] = 0x10;     // RESET_DONE
  regs_[kIntSource0] = 0x10;    // RESET_DONE to INT1, no data interrupts
  fifo_.clear();
  lost_packets_ = 0;
  timestamp_ = 0;
  ++resets_;
}

std::uint32_t Icm42688Emulator::period_us() const {
  // ODR codes (docs/hal.md#register-facts: 6 = 1 kHz; the others from Linux inv_icm42600.h)
  switch (regs_[kAccelConfig0] & 0x0F) {
    case 5:
      return 500;
    case 6:
      return 1000;
    case 15:
      return 2000;
    case 7:
      return 5000;
    case 8:
      return 10000;
    default:
      return 0;
  }
}

bool Icm42688Emulator::streaming() const {
  return (regs_[kFifoConfig] & 0xC0) == 0x40 && (regs_[kFifoConfig1] & 0x03) == 0x03 &&
         (regs_[kPwrMgmt0] & 0x0C) != 0 && (regs_[kPwrMgmt0] & 0x03) != 0;
}

std::uint8_t Icm42688Emulator::read_one(std::uint8_t addr) {
  switch (addr) {
    case kIntStatus: {
      const std::uint8_t v = regs_[kIntStatus];
      regs_[kIntStatus] = 0;  // clear on read
      return v;
    }
    case kFifoCountH:
      return static_cast<std::uint8_t>(fifo_.size() >> 8);
    case kFifoCountL:
      return static_cast<std::uint8_t>(fifo_.size() & 0xFF);
    case kFifoData: {
      if (fifo_.empty()) return 0xFF;
      const std::uint8_t v = fifo_.front();
      fifo_.pop_front();
      return v;
    }
    case kLostPkt0:
      return static_cast<std::uint8_t>(lost_packets_ & 0xFF);
    case kLostPkt1:
      return static_cast<std::uint8_t>((lost_packets_ >> 8) & 0xFF);
    default:
      return regs_[addr];
  }
}

jt::hal::Status Icm42688Emulator::read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) {
  const jt::hal::Status st = faults_.on_transfer(jt::hal::BusOp::kRead, reg, device_.c_str());
  if (!st.ok()) return st;
  std::uint8_t addr = reg;
  for (std::uint16_t i = 0; i < len; ++i) {
    data[i] = faults_.disconnected() ? std::uint8_t{0xFF} : read_one(addr);
    if (addr != kFifoData) addr = static_cast<std::uint8_t>(addr + 1);  // bursts stay on FIFO_DATA
  }
  return jt::Status::success();
}

jt::hal::Status Icm42688Emulator::write(std::uint8_t reg, std::uint8_t value) {
  const jt::hal::Status st = faults_.on_transfer(jt::hal::BusOp::kWrite, reg, device_.c_str());
  if (!st.ok()) return st;
  if (faults_.disconnected()) return jt::Status::success();
  switch (reg) {
    case kDeviceConfig:
      if ((value & 0x01) != 0) reset_registers();
      break;
    case kSignalPathReset:
      if ((value & 0x02) != 0) fifo_.clear();  // FIFO flush, self-clearing
      regs_[reg] = static_cast<std::uint8_t>(value & ~0x02);
      break;
    case kWhoAmI:
    case kIntStatus:
    case kFifoCountH:
    case kFifoCountL:
    case kFifoData:
      break;  // read-only
    default:
      regs_[reg] = value;
  }
  return jt::Status::success();
}

void Icm42688Emulator::push_raw_fifo(const std::uint8_t* bytes, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) fifo_.push_back(bytes[i]);
}

void Icm42688Emulator::push_sample(const double accel_sensor_mps2[3],
                                   const double rate_sensor_radps[3], double temperature_c) {
  if (!streaming()) return;
  // 2048 LSB/g at +-16 g and 16.384 LSB/dps at +-2000 dps, doubling per range step.
  const double accel_lsb_per_mps2 =
      2048.0 * std::ldexp(1.0, (regs_[kAccelConfig0] >> 5) & 7) / kStandardGravity_mps2;
  const double gyro_lsb_per_radps =
      16.384 * std::ldexp(1.0, (regs_[kGyroConfig0] >> 5) & 7) * 180.0 / kPi;
  std::uint8_t p[kPacketBytes] = {};
  p[0] = 0x68;  // accel, gyro, ODR timestamp
  for (int i = 0; i < 3; ++i) {
    const auto a = static_cast<std::uint16_t>(quantise(accel_sensor_mps2[i], accel_lsb_per_mps2));
    const auto g = static_cast<std::uint16_t>(quantise(rate_sensor_radps[i], gyro_lsb_per_radps));
    p[1 + 2 * i] = static_cast<std::uint8_t>(a >> 8);
    p[2 + 2 * i] = static_cast<std::uint8_t>(a & 0xFF);
    p[7 + 2 * i] = static_cast<std::uint8_t>(g >> 8);
    p[8 + 2 * i] = static_cast<std::uint8_t>(g & 0xFF);
  }
  // FIFO temperature: s8, degC = raw / 2.07 + 25 (PX4 InvenSense_ICM42688P_registers.hpp)
  const double t = std::clamp(std::round((temperature_c - 25.0) * 2.07), -128.0, 127.0);
  p[13] = static_cast<std::uint8_t>(static_cast<std::int8_t>(t));
  // 16-bit timestamp of the sample, 1 us resolution (TMST_RES = 0, datasheet default): it
  // advances by the period for every sample, also for those the full FIFO loses.
  p[14] = static_cast<std::uint8_t>(timestamp_ >> 8);
  p[15] = static_cast<std::uint8_t>(timestamp_ & 0xFF);
  timestamp_ = static_cast<std::uint16_t>(timestamp_ + period_us());
  if (fifo_.size() + kPacketBytes > kFifoBytes) {
    ++lost_packets_;
    regs_[kIntStatus] = static_cast<std::uint8_t>(regs_[kIntStatus] | 0x02);  // FIFO_FULL
  } else {
    push_raw_fifo(p, kPacketBytes);
    if (fifo_.size() + kPacketBytes > kFifoBytes) {
      regs_[kIntStatus] = static_cast<std::uint8_t>(regs_[kIntStatus] | 0x02);
    }
  }
  // FIFO threshold interrupt on INT1 (INT_SOURCE0 bit 2): pulses for every sample written
  // while the count is at or above the watermark (bytes, 12 bits little-endian).
  const std::size_t watermark = regs_[kFifoConfig2] | ((regs_[kFifoConfig3] & 0x0F) << 8);
  if ((regs_[kIntSource0] & 0x04) != 0 && watermark > 0 && fifo_.size() >= watermark) {
    faults_.pulse();
  }
}

void Icm42688Emulator::push_invalid_sample() {
  if (!streaming()) return;
  std::uint8_t p[kPacketBytes] = {};
  p[0] = 0x68;
  for (int i = 0; i < 3; ++i) {
    p[1 + 2 * i] = 0x80;  // -32768
    p[2 + 2 * i] = 0x00;
  }
  push_raw_fifo(p, kPacketBytes);
}

}  // namespace jt::sim
