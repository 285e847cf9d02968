#include "jumptrack/host_sim/emulated_chip_source.hpp"

#include <chrono>
#include <optional>
#include <string>
#include <thread>

namespace jt::sim {

namespace {
// Datasheet waits cost no emulated time: the emulator resets instantly.
class NoDelay final : public jt::hal::Delay {
 public:
  void sleep_us(std::uint32_t) override {}
};

/// One output period of the emulated chip: the next simulated reading into the emulator. The
/// simulation runs ahead on its own thread; the chip waits for it only when it catches up.
template <class Emulator>
EmulatedDataReady::Tick feed(Emulator& emu, std::size_t& next, const Simulation& sim,
                             double temperature_c) {
  return [&emu, &next, &sim, temperature_c](std::int64_t& t) {
    while (next >= sim.ready()) {
      // done() before the last look at ready(): run() publishes the count, then done.
      if (sim.done() && next >= sim.ready()) return false;
      std::this_thread::sleep_for(std::chrono::microseconds(100));
    }
    const jt::ImuSample& x = sim.imu()[next];
    const double a[3] = {x.accel_sensor_mps2[0], x.accel_sensor_mps2[1], x.accel_sensor_mps2[2]};
    const double w[3] = {x.rate_sensor_radps[0], x.rate_sensor_radps[1], x.rate_sensor_radps[2]};
    emu.push_sample(a, w, temperature_c);
    t = sim.truth()[next].time_ns;
    ++next;
    return true;
  };
}
}  // namespace

struct EmulatedChipSource::Parts {
  std::optional<Icm42688Emulator> icm;
  std::optional<Mpu6050Emulator> mpu;
  std::optional<EmulatedDataReady> data_ready;
  NoDelay delay;
  std::optional<jt::hal::Icm42688Source> icm_source;
  std::optional<jt::hal::MpuSource> mpu_source;
  std::size_t next = 0;  ///< next simulation sample to push

  jt::hal::ChipSource& source() {
    if (icm_source) return *icm_source;
    return *mpu_source;
  }
  const jt::hal::ChipSource& source() const {
    if (icm_source) return *icm_source;
    return *mpu_source;
  }
};

EmulatedChipSource::~EmulatedChipSource() {
  if (maker_.joinable()) {
    sim_->cancel();
    maker_.join();
  }
}

const SimResult& EmulatedChipSource::simulation() const {
  if (maker_.joinable()) maker_.join();
  return sim_->result();
}

Result<std::unique_ptr<EmulatedChipSource>> EmulatedChipSource::create(
    const EmulatedChipOptions& options) {
  using R = Result<std::unique_ptr<EmulatedChipSource>>;
  jt::hal::DeviceConfig dev = options.device;
  const bool icm = dev.chip == jt::hal::ChipKind::kIcm42688;
  if (!icm && dev.chip != jt::hal::ChipKind::kMpu6050) {
    return Status::failure(std::string("emulated chip '") + jt::hal::chip_config_name(dev.chip) +
                           "' is not available: use icm42688 or mpu6050");
  }
  dev.bus = icm ? jt::hal::BusKind::kSpi : jt::hal::BusKind::kI2c;
  dev.data_ready.gpio_chip[0] = 'e';  // an interrupt line (emulated), not the timer
  jt::hal::Status s;
  if (icm) {
    jt::hal::Icm42688Config c;
    s = jt::hal::Icm42688Source::driver_config(dev, c);
  } else {
    jt::hal::Mpu6050Config c;
    s = jt::hal::MpuSource::driver_config(dev, c);
  }
  if (!s.ok()) {
    char line[256];
    return Status::failure(jt::hal::format_status(s, line, sizeof line));
  }

  SimOptions so = options.sim;
  so.rate_hz = static_cast<double>(dev.odr_hz);
  so.timestamp_jitter_s = 0.0;
  so.drop_probability = 0.0;
  // The emulator quantises per its register settings: feed it the unrounded readings.
  so.imu.quantize = false;
  so.imu.accel_range_g = static_cast<double>(dev.accel_range_g);
  so.imu.gyro_range_dps = static_cast<double>(dev.gyro_range_dps);
  auto sim = Simulation::create(so);
  if (!sim.ok()) return Status::failure(sim.message());

  std::unique_ptr<EmulatedChipSource> self(new EmulatedChipSource());
  self->sim_ = std::move(sim.value());
  self->parts_ = std::make_unique<Parts>();
  Parts& p = *self->parts_;
  const Simulation& r = *self->sim_;
  const double temperature_c = so.temperature_c;
  if (icm) {
    p.icm.emplace("emulated ICM-42688-P");
    p.data_ready.emplace(p.icm->faults(), feed(*p.icm, p.next, r, temperature_c));
    p.icm_source.emplace(*p.icm, *p.data_ready, p.delay, dev);
  } else {
    p.mpu.emplace("emulated MPU-6050");
    // The MPU pulses per sample: one wait is a watermark of edges.
    p.data_ready.emplace(p.mpu->faults(), feed(*p.mpu, p.next, r, temperature_c),
                         dev.watermark_samples);
    p.mpu_source.emplace(*p.mpu, *p.data_ready, p.delay, dev);
  }
  if (options.real_time) p.data_ready->set_real_time(&jt::hal::linux_clock());
  // The samples are made while the chip is read: an hour's simulation (3 s here) no longer
  // precedes the run (docs/performance.md#end-to-end).
  self->maker_ = std::thread([sim = self->sim_.get()] { sim->run(); });
  return R(std::move(self));
}

jt::hal::Status EmulatedChipSource::start() { return parts_->source().start(); }

jt::hal::Status EmulatedChipSource::read(jt::ImuSample* out, std::uint16_t capacity,
                                         std::int32_t timeout_ms, jt::hal::SourceRead& result) {
  result = jt::hal::SourceRead{};
  if (parts_->data_ready->finished()) {
    if (!end_reported_) {
      end_reported_ = true;
      end_event_pending_ = true;
    }
    result.end_of_data = true;
    return jt::Status::success();
  }
  return parts_->source().read(out, capacity, timeout_ms, result);
}

bool EmulatedChipSource::poll_event(jt::hal::SourceEvent& event) {
  jt::hal::SourceEvent e;
  while (parts_->source().poll_event(e)) {
    // The wait after the last sample ends as a timeout: that is the end of the data.
    if (e.kind == jt::hal::SourceEventKind::kDataReadyTimeout && parts_->data_ready->finished())
      continue;
    event = e;
    return true;
  }
  if (end_event_pending_) {
    end_event_pending_ = false;
    event = jt::hal::SourceEvent{};
    event.kind = jt::hal::SourceEventKind::kEndOfData;
    event.time_ns = parts_->data_ready->now_ns();
    return true;
  }
  return false;
}

double EmulatedChipSource::nominal_rate_hz() const { return parts_->source().nominal_rate_hz(); }
const char* EmulatedChipSource::name() const { return parts_->source().name(); }
std::uint64_t EmulatedChipSource::lost_samples() const { return parts_->source().lost_samples(); }

EmulatorFaults& EmulatedChipSource::faults() {
  return parts_->icm ? parts_->icm->faults() : parts_->mpu->faults();
}

jt::hal::RegisterBus& EmulatedChipSource::emulator() {
  if (parts_->icm) return *parts_->icm;
  return *parts_->mpu;
}

}  // namespace jt::sim
