#include "jumptrack/hal/mpu6050.hpp"
#include "jumptrack/core/constants.hpp"

#include <cerrno>

namespace jt::hal {

using namespace mpu6050;

namespace {
constexpr std::uint32_t kResetWait_us =
    100000;  // docs/hal.md#register-facts: wait 100 ms after 0x80
// 131 / 65.5 / 32.8 / 16.4 LSB/dps and 16384 / 8192 / 4096 / 2048 LSB/g
// (docs/hal.md#register-facts, datasheet)
constexpr float kGyroLsbPerDps[4] = {131.0f, 65.5f, 32.8f, 16.4f};

std::int16_t be16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[0] << 8) | p[1]));
}

// Temperature: raw / 340 + 36.53 (MPU-6050), raw / 333.87 + 21 (MPU-6500/9250),
// docs/hal.md#register-facts. ICM-20602: raw / 326.8 + 25 (Linux inv_mpu_iio.h
// INV_ICM20602_TEMP_SCALE / _OFFSET, not in docs/hal.md#register-facts). FIFO sizes: 1024
// (PS-MPU-6000A), 512 (MPU-6500 / 9250 datasheets), 1008 (ICM-20602 datasheet): not in the register
// sources of docs/hal.md#register-facts. The ICM-20602 puts the temperature into the FIFO with the
// accelerometer (Linux inv_mpu_ring.c, 14-byte packets).
constexpr MpuVariant kVariants[] = {
    {ChipKind::kMpu6050, "MPU-6050", 0x68, false, 340.0f, 36.53f, 1024, 12},
    {ChipKind::kMpu6500, "MPU-6500", 0x70, true, 333.87f, 21.0f, 512, 12},
    {ChipKind::kMpu9250, "MPU-9250", 0x71, true, 333.87f, 21.0f, 512, 12},
    {ChipKind::kIcm20602, "ICM-20602", 0x12, true, 326.8f, 25.0f, 1008, 14},
};
}  // namespace

const MpuVariant* mpu_variant(ChipKind chip) {
  for (const MpuVariant& v : kVariants) {
    if (v.chip == chip) return &v;
  }
  return nullptr;
}

Mpu6050::Mpu6050(RegisterBus& bus, Delay& delay, ChipKind chip)
    : bus_(bus),
      delay_(delay),
      variant_(mpu_variant(chip) != nullptr ? *mpu_variant(chip) : kVariants[0]) {}

Status Mpu6050::tag(Status s) const {
  s.chip = variant_.name;
  return s;
}

std::uint8_t Mpu6050::user_ctrl() const {
  return static_cast<std::uint8_t>(kUserCtrlFifoEn | (variant_.spi ? kUserCtrlI2cIfDis : 0));
}

Status Mpu6050::fail(ErrorCode code, std::uint8_t reg, std::uint8_t expected,
                     std::uint8_t actual) const {
  Status s = make_error(code, BusOp::kRead, 0, reg, bus_.device());
  s.expected = expected;
  s.actual = actual;
  return tag(s);
}

Status Mpu6050::write_checked(std::uint8_t reg, std::uint8_t value, std::uint8_t mask) {
  Status s = bus_.write(reg, value);
  if (!s.ok()) return tag(s);
  std::uint8_t back = 0;
  s = bus_.read(reg, &back, 1);
  if (!s.ok()) return tag(s);
  if ((back & mask) != (value & mask)) return fail(ErrorCode::kConfigMismatch, reg, value, back);
  return Status::success();
}

Status Mpu6050::probe() {
  std::uint8_t id = 0;
  Status s = bus_.read(kRegWhoAmI, &id, 1);
  if (!s.ok()) return tag(s);
  if (id == 0xFF) return fail(ErrorCode::kDisconnected, kRegWhoAmI, variant_.who_am_i, id);
  if (id != variant_.who_am_i) return fail(ErrorCode::kWrongId, kRegWhoAmI, variant_.who_am_i, id);
  return Status::success();
}

Status Mpu6050::reset() {
  Status s = bus_.write(kRegPwrMgmt1, kPwrReset);
  if (!s.ok()) return tag(s);
  delay_.sleep_us(kResetWait_us);
  s = write_checked(kRegPwrMgmt1, kPwrPllClock);  // PLL clock, not asleep
  if (!s.ok()) return s;
  pending_gap_ = false;
  return Status::success();
}

Status Mpu6050::configure(const Mpu6050Config& c, EdgeKind int_edge) {
  const auto a = static_cast<std::uint8_t>(c.accel_range);
  const auto g = static_cast<std::uint8_t>(c.gyro_range);
  if (a > 3 || g > 3 || c.dlpf_code == 0 || c.dlpf_code > 6) {
    // dlpf 0 (and 7) switch the gyro to 8 kHz: the 1 kHz rate formula would not hold
    return tag(make_error(ErrorCode::kInvalidArgument, BusOp::kWrite, EINVAL, 0, bus_.device()));
  }
  Status s = write_checked(kRegSmplrtDiv, c.rate_divider);
  if (s.ok()) s = write_checked(kRegConfig, c.dlpf_code, 0x07);
  if (s.ok()) s = write_checked(kRegGyroConfig, static_cast<std::uint8_t>(g << 3), 0x18);
  if (s.ok()) s = write_checked(kRegAccelConfig, static_cast<std::uint8_t>(a << 3), 0x18);
  if (s.ok()) s = write_checked(kRegFifoEn, kFifoEnAccelGyro);
  if (s.ok()) {
    const auto pin =
        static_cast<std::uint8_t>(int_edge == EdgeKind::kFalling ? kIntPinActiveLow : 0);
    s = write_checked(kRegIntPinCfg, pin);
  }
  if (s.ok()) s = write_checked(kRegIntEnable, kIntEnableDataReady);
  if (s.ok()) {
    const auto uc = user_ctrl();
    s = write_checked(kRegUserCtrl, static_cast<std::uint8_t>(uc | kUserCtrlFifoReset), uc);
  }
  if (!s.ok()) return s;
  accel_lsb_per_g_ = 16384.0f / static_cast<float>(1u << a);
  gyro_lsb_per_dps_ = kGyroLsbPerDps[g];
  period_ns_ = 1000000 * (static_cast<std::int64_t>(c.rate_divider) + 1);
  pending_gap_ = false;
  return Status::success();
}

Status Mpu6050::verify_configuration() {
  // PWR_MGMT_1 .. USER_CTRL: a reset leaves PWR_MGMT_1 = 0x40 (asleep) and the FIFO disabled.
  std::uint8_t uc_pm[2] = {};
  Status s = bus_.read(kRegUserCtrl, uc_pm, 2);
  if (!s.ok()) return tag(s);
  std::uint8_t fifo_en = 0;
  s = bus_.read(kRegFifoEn, &fifo_en, 1);
  if (!s.ok()) return tag(s);
  if (uc_pm[1] != kPwrPllClock)
    return fail(ErrorCode::kChipReset, kRegPwrMgmt1, kPwrPllClock, uc_pm[1]);
  if ((uc_pm[0] & kUserCtrlFifoEn) == 0) {
    return fail(ErrorCode::kChipReset, kRegUserCtrl, user_ctrl(), uc_pm[0]);
  }
  if (fifo_en != kFifoEnAccelGyro)
    return fail(ErrorCode::kChipReset, kRegFifoEn, kFifoEnAccelGyro, fifo_en);
  return Status::success();
}

Status Mpu6050::read_fifo(std::int64_t read_time_ns, ImuSample* out, std::uint16_t capacity,
                          Mpu6050FifoStatus& st) {
  st = Mpu6050FifoStatus{};
  std::uint8_t int_status = 0;
  Status s = bus_.read(kRegIntStatus, &int_status, 1);  // clears on read
  if (!s.ok()) return tag(s);
  std::uint8_t cnt[2] = {};
  s = bus_.read(kRegFifoCountH, cnt, 2);
  if (!s.ok()) return tag(s);
  const auto count = static_cast<std::uint16_t>((cnt[0] << 8) | cnt[1]);
  st.fifo_bytes = count;
  if ((int_status & kIntStatusFifoOverflow) != 0 || count > variant_.fifo_bytes) {
    // The FIFO overwrote its oldest bytes: with no packet headers the alignment is lost, so
    // drop the batch, reset the FIFO and flag the next sample.
    st.overflow = true;
    pending_gap_ = true;
    s = bus_.write(kRegUserCtrl, static_cast<std::uint8_t>(user_ctrl() | kUserCtrlFifoReset));
    return s.ok() ? Status::success() : tag(s);
  }
  const std::uint16_t packet = variant_.packet_bytes;
  const auto in_fifo = static_cast<std::uint16_t>(count / packet);
  if (capacity > kFifoBytes / packet) capacity = static_cast<std::uint16_t>(kFifoBytes / packet);
  std::uint16_t n = in_fifo;
  if (out == nullptr) capacity = 0;
  if (n > capacity) {
    n = capacity;
    st.more_pending = true;
  }
  if (n == 0) return Status::success();
  s = bus_.read(kRegFifoRw, fifo_, static_cast<std::uint16_t>(n * packet));
  if (!s.ok()) return tag(s);
  // The ICM-20602 has the temperature between accel and gyro in every packet; the others
  // read TEMP_OUT once per batch (it changes slowly).
  const bool temp_in_fifo = packet == 14;
  const int gyro_at = temp_in_fifo ? 8 : 6;
  float batch_temp_c = 0.0f;
  if (!temp_in_fifo) {
    std::uint8_t t[2] = {};
    s = bus_.read(kRegTempOutH, t, 2);
    if (!s.ok()) return tag(s);
    batch_temp_c =
        static_cast<float>(be16(t)) / variant_.temp_lsb_per_degc + variant_.temp_offset_degc;
  }
  const float accel_scale = kStandardGravityF_mps2 / accel_lsb_per_g_;
  const float rate_scale = kDegToRadF / gyro_lsb_per_dps_;
  for (std::uint16_t i = 0; i < n; ++i) {
    const std::uint8_t* p = fifo_ + i * packet;
    ImuSample& x = out[i];
    x.flags = kFlagNone;
    for (int k = 0; k < 3; ++k) {
      const std::int16_t ra = be16(p + 2 * k);
      const std::int16_t rg = be16(p + gyro_at + 2 * k);
      // Specific force: an axis pointing up reads +1 g (jumptrack's convention), no flips.
      x.accel_sensor_mps2[k] = static_cast<float>(ra) * accel_scale;
      x.rate_sensor_radps[k] = static_cast<float>(rg) * rate_scale;
      if (ra >= 32767 || ra <= -32768) x.flags |= (kFlagSaturatedAccelX << k);
      if (rg >= 32767 || rg <= -32768) x.flags |= (kFlagSaturatedRateX << k);
    }
    x.has_temperature = true;
    x.temperature_c = temp_in_fifo ? static_cast<float>(be16(p + 6)) / variant_.temp_lsb_per_degc +
                                         variant_.temp_offset_degc
                                   : batch_temp_c;
    x.time_ns = read_time_ns - static_cast<std::int64_t>(in_fifo - 1 - i) * period_ns_;
    if (pending_gap_) x.flags |= kFlagGapBefore;
    pending_gap_ = false;
    ++st.samples;
  }
  return Status::success();
}

}  // namespace jt::hal
