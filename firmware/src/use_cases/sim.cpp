// jumptrack sim as a library function (use_cases.hpp).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/host_sim/emulated_chip_source.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/recording/writer.hpp"

namespace jt::app {

Result<SimReport> simulate_recording(const SimRequest& a) {
  const AppConfig& c = a.config;
  sim::SimOptions o;
  o.motion = c.sim.motion;
  o.seed = c.sim.seed;
  o.rate_hz = c.sim.rate_hz;
  o.duration_s = c.sim.duration_s;
  o.sensor = c.sim.sensor;
  o.gravity_mps2 = c.filter.gravity_mps2;
  o.jump.count = c.sim.jumps;
  o.jump.height_m = c.sim.jump_height_m;
  o.imu.random_errors = !a.ideal;
  o.timestamp_jitter_s = c.sim.timestamp_jitter_s;
  o.drop_probability = c.sim.drop_probability;
  // --through-chip: the simulation feeds a register-level emulator and the real driver reads
  // it through the chip source (host_sim/emulated_chip_source.hpp); the recording holds what
  // the driver delivered, the truth and errors are the simulation's.
  std::unique_ptr<sim::EmulatedChipSource> chip;
  std::vector<jt::ImuSample> chip_samples;
  std::vector<hal::SourceEvent> chip_events;
  sim::Result<sim::SimResult> result;
  if (a.through_chip) {
    sim::EmulatedChipOptions eo;
    eo.sim = o;
    eo.device.chip =
        *a.through_chip == "icm42688" ? hal::ChipKind::kIcm42688 : hal::ChipKind::kMpu6050;
    eo.device.odr_hz = static_cast<std::uint32_t>(c.sim.rate_hz);
    if (static_cast<double>(eo.device.odr_hz) != c.sim.rate_hz)
      return Status::failure("--through-chip needs an integer --rate-hz the chip supports");
    auto created = sim::EmulatedChipSource::create(eo);
    if (!created.ok()) return Status(created);
    chip = std::move(created.value());
    char line[256];
    if (hal::Status s = chip->start(); !s.ok())
      return Status::failure(hal::format_status(s, line, sizeof line));
    jt::ImuSample batch[128];
    for (;;) {
      hal::SourceRead got;
      const hal::Status s = chip->read(batch, 128, 0, got);
      if (!s.ok()) return Status::failure(hal::format_status(s, line, sizeof line));
      chip_samples.insert(chip_samples.end(), batch, batch + got.samples);
      for (hal::SourceEvent e; chip->poll_event(e);) chip_events.push_back(e);
      if (got.end_of_data) break;
    }
    result.value() = chip->simulation();
  } else {
    result = sim::simulate(o);
    if (!result.ok()) return Status(result);
  }
  const sim::SimResult& r = result.value();
  const std::vector<jt::ImuSample>& imu = chip ? chip_samples : r.imu;

  rec::RecordingWriter w;  // atomic: destroyed without a successful close, nothing at a.out
  if (auto s = w.open(a.out, derived_output_options(a.overwrite, a.inputs)); !s.ok()) return s;
  Status error;  // the first failure
  auto check = [&error](const rec::Status& s) {
    if (!s.ok() && error.ok()) error = s;
    return s.ok();
  };
  bool ok = check(w.set_meta("source", chip ? "sim-through-chip" : "sim")) &&
            (!chip || check(w.set_meta("chip", chip->name()))) &&
            (!chip || check(w.set_meta("chip_lost_samples",
                                       static_cast<std::int64_t>(chip->lost_samples())))) &&
            check(w.set_meta("sim_motion", c.sim.motion)) &&
            check(w.set_meta("sensor_model", c.sim.sensor)) &&
            check(w.set_meta("nominal_rate_hz", c.sim.rate_hz)) &&
            check(w.set_meta("sim_seed", static_cast<std::int64_t>(c.sim.seed))) &&
            check(w.set_meta("gravity_mps2", r.gravity_mps2)) &&
            check(w.set_meta(rec::meta_key::kConfigToml, to_toml(c))) &&
            check(w.set_meta("software_version", software_version())) &&
            check(w.set_true_sensor_errors(r.errors));
  for (size_t i = 0; ok && i < r.jump_heights_m.size(); ++i)
    ok = check(w.set_meta("true_jump_height_" + std::to_string(i) + "_m", r.jump_heights_m[i]));
  for (size_t i = 0; ok && i < imu.size(); ++i) ok = check(w.add_imu(imu[i]));
  for (size_t i = 0; ok && i < chip_events.size(); ++i) {
    const hal::SourceEvent& e = chip_events[i];
    char text[256];
    if (e.status.ok())
      std::snprintf(text, sizeof text, "lost %u", static_cast<unsigned>(e.lost_samples));
    else
      hal::format_status(e.status, text, sizeof text);
    ok = check(w.add_event(e.time_ns, hal::source_event_name(e.kind), text));
  }
  for (size_t i = 0; ok && i < r.truth.size(); ++i) ok = check(w.add_truth(r.truth[i]));
  if (!ok) {
    w.abandon();  // removes the temporary; an existing a.out keeps what it had
    return error;
  }
  if (auto s = w.close(); !s.ok()) return s;
  SimReport report;
  report.samples = imu.size();
  report.truth_rows = r.truth.size();
  if (chip) {
    report.chip = chip->name();
    report.lost_samples = chip->lost_samples();
    report.chip_events = chip_events.size();
  }
  return report;
}

}  // namespace jt::app
