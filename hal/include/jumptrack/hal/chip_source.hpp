// Chip sources: hal::ImuSource implementations for a real chip = driver + DataReady + a small
// fixed event queue (issue 7). Each read waits for data-ready, reads the FIFO and reports
// what it saw beside the samples: FIFO overflow, timestamp gaps (> 1.5 output periods; from
// the ICM-42688-P's 16-bit FIFO timestamps where there are some), bad headers, invalid
// samples, data-ready timeouts, bus errors, and re-initialisation after repeated failures or
// after the chip reset itself. No heap and no exceptions after construction.
#pragma once

#include <cstdint>
#include <optional>

#include "jumptrack/hal/bus.hpp"
#include "jumptrack/hal/data_ready.hpp"
#include "jumptrack/hal/delay.hpp"
#include "jumptrack/hal/device_config.hpp"
#include "jumptrack/hal/i2c_bus.hpp"
#include "jumptrack/hal/icm42688.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/hal/mpu6050.hpp"
#include "jumptrack/hal/os.hpp"
#include "jumptrack/hal/spidev_bus.hpp"

namespace jt::hal {

/// Fixed-capacity FIFO of events; what does not fit is counted, not stored.
template <std::uint16_t N>
class EventQueue {
  static_assert(N > 0, "EventQueue needs room for one event");

 public:
  void push(const SourceEvent& e) {
    if (size_ == N) {
      ++dropped_;
      return;
    }
    items_[(head_ + size_) % N] = e;
    ++size_;
  }
  bool pop(SourceEvent& e) {
    if (size_ == 0) return false;
    e = items_[head_];
    head_ = static_cast<std::uint16_t>((head_ + 1) % N);
    --size_;
    return true;
  }
  std::uint16_t size() const { return size_; }
  std::uint32_t dropped() const { return dropped_; }

 private:
  SourceEvent items_[N];
  std::uint16_t head_ = 0;
  std::uint16_t size_ = 0;
  std::uint32_t dropped_ = 0;
};

/// What a chip's FIFO read gave, in the terms the source reports.
struct ChipBatch {
  std::uint16_t samples = 0;
  bool overflow = false;
  std::uint32_t overflow_lost = 0;  ///< the chip's own estimate of the samples the overflow lost
  std::uint16_t bad_headers = 0;
  std::uint16_t invalid_samples = 0;
  bool has_chip_time = false;  ///< `chip_time` holds the packets' 16-bit timestamps
};

/// The logic both chips share: waiting, events, gap detection, failure counting and
/// re-initialisation. A chip subclass supplies init / verify / read_batch.
class ChipSource : public ImuSource {
 public:
  static constexpr std::uint16_t kEventCapacity = 32;
  /// Re-check the configuration registers every this many reads (PX4 does it periodically,
  /// docs/hal.md#real-time-facts), besides after every data-ready timeout and empty read.
  static constexpr std::uint32_t kVerifyEveryReads = 256;

  Status start() override;
  /// `timeout_ms` <= 0 uses [device.data_ready] timeout_ms; at most 128 samples per call.
  Status read(ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
              SourceRead& result) override;
  bool poll_event(SourceEvent& event) override { return events_.pop(event); }
  double nominal_rate_hz() const override;
  const char* name() const override { return name_; }
  std::uint64_t lost_samples() const override { return lost_samples_; }

  std::uint32_t dropped_events() const { return events_.dropped(); }
  std::uint32_t reinitialisations() const { return reinitialisations_; }
  std::uint16_t consecutive_failures() const { return consecutive_failures_; }

 protected:
  ChipSource(RegisterBus& bus, DataReady& data_ready, const DeviceConfig& config,
             const char* chip_name);

  virtual Status init_chip() = 0;    ///< probe, reset, configure
  virtual Status verify_chip() = 0;  ///< kChipReset when the configuration is gone
  virtual Status read_batch(std::int64_t edge_time_ns, ImuSample* out, std::uint16_t capacity,
                            ChipBatch& batch, std::uint16_t* chip_time) = 0;
  virtual std::int64_t period_ns() const = 0;

  const DeviceConfig& config() const { return config_; }

 private:
  Status reinitialise(const Status& cause, std::int64_t time_ns);
  Status on_failure(const Status& cause, std::int64_t time_ns);
  Status recover(const Status& cause, std::int64_t time_ns);
  std::uint16_t max_failures() const {
    return config_.max_consecutive_failures > 0 ? config_.max_consecutive_failures
                                                : std::uint16_t{1};
  }
  void push(SourceEventKind kind, std::int64_t time_ns, std::uint32_t lost, const Status& s);
  void detect_gaps(ImuSample* out, const ChipBatch& batch);

  RegisterBus& bus_;
  DataReady& data_ready_;
  DeviceConfig config_;
  char name_[96] = {};
  EventQueue<kEventCapacity> events_;
  bool started_ = false;
  bool have_previous_ = false;
  bool gap_pending_ = false;  ///< next sample follows a re-initialisation
  std::int64_t previous_time_ns_ = 0;
  std::uint16_t previous_chip_time_ = 0;
  bool previous_chip_time_valid_ = false;
  std::int64_t last_edge_ns_ = 0;
  std::uint16_t consecutive_failures_ = 0;
  std::uint32_t reads_ = 0;
  std::uint32_t reinitialisations_ = 0;
  std::uint64_t lost_samples_ = 0;
  std::uint16_t chip_time_[icm42688::kMaxPackets] = {};
};

/// ICM-42688-P (SPI or I2C), watermark interrupt on INT1.
class Icm42688Source final : public ChipSource {
 public:
  Icm42688Source(RegisterBus& bus, DataReady& data_ready, Delay& delay, const DeviceConfig& config);
  /// Maps odr_hz / ranges / watermark of the DeviceConfig; kUnsupported names a bad value.
  static Status driver_config(const DeviceConfig& config, Icm42688Config& out);

 protected:
  Status init_chip() override;
  Status verify_chip() override { return chip_.verify_configuration(); }
  Status read_batch(std::int64_t edge_time_ns, ImuSample* out, std::uint16_t capacity,
                    ChipBatch& batch, std::uint16_t* chip_time) override;
  std::int64_t period_ns() const override { return chip_.period_ns(); }

 private:
  Icm42688 chip_;
  Icm42688Config driver_config_;
  std::uint16_t lost_counter_ = 0;
};

/// MPU-6050 (I2C) and MPU-6500 / MPU-9250 / ICM-20602 (SPI): data-ready interrupt per sample.
class MpuSource final : public ChipSource {
 public:
  MpuSource(RegisterBus& bus, DataReady& data_ready, Delay& delay, const DeviceConfig& config);
  static Status driver_config(const DeviceConfig& config, Mpu6050Config& out);

 protected:
  Status init_chip() override;
  Status verify_chip() override { return chip_.verify_configuration(); }
  Status read_batch(std::int64_t edge_time_ns, ImuSample* out, std::uint16_t capacity,
                    ChipBatch& batch, std::uint16_t* chip_time) override;
  std::int64_t period_ns() const override { return chip_.period_ns(); }

 private:
  Mpu6050 chip_;
  Mpu6050Config driver_config_;
};

/// Output period of the DeviceConfig's odr_hz (0 if odr_hz is 0).
std::int64_t config_period_ns(const DeviceConfig& config);

/// Caller-provided storage for make_chip_source: every object is built in place (no heap).
struct ChipSourceStorage {
  std::optional<SpidevBus> spi;
  std::optional<I2cDevBus> i2c;
  std::optional<GpiodDataReady> gpiod;
  std::optional<TimerDataReady> timer;
  std::optional<Icm42688Source> icm42688;
  std::optional<MpuSource> mpu;
};

/// The seams make_chip_source opens things through (the real Linux ones by default).
struct ChipSourceSeams {
  Os* os = nullptr;                 ///< nullptr: linux_os()
  GpiodApi* gpiod = nullptr;        ///< nullptr: libgpiod_api()
  MonotonicClock* clock = nullptr;  ///< nullptr: linux_clock()
  Delay* delay = nullptr;           ///< nullptr: linux_delay()
};

/// Opens the bus (spidev or i2c-dev), the data-ready (gpio line, or a timer at the watermark
/// period when gpio_chip is empty) and builds the chip source in `storage`. Does not start
/// it: call start(). nullptr and `error` (one line via format_status) on failure, e.g. an
/// unsupported chip / bus combination or a device that does not open.
ImuSource* make_chip_source(const DeviceConfig& config, ChipSourceStorage& storage, Status& error,
                            const ChipSourceSeams& seams = {});

/// "icm42688", "mpu6050", ... (the [device] chip values) and the datasheet name.
const char* chip_config_name(ChipKind chip);
const char* chip_display_name(ChipKind chip);

}  // namespace jt::hal
