// jumptrack sim: the options into the configuration's [sim], app::simulate_recording, its report.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "jumptrack/app/use_cases.hpp"

namespace jt::cli {
namespace {

struct SimArgs {
  std::vector<std::string> overrides;  ///< --set KEY=VALUE
  std::string motion, out, config;
  std::optional<std::uint64_t> seed;
  std::optional<double> rate_hz, duration_s, jump_height_m, jitter_s, drop_probability;
  std::optional<std::string> sensor;
  std::optional<std::string> through_chip;
  std::optional<std::string> jump_type, mount;  ///< [sim.jump] type and mount
  std::optional<int> jumps;
  bool overwrite = false;
  bool ideal = false;
};

int run_sim(const SimArgs& a) {
  // The numeric options are [sim] keys: applied as --set after the user's, so that the one table
  // of accepted ranges checks them too (docs/configuration.md#accepted-ranges-and-limits).
  std::vector<std::string> overrides = a.overrides;
  auto set = [&](const char* key, const std::optional<double>& v) {
    if (!v) return;
    char value[64];
    for (int digits = 6; digits <= 17; ++digits) {  // the shortest text that reads back exactly
      std::snprintf(value, sizeof value, "%.*g", digits, *v);
      if (std::strtod(value, nullptr) == *v) break;
    }
    overrides.push_back(std::string(key) + "=" + value);
  };
  set("sim.rate_hz", a.rate_hz);
  set("sim.duration_s", a.duration_s);
  set("sim.jump_height_m", a.jump_height_m);
  set("sim.timestamp_jitter_s", a.jitter_s);
  set("sim.drop_probability", a.drop_probability);
  if (a.jumps) overrides.push_back("sim.jumps=" + std::to_string(*a.jumps));
  if (a.jump_type) overrides.push_back("sim.jump.type=\"" + *a.jump_type + "\"");
  if (a.mount) overrides.push_back("sim.jump.mount=\"" + *a.mount + "\"");
  auto cfg = config_or_report(a.config, overrides);
  if (!cfg) return kExitUsage;
  app::AppConfig& c = *cfg;
  c.sim.motion = a.motion;
  if (a.seed) c.sim.seed = *a.seed;
  if (a.sensor)
    c.sim.sensor = *a.sensor;
  else if (a.through_chip)
    c.sim.sensor = *a.through_chip;  // the chip's noise profile

  app::SimRequest r;
  r.out = a.out;
  r.config = c;
  r.ideal = a.ideal;
  r.through_chip = a.through_chip;
  r.overwrite = a.overwrite;
  r.inputs = {a.config};
  const auto report = app::simulate_recording(r);
  if (!report.ok()) return fail(report);
  const app::SimReport& s = report.value();
  std::printf("wrote %s: %zu samples (%.1f s at %.0f Hz, %s, sensor %s, seed %llu)\n",
              a.out.c_str(), s.samples, static_cast<double>(s.samples) / c.sim.rate_hz,
              c.sim.rate_hz, c.sim.motion.c_str(), c.sim.sensor.c_str(),
              static_cast<unsigned long long>(c.sim.seed));
  if (!s.chip.empty()) {
    std::printf("through %s: %zu of %zu simulated samples, %llu lost, %zu events\n", s.chip.c_str(),
                s.samples, s.truth_rows, static_cast<unsigned long long>(s.lost_samples),
                s.chip_events);
  }
  return 0;
}

}  // namespace

Command add_sim(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* sub =
      app.add_subcommand("sim", "Simulate a JumpSensor recording (motion, truth, sensor errors)");
  sub->add_option("motion", a->motion, "cube | jump | static")
      ->required()
      ->check(CLI::IsMember({"cube", "jump", "static"}));
  sub->add_option("-o,--output", a->out, "output recording (.db)")->required();
  sub->add_option("--config", a->config, "TOML configuration ([sim] section)")
      ->check(CLI::ExistingFile);
  add_set_option(sub, a->overrides);
  sub->add_option("--seed", a->seed, "random seed (same seed, same recording)");
  sub->add_option("--rate-hz", a->rate_hz, "sample rate (default 1000)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--duration-s", a->duration_s, "length (default: the motion's own)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--sensor", a->sensor, "mpu6050 | icm42688")
      ->check(CLI::IsMember({"mpu6050", "icm42688"}));
  sub->add_option("--jumps", a->jumps, "number of jumps (jump)")->check(CLI::PositiveNumber);
  sub->add_option("--jump-height-m", a->jump_height_m, "jump height (jump, default 0.3)")
      ->check(CLI::PositiveNumber);
  sub->add_option("--jump-type", a->jump_type,
                  "jump: cmj (default) | squat | hops | drop | series (sim.jump.type)")
      ->check(CLI::IsMember({"cmj", "squat", "hops", "drop", "series"}));
  sub->add_option("--mount", a->mount,
                  "jump: where the sensor is: sacrum (default) | chest | phone | shank | foot "
                  "(shank and foot: cmj, squat, hops)")
      ->check(CLI::IsMember({"sacrum", "chest", "phone", "shank", "foot"}));
  sub->add_option("--jitter-s", a->jitter_s, "1-sigma timestamp error (default 0)")
      ->check(CLI::NonNegativeNumber);
  sub->add_option("--drop-probability", a->drop_probability,
                  "probability that a sample is lost (default 0)")
      ->check(CLI::Range(0.0, 0.999));
  sub->add_option(
         "--through-chip", a->through_chip,
         "record through a register-level emulated chip and the real driver: icm42688 | mpu6050")
      ->check(CLI::IsMember({"icm42688", "mpu6050"}));
  sub->add_flag("--ideal-sensor", a->ideal, "no bias, unit sensitivity (noise stays)");
  sub->add_flag("--overwrite", a->overwrite, "replace an existing output file");

  return {sub, [a] { return run_sim(*a); }};
}

}  // namespace jt::cli
