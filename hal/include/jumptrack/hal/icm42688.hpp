// ICM-42688-P driver: pure logic over a RegisterBus (SPI or I2C), no heap, no exceptions.
// Register facts: docs/hal.md#register-facts "ICM-42688-P" unless a comment names another source.
#pragma once

#include <cstdint>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/hal/delay.hpp"
#include "jumptrack/hal/device_config.hpp"
#include "jumptrack/hal/imu_sample.hpp"
#include "jumptrack/hal/status.hpp"

namespace jt::hal {

namespace icm42688 {
constexpr std::uint8_t kRegDeviceConfig = 0x11;
constexpr std::uint8_t kRegIntConfig = 0x14;
constexpr std::uint8_t kRegFifoConfig = 0x16;
constexpr std::uint8_t kRegIntStatus = 0x2D;
constexpr std::uint8_t kRegFifoCountH = 0x2E;
constexpr std::uint8_t kRegFifoData = 0x30;
constexpr std::uint8_t kRegSignalPathReset = 0x4B;
constexpr std::uint8_t kRegPwrMgmt0 = 0x4E;
constexpr std::uint8_t kRegGyroConfig0 = 0x4F;
constexpr std::uint8_t kRegAccelConfig0 = 0x50;
constexpr std::uint8_t kRegFifoConfig1 = 0x5F;
constexpr std::uint8_t kRegFifoConfig2 = 0x60;  ///< watermark low byte
constexpr std::uint8_t kRegFifoConfig3 = 0x61;  ///< watermark high bits 3:0
constexpr std::uint8_t kRegIntConfig1 = 0x64;
constexpr std::uint8_t kRegIntSource0 = 0x65;
constexpr std::uint8_t kRegFifoLostPkt0 = 0x6C;  ///< 16-bit, low byte first
constexpr std::uint8_t kRegWhoAmI = 0x75;
constexpr std::uint8_t kRegBankSel = 0x76;

constexpr std::uint8_t kWhoAmIValue = 0x47;
constexpr std::uint8_t kIntStatusResetDone = 0x10;
constexpr std::uint8_t kIntStatusFifoFull =
    0x02;  ///< Linux inv_icm42600.h (not in the register sources of docs/hal.md#register-facts)
constexpr std::uint8_t kIntConfig1AsyncReset = 0x10;
constexpr std::uint8_t kSignalPathFifoFlush = 0x02;
constexpr std::uint8_t kFifoConfigStream = 0x40;
constexpr std::uint8_t kFifoConfig1AccelGyroTemp = 0x07;
constexpr std::uint8_t kPwrMgmt0LowNoise = 0x0F;  ///< gyro bits 3:2 = 3, accel bits 1:0 = 3
/// INT_CONFIG: INT1 push-pull (bit 1), active high (bit 0), pulsed (bit 2 clear); bit
/// positions from Linux inv_icm42600.h (docs/hal.md#register-facts names the register only).
constexpr std::uint8_t kIntConfigPushPull = 0x02;
constexpr std::uint8_t kIntConfigActiveHigh = 0x01;
constexpr std::uint8_t kIntSource0FifoThreshold =
    0x04;  ///< watermark to INT1 (docs/hal.md#register-facts)
/// FIFO timestamp resolution with TMST_RES = 0 (datasheet default; not in the register sources of
/// docs/hal.md#register-facts).
constexpr std::int64_t kFifoTimestampResolution_ns = 1000;

constexpr std::uint8_t kHeaderEmpty = 0x80;
constexpr std::uint8_t kHeaderAccel = 0x40;
constexpr std::uint8_t kHeaderGyro = 0x20;
constexpr std::uint8_t kHeader20Bit = 0x10;

constexpr std::uint16_t kPacketBytes = 16;
constexpr std::uint16_t kFifoBytes = 2048;
constexpr std::uint16_t kMaxPackets = kFifoBytes / kPacketBytes;
constexpr std::int16_t kInvalid = -32768;
}  // namespace icm42688

/// Full-scale codes of ACCEL_CONFIG0 / GYRO_CONFIG0 bits 7:5 (0 = largest, each step halves).
enum class Icm42688AccelRange : std::uint8_t { k16g = 0, k8g = 1, k4g = 2, k2g = 3 };
enum class Icm42688GyroRange : std::uint8_t {
  k2000dps = 0,
  k1000dps = 1,
  k500dps = 2,
  k250dps = 3,
  k125dps = 4
};
/// Output-rate codes, bits 3:0 (6 = 1 kHz per docs/hal.md#register-facts; the others from Linux
/// inv_icm42600.h).
enum class Icm42688Odr : std::uint8_t { k2kHz = 5, k1kHz = 6, k200Hz = 7, k100Hz = 8, k500Hz = 15 };

struct Icm42688Config {
  Icm42688AccelRange accel_range = Icm42688AccelRange::k16g;
  Icm42688GyroRange gyro_range = Icm42688GyroRange::k2000dps;
  Icm42688Odr odr = Icm42688Odr::k1kHz;
  std::uint16_t watermark_packets = 4;    ///< 1..128 (docs/hal.md#real-time-facts: 4-10 samples)
  EdgeKind int_edge = EdgeKind::kRising;  ///< INT1 active high for rising, low for falling
};

/// What one FIFO read found besides the samples.
struct FifoReadStatus {
  std::uint16_t samples = 0;          ///< written to the output array
  std::uint16_t fifo_bytes = 0;       ///< FIFO_COUNT at the start of the read
  bool overflow = false;              ///< FIFO_FULL or count at capacity: samples lost
  bool more_pending = false;          ///< the output array was too small for the FIFO content
  std::uint16_t bad_headers = 0;      ///< rest of the batch discarded, FIFO flushed
  std::uint16_t invalid_samples = 0;  ///< packets holding -32768 (dropped)
};

class Icm42688 {
 public:
  static constexpr const char* kChipName = "ICM-42688-P";

  Icm42688(RegisterBus& bus, Delay& delay) : bus_(bus), delay_(delay) {}

  /// WHO_AM_I must read 0x47; 0xFF means nothing answers.
  Status probe();
  /// Soft reset, RESET_DONE check, ASYNC_RESET cleared so the INT pin works.
  Status reset();
  /// Ranges, output rate, FIFO in stream mode with accel + gyro + temperature, the watermark
  /// interrupt on INT1 (polarity per `int_edge`), sensors in low-noise mode; every written
  /// register is read back. Flushes the FIFO.
  Status configure(const Icm42688Config& config);
  /// Checks that the chip still holds its configuration (FIFO_CONFIG stream mode, PWR_MGMT0
  /// low-noise, INT_SOURCE0): a chip that reset itself reads its defaults. kChipReset if not.
  Status verify_configuration();
  /// FIFO_LOST_PKT0/1: packets the full FIFO could not take.
  Status read_lost_packets(std::uint16_t& lost);
  /// Reads whole packets from the FIFO into `out` (at most `capacity`). `read_time_ns` is
  /// the time of this read (or of the data-ready edge); samples are back-dated from it by
  /// the output period, the newest packet in the FIFO taken to be at `read_time_ns`.
  /// `fifo_timestamps` (optional, `capacity` entries): the packets' 16-bit chip timestamps
  /// (kFifoTimestampResolution_ns units), one per returned sample.
  Status read_fifo(std::int64_t read_time_ns, ImuSample* out, std::uint16_t capacity,
                   FifoReadStatus& status, std::uint16_t* fifo_timestamps = nullptr);

  float accel_lsb_per_g() const { return accel_lsb_per_g_; }
  float gyro_lsb_per_dps() const { return gyro_lsb_per_dps_; }
  std::int64_t period_ns() const { return period_ns_; }

 private:
  Status fail(ErrorCode code, std::uint8_t reg, std::uint8_t expected, std::uint8_t actual) const;
  Status tag(Status s) const;
  Status write_checked(std::uint8_t reg, std::uint8_t value);
  /// Converts one 16-byte packet; false if it holds -32768 (invalid).
  bool convert(const std::uint8_t* p, ImuSample& s) const;

  RegisterBus& bus_;
  Delay& delay_;
  float accel_lsb_per_g_ = 2048.0f;
  float gyro_lsb_per_dps_ = 16.384f;
  std::int64_t period_ns_ = 1000000;
  std::uint8_t int_source0_ = icm42688::kIntSource0FifoThreshold;
  bool pending_gap_ = false;
  bool seen_valid_ = false;
  std::uint8_t fifo_[icm42688::kFifoBytes] = {};
};

}  // namespace jt::hal
