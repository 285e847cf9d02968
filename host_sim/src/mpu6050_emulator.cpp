#include "jumptrack/host_sim/mpu6050_emulator.hpp"
#include "jumptrack/core/constants.hpp"

#include <algorithm>
#include <cmath>

namespace jt::sim {

namespace {
constexpr std::uint8_t kGyroConfig = 0x1B, kAccelConfig = 0x1C, kFifoEn = 0x23, kIntEnable = 0x38,
                       kIntStatus = 0x3A, kTempOutH = 0x41, kUserCtrl = 0x6A, kPwrMgmt1 = 0x6B,
                       kFifoCountH = 0x72, kFifoCountL = 0x73, kFifoRw = 0x74, kWhoAmI = 0x75;
constexpr double kGyroLsbPerDps[4] = {131.0, 65.5, 32.8, 16.4};

std::uint16_t quantise(double value, double lsb_per_unit) {
  const double raw = std::clamp(std::round(value * lsb_per_unit), -32768.0, 32767.0);
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(raw));
}
}  // namespace

Mpu6050Emulator::Mpu6050Emulator(std::string device, MpuModel model)
    : device_(std::move(device)), model_(model) {
  switch (model) {  // docs/hal.md#register-facts ids; FIFO sizes from the datasheets
    case MpuModel::kMpu6050:
      who_am_i_ = 0x68;
      fifo_capacity_ = 1024;
      break;
    case MpuModel::kMpu6500:
      who_am_i_ = 0x70;
      fifo_capacity_ = 512;
      break;
    case MpuModel::kMpu9250:
      who_am_i_ = 0x71;
      fifo_capacity_ = 512;
      break;
    case MpuModel::kIcm20602:
      who_am_i_ = 0x12;
      fifo_capacity_ = 1008;
      break;
  }
  reset_registers();
  resets_ = 0;
}

void Mpu6050Emulator::reset_registers() {
  std::fill(std::begin(regs_), std::end(regs_), std::uint8_t{0});
  regs_[kWhoAmI] = who_am_i_;
  regs_[kPwrMgmt1] = 0x40;  // SLEEP after reset (datasheet register map)
  fifo_.clear();
  ++resets_;
}

std::uint8_t Mpu6050Emulator::read_one(std::uint8_t addr) {
  switch (addr) {
    case kIntStatus: {
      const std::uint8_t v = regs_[kIntStatus];
      regs_[kIntStatus] = 0;
      return v;
    }
    case kFifoCountH:
      return static_cast<std::uint8_t>(fifo_.size() >> 8);
    case kFifoCountL:
      return static_cast<std::uint8_t>(fifo_.size() & 0xFF);
    case kFifoRw: {
      if (fifo_.empty()) return 0xFF;
      const std::uint8_t v = fifo_.front();
      fifo_.pop_front();
      return v;
    }
    default:
      return regs_[addr];
  }
}

jt::hal::Status Mpu6050Emulator::read(std::uint8_t reg, std::uint8_t* data, std::uint16_t len) {
  const jt::hal::Status st = faults_.on_transfer(jt::hal::BusOp::kRead, reg, device_.c_str());
  if (!st.ok()) return st;
  std::uint8_t addr = reg;
  for (std::uint16_t i = 0; i < len; ++i) {
    data[i] = faults_.disconnected() ? std::uint8_t{0xFF} : read_one(addr);
    if (addr != kFifoRw) addr = static_cast<std::uint8_t>(addr + 1);
  }
  return jt::Status::success();
}

jt::hal::Status Mpu6050Emulator::write(std::uint8_t reg, std::uint8_t value) {
  const jt::hal::Status st = faults_.on_transfer(jt::hal::BusOp::kWrite, reg, device_.c_str());
  if (!st.ok()) return st;
  if (faults_.disconnected()) return jt::Status::success();
  switch (reg) {
    case kPwrMgmt1:
      if ((value & 0x80) != 0) {
        reset_registers();
      } else {
        regs_[reg] = value;
      }
      break;
    case kUserCtrl:
      if ((value & 0x04) != 0) fifo_.clear();  // FIFO_RESET, self-clearing
      regs_[reg] = static_cast<std::uint8_t>(value & ~0x04);
      break;
    case kWhoAmI:
    case kIntStatus:
    case kFifoCountH:
    case kFifoCountL:
    case kTempOutH:
    case kTempOutH + 1:
      break;
    case kFifoRw:
      break;
    default:
      regs_[reg] = value;
  }
  return jt::Status::success();
}

void Mpu6050Emulator::push_sample(const double accel_sensor_mps2[3],
                                  const double rate_sensor_radps[3], double temperature_c) {
  const bool running = (regs_[kPwrMgmt1] & 0x40) == 0;
  if (!running) return;
  // TEMP_OUT: raw / 340 + 36.53 (MPU-6050), raw / 333.87 + 21 (MPU-6500/9250),
  // docs/hal.md#register-facts; raw / 326.8 + 25 (ICM-20602, Linux inv_mpu_iio.h).
  double temp_lsb = 340.0, temp_offset = 36.53;
  if (model_ == MpuModel::kMpu6500 || model_ == MpuModel::kMpu9250) {
    temp_lsb = 333.87;
    temp_offset = 21.0;
  } else if (model_ == MpuModel::kIcm20602) {
    temp_lsb = 326.8;
    temp_offset = 25.0;
  }
  const std::uint16_t t = quantise(temperature_c - temp_offset, temp_lsb);
  regs_[kTempOutH] = static_cast<std::uint8_t>(t >> 8);
  regs_[kTempOutH + 1] = static_cast<std::uint8_t>(t & 0xFF);
  if ((regs_[kIntEnable] & 0x01) != 0) faults_.pulse();  // DATA_RDY_EN: one pulse per sample
  if ((regs_[kUserCtrl] & 0x40) == 0 || (regs_[kFifoEn] & 0x78) != 0x78) return;
  const double accel_lsb =
      16384.0 / std::ldexp(1.0, (regs_[kAccelConfig] >> 3) & 3) / kStandardGravity_mps2;
  const double gyro_lsb = kGyroLsbPerDps[(regs_[kGyroConfig] >> 3) & 3] * 180.0 / kPi;
  // ICM-20602: the temperature sits between accel and gyro (Linux inv_mpu_ring.c).
  const bool temp_in_fifo = model_ == MpuModel::kIcm20602;
  const int gyro_at = temp_in_fifo ? 8 : 6;
  std::uint8_t p[14];
  for (int i = 0; i < 3; ++i) {
    const std::uint16_t a = quantise(accel_sensor_mps2[i], accel_lsb);
    const std::uint16_t g = quantise(rate_sensor_radps[i], gyro_lsb);
    p[2 * i] = static_cast<std::uint8_t>(a >> 8);
    p[2 * i + 1] = static_cast<std::uint8_t>(a & 0xFF);
    p[gyro_at + 2 * i] = static_cast<std::uint8_t>(g >> 8);
    p[gyro_at + 1 + 2 * i] = static_cast<std::uint8_t>(g & 0xFF);
  }
  if (temp_in_fifo) {
    p[6] = regs_[kTempOutH];
    p[7] = regs_[kTempOutH + 1];
  }
  const int packet = temp_in_fifo ? 14 : 12;
  for (int k = 0; k < packet; ++k) {
    const std::uint8_t b = p[k];
    if (fifo_.size() >= fifo_capacity_) {
      fifo_.pop_front();  // oldest byte overwritten
      regs_[kIntStatus] = static_cast<std::uint8_t>(regs_[kIntStatus] | 0x10);  // FIFO_OFLOW
    }
    fifo_.push_back(b);
  }
}

}  // namespace jt::sim
