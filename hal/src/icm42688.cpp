#include "jumptrack/hal/icm42688.hpp"
#include "jumptrack/core/constants.hpp"

#include <cerrno>

namespace jt::hal {

using namespace icm42688;

namespace {
// FIFO packets carry an s8 temperature: degC = raw / 2.07 + 25 (PX4
// InvenSense_ICM42688P_registers.hpp; docs/hal.md#register-facts gives only the 16-bit raw / 132.48
// + 25).
constexpr float kFifoTempLsbPerDegC = 2.07f;
constexpr float kTempOffsetDegC = 25.0f;
constexpr std::uint32_t kResetWait_us =
    1000;  // docs/hal.md#register-facts: wait 1 ms after soft reset
constexpr std::uint32_t kPowerOnWait_us =
    200;  // docs/hal.md#register-facts: 200 us before the next write
constexpr int kResetPolls = 3;

std::int16_t be16(const std::uint8_t* p) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>((p[0] << 8) | p[1]));
}

std::int64_t odr_period_ns(Icm42688Odr odr) {
  switch (odr) {
    case Icm42688Odr::k2kHz:
      return 500000;
    case Icm42688Odr::k1kHz:
      return 1000000;
    case Icm42688Odr::k500Hz:
      return 2000000;
    case Icm42688Odr::k200Hz:
      return 5000000;
    case Icm42688Odr::k100Hz:
      return 10000000;
  }
  return 0;
}

bool valid_ranges(const Icm42688Config& c) {
  return static_cast<std::uint8_t>(c.accel_range) <= 3 &&
         static_cast<std::uint8_t>(c.gyro_range) <= 4;
}
}  // namespace

Status Icm42688::tag(Status s) const {
  s.chip = kChipName;
  return s;
}

Status Icm42688::fail(ErrorCode code, std::uint8_t reg, std::uint8_t expected,
                      std::uint8_t actual) const {
  Status s = make_error(code, BusOp::kRead, 0, reg, bus_.device());
  s.expected = expected;
  s.actual = actual;
  return tag(s);
}

Status Icm42688::probe() {
  std::uint8_t id = 0;
  Status s = bus_.read(kRegWhoAmI, &id, 1);
  if (!s.ok()) return tag(s);
  if (id == 0xFF) return fail(ErrorCode::kDisconnected, kRegWhoAmI, kWhoAmIValue, id);
  if (id != kWhoAmIValue) return fail(ErrorCode::kWrongId, kRegWhoAmI, kWhoAmIValue, id);
  return Status::success();
}

Status Icm42688::reset() {
  Status s = bus_.write(kRegBankSel, 0);
  if (s.ok()) s = bus_.write(kRegDeviceConfig, 0x01);
  if (!s.ok()) return tag(s);
  std::uint8_t st = 0;
  for (int i = 0; i < kResetPolls; ++i) {
    delay_.sleep_us(kResetWait_us);
    s = bus_.read(kRegIntStatus, &st, 1);
    if (!s.ok()) return tag(s);
    if ((st & kIntStatusResetDone) != 0) break;
  }
  if ((st & kIntStatusResetDone) == 0) {
    return fail(ErrorCode::kResetTimeout, kRegIntStatus, kIntStatusResetDone, st);
  }
  std::uint8_t cfg1 = 0;
  s = bus_.read(kRegIntConfig1, &cfg1, 1);
  if (!s.ok()) return tag(s);
  s = write_checked(kRegIntConfig1, static_cast<std::uint8_t>(cfg1 & ~kIntConfig1AsyncReset));
  if (!s.ok()) return s;
  pending_gap_ = false;
  seen_valid_ = false;
  return Status::success();
}

Status Icm42688::write_checked(std::uint8_t reg, std::uint8_t value) {
  Status s = bus_.write(reg, value);
  if (!s.ok()) return tag(s);
  std::uint8_t back = 0;
  s = bus_.read(reg, &back, 1);
  if (!s.ok()) return tag(s);
  if (back != value) return fail(ErrorCode::kConfigMismatch, reg, value, back);
  return Status::success();
}

Status Icm42688::configure(const Icm42688Config& c) {
  const std::int64_t period = odr_period_ns(c.odr);
  if (period == 0 || !valid_ranges(c) || c.watermark_packets == 0 ||
      c.watermark_packets > kMaxPackets) {
    return tag(make_error(ErrorCode::kInvalidArgument, BusOp::kWrite, EINVAL, 0, bus_.device()));
  }
  const auto odr = static_cast<std::uint8_t>(c.odr);
  const auto gyro_fs = static_cast<std::uint8_t>(c.gyro_range);
  const auto accel_fs = static_cast<std::uint8_t>(c.accel_range);
  const auto wm_bytes = static_cast<std::uint16_t>(c.watermark_packets * kPacketBytes);
  Status s = write_checked(kRegGyroConfig0, static_cast<std::uint8_t>((gyro_fs << 5) | odr));
  if (s.ok()) s = write_checked(kRegAccelConfig0, static_cast<std::uint8_t>((accel_fs << 5) | odr));
  if (s.ok()) s = write_checked(kRegFifoConfig1, kFifoConfig1AccelGyroTemp);
  // watermark: bytes, 12 bits, little-endian
  if (s.ok()) s = write_checked(kRegFifoConfig2, static_cast<std::uint8_t>(wm_bytes & 0xFF));
  if (s.ok()) s = write_checked(kRegFifoConfig3, static_cast<std::uint8_t>((wm_bytes >> 8) & 0x0F));
  if (s.ok()) s = write_checked(kRegFifoConfig, kFifoConfigStream);
  if (s.ok()) {
    // The default is active low (docs/hal.md#register-facts): active high for a rising-edge
    // request.
    const auto polarity =
        static_cast<std::uint8_t>(c.int_edge == EdgeKind::kRising ? kIntConfigActiveHigh : 0);
    s = write_checked(kRegIntConfig, static_cast<std::uint8_t>(kIntConfigPushPull | polarity));
  }
  if (s.ok()) s = write_checked(kRegIntSource0, int_source0_);
  if (s.ok()) {
    s = bus_.write(kRegPwrMgmt0, kPwrMgmt0LowNoise);
    if (!s.ok()) return tag(s);
    delay_.sleep_us(kPowerOnWait_us);
    std::uint8_t back = 0;
    s = bus_.read(kRegPwrMgmt0, &back, 1);
    if (!s.ok()) return tag(s);
    if (back != kPwrMgmt0LowNoise) {
      return fail(ErrorCode::kConfigMismatch, kRegPwrMgmt0, kPwrMgmt0LowNoise, back);
    }
    s = bus_.write(kRegSignalPathReset, kSignalPathFifoFlush);
    if (!s.ok()) return tag(s);
  }
  if (!s.ok()) return s;
  // 16-bit FIFO data: 2048 LSB/g at +-16 g and 16.384 LSB/dps at +-2000 dps, doubling per step.
  accel_lsb_per_g_ = 2048.0f * static_cast<float>(1u << accel_fs);
  gyro_lsb_per_dps_ = 16.384f * static_cast<float>(1u << gyro_fs);
  period_ns_ = period;
  pending_gap_ = false;
  seen_valid_ = false;
  return Status::success();
}

Status Icm42688::verify_configuration() {
  std::uint8_t v = 0;
  Status s = bus_.read(kRegFifoConfig, &v, 1);
  if (!s.ok()) return tag(s);
  if (v != kFifoConfigStream)
    return fail(ErrorCode::kChipReset, kRegFifoConfig, kFifoConfigStream, v);
  s = bus_.read(kRegPwrMgmt0, &v, 1);
  if (!s.ok()) return tag(s);
  if (v != kPwrMgmt0LowNoise)
    return fail(ErrorCode::kChipReset, kRegPwrMgmt0, kPwrMgmt0LowNoise, v);
  s = bus_.read(kRegIntSource0, &v, 1);
  if (!s.ok()) return tag(s);
  if (v != int_source0_) return fail(ErrorCode::kChipReset, kRegIntSource0, int_source0_, v);
  return Status::success();
}

Status Icm42688::read_lost_packets(std::uint16_t& lost) {
  std::uint8_t b[2] = {};
  Status s = bus_.read(kRegFifoLostPkt0, b, 2);
  if (!s.ok()) return tag(s);
  lost = static_cast<std::uint16_t>(b[0] | (b[1] << 8));
  return Status::success();
}

bool Icm42688::convert(const std::uint8_t* p, ImuSample& s) const {
  // Packet: header, accel 3 x be16, gyro 3 x be16, s8 temperature, be16 timestamp.
  std::int16_t a[3];
  std::int16_t g[3];
  for (int i = 0; i < 3; ++i) {
    a[i] = be16(p + 1 + 2 * i);
    g[i] = be16(p + 7 + 2 * i);
    if (a[i] == kInvalid || g[i] == kInvalid) return false;
  }
  // Chip frame is right-handed (x forward, y left, z up, PX4) and the accelerometer reads
  // specific force: an axis pointing up reads +1 g, jumptrack's convention, so no sign flips.
  const float accel_scale = kStandardGravityF_mps2 / accel_lsb_per_g_;
  const float rate_scale = kDegToRadF / gyro_lsb_per_dps_;
  s.flags = kFlagNone;
  for (int i = 0; i < 3; ++i) {
    s.accel_sensor_mps2[i] = static_cast<float>(a[i]) * accel_scale;
    s.rate_sensor_radps[i] = static_cast<float>(g[i]) * rate_scale;
    if (a[i] >= 32767 || a[i] <= -32767) s.flags |= (kFlagSaturatedAccelX << i);
    if (g[i] >= 32767 || g[i] <= -32767) s.flags |= (kFlagSaturatedRateX << i);
  }
  const auto t = static_cast<std::int8_t>(p[13]);
  s.temperature_c = static_cast<float>(t) / kFifoTempLsbPerDegC + kTempOffsetDegC;
  s.has_temperature = true;
  return true;
}

Status Icm42688::read_fifo(std::int64_t read_time_ns, ImuSample* out, std::uint16_t capacity,
                           FifoReadStatus& st, std::uint16_t* fifo_timestamps) {
  st = FifoReadStatus{};
  // One burst: INT_STATUS (clears on read), FIFO_COUNT big-endian in bytes.
  std::uint8_t head[3] = {};
  Status s = bus_.read(kRegIntStatus, head, 3);
  if (!s.ok()) return tag(s);
  const auto count = static_cast<std::uint16_t>((head[1] << 8) | head[2]);
  st.fifo_bytes = count;
  st.overflow = (head[0] & kIntStatusFifoFull) != 0 || count >= kFifoBytes;
  const std::uint16_t in_fifo =
      static_cast<std::uint16_t>((count > kFifoBytes ? kFifoBytes : count) / kPacketBytes);
  std::uint16_t n = in_fifo;
  if (out == nullptr) capacity = 0;
  if (n > capacity) {
    n = capacity;
    st.more_pending = true;
  }
  if (n > 0) {
    s = bus_.read(kRegFifoData, fifo_, static_cast<std::uint16_t>(n * kPacketBytes));
    if (!s.ok()) return tag(s);
  }
  for (std::uint16_t i = 0; i < n; ++i) {
    const std::uint8_t* p = fifo_ + i * kPacketBytes;
    const std::uint8_t h = p[0];
    if ((h & kHeaderEmpty) != 0 ||
        (h & (kHeaderAccel | kHeaderGyro)) != (kHeaderAccel | kHeaderGyro) ||
        (h & kHeader20Bit) != 0) {
      // Unexpected header: packet boundaries are lost, so drop the rest and resynchronise.
      ++st.bad_headers;
      pending_gap_ = true;
      st.more_pending = false;
      s = bus_.write(kRegSignalPathReset, kSignalPathFifoFlush);
      if (!s.ok()) return tag(s);
      break;
    }
    ImuSample& sample = out[st.samples];
    if (!convert(p, sample)) {
      ++st.invalid_samples;
      if (seen_valid_) pending_gap_ = true;  // -32768 before the first valid one is start-up
      continue;
    }
    // The newest packet in the FIFO (index in_fifo - 1) is taken to be at read_time_ns.
    sample.time_ns = read_time_ns - static_cast<std::int64_t>(in_fifo - 1 - i) * period_ns_;
    if (pending_gap_) sample.flags |= kFlagGapBefore;
    if (fifo_timestamps != nullptr) {
      fifo_timestamps[st.samples] = static_cast<std::uint16_t>((p[14] << 8) | p[15]);
    }
    pending_gap_ = false;
    seen_valid_ = true;
    ++st.samples;
  }
  // Stream-mode overflow loses packets after the FIFO's content: the gap is before the
  // next sample read (assumption, matches the emulator; see docs/hal.md).
  if (st.overflow) pending_gap_ = true;
  return Status::success();
}

}  // namespace jt::hal
