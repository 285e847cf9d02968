#include "jumptrack/hal/chip_source.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace jt::hal {

namespace {
constexpr std::int64_t kChipTimeWrap_ns = 65536 * icm42688::kFifoTimestampResolution_ns;

Status unsupported(ChipKind chip, const char* device, const char* detail) {
  Status s = make_error(ErrorCode::kUnsupported, BusOp::kSetup, EINVAL, 0, device);
  s.chip = chip_display_name(chip);
  s.detail = detail;
  return s;
}

/// Samples lost between two samples `dt_ns` apart: none up to 1.5 periods, else the missing
/// ticks rounded.
std::uint32_t lost_between(std::int64_t dt_ns, std::int64_t period_ns) {
  if (period_ns <= 0 || 2 * dt_ns <= 3 * period_ns) return 0;
  const std::int64_t ticks = (dt_ns + period_ns / 2) / period_ns;
  return ticks > 1 ? static_cast<std::uint32_t>(ticks - 1) : 1u;
}
}  // namespace

const char* chip_config_name(ChipKind chip) {
  switch (chip) {
    case ChipKind::kIcm42688:
      return "icm42688";
    case ChipKind::kMpu6050:
      return "mpu6050";
    case ChipKind::kMpu6500:
      return "mpu6500";
    case ChipKind::kMpu9250:
      return "mpu9250";
    case ChipKind::kIcm20602:
      return "icm20602";
  }
  return "unknown";
}

const char* chip_display_name(ChipKind chip) {
  if (chip == ChipKind::kIcm42688) return Icm42688::kChipName;
  const MpuVariant* v = mpu_variant(chip);
  return v != nullptr ? v->name : "unknown chip";
}

std::int64_t config_period_ns(const DeviceConfig& config) {
  return config.odr_hz == 0 ? 0 : 1000000000LL / static_cast<std::int64_t>(config.odr_hz);
}

// ---------------------------------------------------------------------------------------------
// ChipSource

ChipSource::ChipSource(RegisterBus& bus, DataReady& data_ready, const DeviceConfig& config,
                       const char* chip_name)
    : bus_(bus), data_ready_(data_ready), config_(config) {
  std::snprintf(name_, sizeof name_, "%s on %s", chip_name, bus.device());
}

double ChipSource::nominal_rate_hz() const {
  const std::int64_t p = period_ns();
  return p > 0 ? 1e9 / static_cast<double>(p) : 0.0;
}

void ChipSource::push(SourceEventKind kind, std::int64_t time_ns, std::uint32_t lost,
                      const Status& s) {
  SourceEvent e;
  e.kind = kind;
  e.time_ns = time_ns;
  e.lost_samples = lost;
  e.status = s;
  events_.push(e);
}

Status ChipSource::start() {
  const Status s = init_chip();
  started_ = s.ok();
  have_previous_ = false;
  previous_chip_time_valid_ = false;
  consecutive_failures_ = 0;
  return s;
}

Status ChipSource::reinitialise(const Status& cause, std::int64_t time_ns) {
  const Status s = init_chip();
  if (!s.ok()) return s;
  ++reinitialisations_;
  consecutive_failures_ = 0;
  // The FIFO content and the chip's timestamp counter are gone: the next sample is flagged
  // and its gap is measured on the host clock.
  gap_pending_ = true;
  previous_chip_time_valid_ = false;
  push(SourceEventKind::kReinitialised, time_ns, 0, cause);
  return Status::success();
}

Status ChipSource::recover(const Status& cause, std::int64_t time_ns) {
  const Status s = reinitialise(cause, time_ns);
  if (s.ok()) return s;
  // Re-initialising failed too (e.g. the chip is gone): keep trying on the next reads, give
  // up when as many attempts again have failed.
  push(SourceEventKind::kBusError, time_ns, 0, s);
  ++consecutive_failures_;
  if (consecutive_failures_ >= 2 * max_failures()) return s;
  return Status::success();
}

Status ChipSource::on_failure(const Status& cause, std::int64_t time_ns) {
  push(SourceEventKind::kBusError, time_ns, 0, cause);
  ++consecutive_failures_;
  if (consecutive_failures_ < max_failures()) return Status::success();
  return recover(cause, time_ns);
}

void ChipSource::detect_gaps(ImuSample* out, const ChipBatch& batch) {
  const std::int64_t period = period_ns();
  for (std::uint16_t i = 0; i < batch.samples; ++i) {
    ImuSample& x = out[i];
    std::uint32_t lost = 0;
    if (have_previous_) {
      const std::int64_t host_dt = x.time_ns - previous_time_ns_;
      if (batch.has_chip_time && previous_chip_time_valid_ && host_dt < kChipTimeWrap_ns / 2) {
        // The chip's own clock (docs/hal.md#real-time-facts): exact even when the host back-dating
        // is off.
        const auto ticks = static_cast<std::uint16_t>(chip_time_[i] - previous_chip_time_);
        lost = lost_between(
            static_cast<std::int64_t>(ticks) * icm42688::kFifoTimestampResolution_ns, period);
      } else {
        lost = lost_between(host_dt, period);
      }
    }
    if (lost > 0 || gap_pending_) {
      x.flags |= kFlagGapBefore;
      if (lost > 0) push(SourceEventKind::kTimestampGap, x.time_ns, lost, Status::success());
      lost_samples_ += lost;
      gap_pending_ = false;
    }
    previous_time_ns_ = x.time_ns;
    have_previous_ = true;
    if (batch.has_chip_time) {
      previous_chip_time_ = chip_time_[i];
      previous_chip_time_valid_ = true;
    }
  }
}

Status ChipSource::read(ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                        SourceRead& result) {
  result = SourceRead{};
  if (!started_) {
    Status s = make_error(ErrorCode::kInvalidArgument, BusOp::kRead, EINVAL, 0, bus_.device());
    s.chip = name_;
    return s;
  }
  if (timeout_ms <= 0) timeout_ms = config_.data_ready.timeout_ms;
  std::int64_t edge_ns = last_edge_ns_;
  bool timed_out = false;
  Status s = data_ready_.wait(timeout_ms, edge_ns, timed_out);
  if (!s.ok()) return s;  // the gpio line itself failed: nothing to retry on the chip side
  ++reads_;
  if (timed_out) {
    push(SourceEventKind::kDataReadyTimeout, last_edge_ns_, 0, Status::success());
    // A stuck line or a chip that reset itself (its INT routing is gone with it): check.
    const Status v = verify_chip();
    if (v.code == ErrorCode::kChipReset) return recover(v, last_edge_ns_);
    if (!v.ok()) return on_failure(v, last_edge_ns_);
    return Status::success();
  }
  last_edge_ns_ = edge_ns;
  if (capacity > icm42688::kMaxPackets) capacity = icm42688::kMaxPackets;
  ChipBatch batch;
  s = read_batch(edge_ns, out, capacity, batch, chip_time_);
  if (!s.ok()) return on_failure(s, edge_ns);
  // Only delivered samples prove the chip works (a disconnected chip reads 0xFF "fine").
  if (batch.samples > 0) consecutive_failures_ = 0;
  if (batch.overflow)
    push(SourceEventKind::kFifoOverflow, edge_ns, batch.overflow_lost, Status::success());
  if (batch.bad_headers > 0) push(SourceEventKind::kBadHeader, edge_ns, 0, Status::success());
  if (batch.invalid_samples > 0) {
    push(SourceEventKind::kInvalidSample, edge_ns, batch.invalid_samples, Status::success());
  }
  detect_gaps(out, batch);
  result.samples = batch.samples;
  if (batch.samples == 0 || reads_ % kVerifyEveryReads == 0) {
    const Status v = verify_chip();
    if (v.code == ErrorCode::kChipReset) return recover(v, edge_ns);
    if (!v.ok()) return on_failure(v, edge_ns);
  }
  return Status::success();
}

// ---------------------------------------------------------------------------------------------
// ICM-42688-P

Icm42688Source::Icm42688Source(RegisterBus& bus, DataReady& data_ready, Delay& delay,
                               const DeviceConfig& config)
    : ChipSource(bus, data_ready, config, Icm42688::kChipName), chip_(bus, delay) {
  static_cast<void>(
      driver_config(config, driver_config_));  // start() checks it again and reports it
}

Status Icm42688Source::driver_config(const DeviceConfig& c, Icm42688Config& out) {
  out = Icm42688Config{};
  switch (c.odr_hz) {
    case 100:
      out.odr = Icm42688Odr::k100Hz;
      break;
    case 200:
      out.odr = Icm42688Odr::k200Hz;
      break;
    case 500:
      out.odr = Icm42688Odr::k500Hz;
      break;
    case 1000:
      out.odr = Icm42688Odr::k1kHz;
      break;
    case 2000:
      out.odr = Icm42688Odr::k2kHz;
      break;
    default:
      return unsupported(c.chip, c.path, "odr_hz must be 100, 200, 500, 1000 or 2000");
  }
  switch (c.accel_range_g) {
    case 2:
      out.accel_range = Icm42688AccelRange::k2g;
      break;
    case 4:
      out.accel_range = Icm42688AccelRange::k4g;
      break;
    case 8:
      out.accel_range = Icm42688AccelRange::k8g;
      break;
    case 16:
      out.accel_range = Icm42688AccelRange::k16g;
      break;
    default:
      return unsupported(c.chip, c.path, "accel_range_g must be 2, 4, 8 or 16");
  }
  switch (c.gyro_range_dps) {
    case 125:
      out.gyro_range = Icm42688GyroRange::k125dps;
      break;
    case 250:
      out.gyro_range = Icm42688GyroRange::k250dps;
      break;
    case 500:
      out.gyro_range = Icm42688GyroRange::k500dps;
      break;
    case 1000:
      out.gyro_range = Icm42688GyroRange::k1000dps;
      break;
    case 2000:
      out.gyro_range = Icm42688GyroRange::k2000dps;
      break;
    default:
      return unsupported(c.chip, c.path, "gyro_range_dps must be 125, 250, 500, 1000 or 2000");
  }
  if (c.watermark_samples == 0 || c.watermark_samples > icm42688::kMaxPackets) {
    return unsupported(c.chip, c.path, "watermark_samples must be 1 to 128");
  }
  out.watermark_packets = c.watermark_samples;
  out.int_edge = c.data_ready.edge;
  return Status::success();
}

Status Icm42688Source::init_chip() {
  Status s = driver_config(config(), driver_config_);
  if (s.ok()) s = chip_.probe();
  if (s.ok()) s = chip_.reset();
  if (s.ok()) s = chip_.configure(driver_config_);
  if (s.ok()) s = chip_.read_lost_packets(lost_counter_);
  return s;
}

Status Icm42688Source::read_batch(std::int64_t edge_time_ns, ImuSample* out, std::uint16_t capacity,
                                  ChipBatch& batch, std::uint16_t* chip_time) {
  FifoReadStatus st;
  Status s = chip_.read_fifo(edge_time_ns, out, capacity, st, chip_time);
  if (!s.ok()) return s;
  batch.samples = st.samples;
  batch.overflow = st.overflow;
  batch.bad_headers = st.bad_headers;
  batch.invalid_samples = st.invalid_samples;
  batch.has_chip_time = true;
  if (st.overflow) {
    // The lost-packet counter (docs/hal.md#register-facts, 0x6C-0x6D) says how many the full FIFO
    // refused.
    std::uint16_t now = 0;
    s = chip_.read_lost_packets(now);
    if (!s.ok()) return s;
    batch.overflow_lost = static_cast<std::uint16_t>(now - lost_counter_);
    lost_counter_ = now;
    // The full FIFO refused the newest packets, so its newest one is older than the edge by
    // the refused ones (the emulator's behaviour; docs/hal.md): re-date the batch.
    const std::int64_t shift_ns =
        static_cast<std::int64_t>(batch.overflow_lost) * chip_.period_ns();
    for (std::uint16_t i = 0; i < batch.samples; ++i) out[i].time_ns -= shift_ns;
  }
  return Status::success();
}

// ---------------------------------------------------------------------------------------------
// MPU family

MpuSource::MpuSource(RegisterBus& bus, DataReady& data_ready, Delay& delay,
                     const DeviceConfig& config)
    : ChipSource(bus, data_ready, config, chip_display_name(config.chip)),
      chip_(bus, delay, config.chip) {
  static_cast<void>(
      driver_config(config, driver_config_));  // start() checks it again and reports it
}

Status MpuSource::driver_config(const DeviceConfig& c, Mpu6050Config& out) {
  out = Mpu6050Config{};
  // rate = 1 kHz / (div + 1) with the filter on (docs/hal.md#register-facts)
  if (c.odr_hz < 4 || c.odr_hz > 1000 || 1000 % c.odr_hz != 0) {
    return unsupported(c.chip, c.path,
                       "odr_hz must divide 1000 (1000, 500, 250, 200, 100, 50, ...)");
  }
  out.rate_divider = static_cast<std::uint8_t>(1000 / c.odr_hz - 1);
  switch (c.accel_range_g) {
    case 2:
      out.accel_range = Mpu6050AccelRange::k2g;
      break;
    case 4:
      out.accel_range = Mpu6050AccelRange::k4g;
      break;
    case 8:
      out.accel_range = Mpu6050AccelRange::k8g;
      break;
    case 16:
      out.accel_range = Mpu6050AccelRange::k16g;
      break;
    default:
      return unsupported(c.chip, c.path, "accel_range_g must be 2, 4, 8 or 16");
  }
  switch (c.gyro_range_dps) {
    case 250:
      out.gyro_range = Mpu6050GyroRange::k250dps;
      break;
    case 500:
      out.gyro_range = Mpu6050GyroRange::k500dps;
      break;
    case 1000:
      out.gyro_range = Mpu6050GyroRange::k1000dps;
      break;
    case 2000:
      out.gyro_range = Mpu6050GyroRange::k2000dps;
      break;
    default:
      return unsupported(c.chip, c.path, "gyro_range_dps must be 250, 500, 1000 or 2000");
  }
  if (c.watermark_samples == 0 || c.watermark_samples > 64) {
    return unsupported(c.chip, c.path, "watermark_samples must be 1 to 64");
  }
  return Status::success();
}

Status MpuSource::init_chip() {
  Status s = driver_config(config(), driver_config_);
  if (s.ok()) s = chip_.probe();
  if (s.ok()) s = chip_.reset();
  if (s.ok()) s = chip_.configure(driver_config_, config().data_ready.edge);
  return s;
}

Status MpuSource::read_batch(std::int64_t edge_time_ns, ImuSample* out, std::uint16_t capacity,
                             ChipBatch& batch, std::uint16_t*) {
  Mpu6050FifoStatus st;
  const Status s = chip_.read_fifo(edge_time_ns, out, capacity, st);
  if (!s.ok()) return s;
  batch.samples = st.samples;
  batch.overflow = st.overflow;
  // The batch is dropped on overflow (no headers to realign): at least that many are lost;
  // the host-clock gap at the next sample gives the count.
  if (st.overflow) batch.overflow_lost = st.fifo_bytes / chip_.variant().packet_bytes;
  return Status::success();
}

// ---------------------------------------------------------------------------------------------
// Factory

ImuSource* make_chip_source(const DeviceConfig& config, ChipSourceStorage& storage, Status& error,
                            const ChipSourceSeams& seams) {
  Os& os = seams.os != nullptr ? *seams.os : linux_os();
  GpiodApi& gpio = seams.gpiod != nullptr ? *seams.gpiod : libgpiod_api();
  MonotonicClock& clock = seams.clock != nullptr ? *seams.clock : linux_clock();
  Delay& delay = seams.delay != nullptr ? *seams.delay : linux_delay();
  error = Status::success();

  const MpuVariant* mpu = mpu_variant(config.chip);
  const bool icm = config.chip == ChipKind::kIcm42688;
  if (!icm && mpu == nullptr) {
    error = unsupported(config.chip, config.path,
                        "unknown chip: use icm42688, mpu6050, mpu6500, mpu9250 or icm20602");
    return nullptr;
  }
  if (mpu != nullptr && mpu->spi && config.bus != BusKind::kSpi) {
    error = unsupported(
        config.chip, config.path,
        "this chip is driven over SPI only: set bus = \"spi\" and a /dev/spidevB.C path");
    return nullptr;
  }
  if (mpu != nullptr && !mpu->spi && config.bus != BusKind::kI2c) {
    error =
        unsupported(config.chip, config.path,
                    "the MPU-6050 has no SPI interface: set bus = \"i2c\" and a /dev/i2c-N path");
    return nullptr;
  }
  // Validate the rates and ranges before opening anything.
  Icm42688Config icm_cfg;
  Mpu6050Config mpu_cfg;
  error = icm ? Icm42688Source::driver_config(config, icm_cfg)
              : MpuSource::driver_config(config, mpu_cfg);
  if (!error.ok()) return nullptr;

  RegisterBus* bus = nullptr;
  if (config.bus == BusKind::kSpi) {
    SpiConfig sc;
    sc.device = config.path;
    sc.mode = config.spi_mode;
    sc.speed_hz = config.spi_speed_hz;
    storage.spi.emplace(os, sc);
    error = storage.spi->open();
    bus = &*storage.spi;
  } else {
    I2cConfig ic;
    ic.device = config.path;
    ic.address = config.i2c_address;
    storage.i2c.emplace(os, ic);
    error = storage.i2c->open();
    bus = &*storage.i2c;
  }
  if (!error.ok()) return nullptr;

  DataReady* dr = nullptr;
  const std::int64_t period = config_period_ns(config);
  if (config.data_ready.gpio_chip[0] != '\0') {
    // The ICM's watermark interrupt fires once per batch; the MPUs pulse per sample.
    const std::uint16_t edges = icm ? std::uint16_t{1} : config.watermark_samples;
    storage.gpiod.emplace(gpio, config.data_ready, edges);
    error = storage.gpiod->open();
    if (!error.ok()) return nullptr;
    dr = &*storage.gpiod;
  } else {
    storage.timer.emplace(clock, period * config.watermark_samples);
    dr = &*storage.timer;
  }
  if (icm) {
    storage.icm42688.emplace(*bus, *dr, delay, config);
    return &*storage.icm42688;
  }
  storage.mpu.emplace(*bus, *dr, delay, config);
  return &*storage.mpu;
}

}  // namespace jt::hal
