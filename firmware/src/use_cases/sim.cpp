// jumptrack sim as a library function (use_cases.hpp).
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "jumptrack/app/sample_source.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/host_sim/emulated_chip_source.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/recording/writer.hpp"

namespace jt::app {

namespace {

std::int64_t to_ns(double t_s) { return std::llround(t_s * 1e9); }

// One truth_jump row from the simulator's truth of a jump (sigmas NaN: truth is exact).
rec::JumpRow truth_jump_row(const sim::JumpEvent& e, std::int64_t jump_id, double gravity_mps2) {
  rec::JumpRow row;
  row.jump_id = jump_id;
  row.takeoff_ns = to_ns(e.takeoff_s);
  row.landing_ns = to_ns(e.touchdown_s);
  row.start_ns = to_ns(e.start_s);
  row.lowest_ns = to_ns(e.lowest_s);
  row.end_ns = to_ns(e.end_s);
  row.kind = e.kind;
  row.flight_time_s = e.flight_time_s;
  row.height_flight_m = gravity_mps2 * e.flight_time_s * e.flight_time_s / 8.0;
  row.height_velocity_m = e.takeoff_velocity_mps * e.takeoff_velocity_mps / (2.0 * gravity_mps2);
  row.apex_rise_m = e.apex_rise_m;
  row.takeoff_velocity_mps = e.takeoff_velocity_mps;
  row.countermovement_depth_m = e.countermovement_depth_m;
  row.peak_landing_accel_mps2 = e.peak_specific_force_mps2;
  row.contact_time_s = e.contact_time_s;
  row.rsi =
      std::isnan(e.contact_time_s) ? rec::JumpRow::kNaN : row.height_flight_m / e.contact_time_s;
  row.horizontal_displacement_m = e.horizontal_displacement_m;
  row.landing_saturated = e.landing_saturated;
  row.smoothed = false;
  return row;
}

}  // namespace

Result<SimReport> simulate_recording(const SimRequest& a) {
  const AppConfig& c = a.config;
  // The same mapping as `run --source sim:*` (sample_source.cpp), [sim.jump] included.
  sim::SimOptions o = sim_options_for_run(c, c.sim.motion, 0.0);
  o.imu.random_errors = !a.ideal;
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
    // The simulator refuses only option values: a usage error (exit 2) naming the option.
    if (!result.ok())
      return Status::failure(
          ErrorCode::kUsage,
          result.message() + " (the [sim] / [sim.jump] keys, docs/simulator.md)");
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
  for (size_t i = 0; ok && i < r.jumps.size(); ++i)
    ok = check(
        w.add_truth_jump(truth_jump_row(r.jumps[i], static_cast<std::int64_t>(i), r.gravity_mps2)));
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
