#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/host_sim/emulated_chip_source.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/recording/writer.hpp"

namespace jt::cli {
namespace {

struct SimArgs {
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
  std::string motion, out, config;
  std::optional<std::uint64_t> seed;
  std::optional<double> rate_hz, duration_s, jump_height_m, jitter_s, drop_probability;
  std::optional<std::string> sensor;
  std::optional<std::string> through_chip;
  std::optional<int> jumps;
  bool overwrite = false;
  bool ideal = false;
};

int run_sim(const SimArgs& a) {
  auto cfg = config_or_report(a.config, a.overrides);
  if (!cfg) return 1;
  app::AppConfig& c = *cfg;
  c.sim.motion = a.motion;
  if (a.seed) c.sim.seed = *a.seed;
  if (a.rate_hz) c.sim.rate_hz = *a.rate_hz;
  if (a.duration_s) c.sim.duration_s = *a.duration_s;
  if (a.sensor) c.sim.sensor = *a.sensor;
  else if (a.through_chip) c.sim.sensor = *a.through_chip;  // the chip's noise profile
  if (a.jumps) c.sim.jumps = *a.jumps;
  if (a.jump_height_m) c.sim.jump_height_m = *a.jump_height_m;
  if (a.jitter_s) c.sim.timestamp_jitter_s = *a.jitter_s;
  if (a.drop_probability) c.sim.drop_probability = *a.drop_probability;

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
    eo.device.chip = *a.through_chip == "icm42688" ? hal::ChipKind::kIcm42688 : hal::ChipKind::kMpu6050;
    eo.device.odr_hz = static_cast<std::uint32_t>(c.sim.rate_hz);
    if (static_cast<double>(eo.device.odr_hz) != c.sim.rate_hz)
      return fail("--through-chip needs an integer --rate-hz the chip supports");
    auto created = sim::EmulatedChipSource::create(eo);
    if (!created.ok) return fail(created.message);
    chip = std::move(created.value);
    if (hal::Status s = chip->start(); !s.ok()) {
      char line[256];
      return fail(hal::format_status(s, line, sizeof line));
    }
    jt::ImuSample batch[128];
    for (;;) {
      hal::SourceRead got;
      const hal::Status s = chip->read(batch, 128, 0, got);
      if (!s.ok()) {
        char line[256];
        return fail(hal::format_status(s, line, sizeof line));
      }
      chip_samples.insert(chip_samples.end(), batch, batch + got.samples);
      for (hal::SourceEvent e; chip->poll_event(e);) chip_events.push_back(e);
      if (got.end_of_data) break;
    }
    result.value = chip->simulation();
  } else {
    result = sim::simulate(o);
    if (!result.ok) return fail(result.message);
  }
  const sim::SimResult& r = result.value;
  const std::vector<jt::ImuSample>& imu = chip ? chip_samples : r.imu;

  rec::RecordingWriter w;
  if (auto s = w.open(a.out, writer_options(a.overwrite)); !s.ok) return fail(s.message);
  auto check = [](const rec::Status& s) { if (!s.ok) std::fprintf(stderr, "jumptrack: %s\n", s.message.c_str()); return s.ok; };
  bool ok = check(w.set_meta("source", chip ? "sim-through-chip" : "sim")) &&
            (!chip || check(w.set_meta("chip", chip->name()))) &&
            (!chip || check(w.set_meta("chip_lost_samples", static_cast<std::int64_t>(chip->lost_samples())))) &&
            check(w.set_meta("sim_motion", c.sim.motion)) &&
            check(w.set_meta("sensor_model", c.sim.sensor)) &&
            check(w.set_meta("nominal_rate_hz", c.sim.rate_hz)) &&
            check(w.set_meta("sim_seed", static_cast<std::int64_t>(c.sim.seed))) &&
            check(w.set_meta("gravity_mps2", r.gravity_mps2)) &&
            check(w.set_meta(rec::meta_key::kConfigToml, app::to_toml(c))) &&
            check(w.set_meta("software_version", JT_SOFTWARE_VERSION)) &&
            check(w.set_true_sensor_errors(r.errors));
  for (size_t i = 0; ok && i < r.jump_heights_m.size(); ++i)
    ok = check(w.set_meta("true_jump_height_" + std::to_string(i) + "_m", r.jump_heights_m[i]));
  for (size_t i = 0; ok && i < imu.size(); ++i) ok = check(w.add_imu(imu[i]));
  for (size_t i = 0; ok && i < chip_events.size(); ++i) {
    const hal::SourceEvent& e = chip_events[i];
    char text[256];
    if (e.status.ok()) std::snprintf(text, sizeof text, "lost %u", static_cast<unsigned>(e.lost_samples));
    else hal::format_status(e.status, text, sizeof text);
    ok = check(w.add_event(e.time_ns, hal::source_event_name(e.kind), text));
  }
  for (size_t i = 0; ok && i < r.truth.size(); ++i) ok = check(w.add_truth(r.truth[i]));
  if (!check(w.close()) || !ok) return 1;
  std::printf("wrote %s: %zu samples (%.1f s at %.0f Hz, %s, sensor %s, seed %llu)\n", a.out.c_str(),
              imu.size(), static_cast<double>(imu.size()) / c.sim.rate_hz, c.sim.rate_hz,
              c.sim.motion.c_str(), c.sim.sensor.c_str(), static_cast<unsigned long long>(c.sim.seed));
  if (chip) {
    std::printf("through %s: %zu of %zu simulated samples, %llu lost, %zu events\n", chip->name(),
                imu.size(), r.truth.size(), static_cast<unsigned long long>(chip->lost_samples()),
                chip_events.size());
  }
  return 0;
}


}  // namespace

Command add_sim(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* sub = app.add_subcommand("sim", "Simulate a JumpSensor recording (motion, truth, sensor errors)");
  sub->add_option("motion", a->motion, "cube | jump | static")->required()
      ->check(CLI::IsMember({"cube", "jump", "static"}));
  sub->add_option("-o,--output", a->out, "output recording (.db)")->required();
  sub->add_option("--config", a->config, "TOML configuration ([sim] section)")->check(CLI::ExistingFile);
  add_set_option(sub, a->overrides);
  sub->add_option("--seed", a->seed, "random seed (same seed, same recording)");
  sub->add_option("--rate-hz", a->rate_hz, "sample rate (default 1000)")->check(CLI::PositiveNumber);
  sub->add_option("--duration-s", a->duration_s, "length (default: the motion's own)")->check(CLI::NonNegativeNumber);
  sub->add_option("--sensor", a->sensor, "mpu6050 | icm42688")->check(CLI::IsMember({"mpu6050", "icm42688"}));
  sub->add_option("--jumps", a->jumps, "number of jumps (jump)")->check(CLI::PositiveNumber);
  sub->add_option("--jump-height-m", a->jump_height_m, "jump height (jump, default 0.3)")->check(CLI::PositiveNumber);
  sub->add_option("--jitter-s", a->jitter_s, "1-sigma timestamp error (default 0)")->check(CLI::NonNegativeNumber);
  sub->add_option("--drop-probability", a->drop_probability, "probability that a sample is lost (default 0)")
      ->check(CLI::Range(0.0, 0.999));
  sub->add_option("--through-chip", a->through_chip,
                  "record through a register-level emulated chip and the real driver: icm42688 | mpu6050")
      ->check(CLI::IsMember({"icm42688", "mpu6050"}));
  sub->add_flag("--ideal-sensor", a->ideal, "no bias, unit sensitivity (noise stays)");
  sub->add_flag("--overwrite", a->overwrite, "replace an existing output file");

  return {sub, [a] { return run_sim(*a); }};
}

}  // namespace jt::cli
