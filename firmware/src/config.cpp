#include "jumptrack/app/config.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string_view>
#include <functional>
#include <initializer_list>
#include <utility>
#include <map>
#include <sstream>
#include <vector>

namespace jt::app {

namespace {

using state::Block;

// The accepted range of every key: the single source of docs/configuration.md's range table
// (tests/app/test_config_limits.cpp checks both ways). Numbers and integers: lo..hi, each end
// open or closed; strings: at most `hi` bytes; booleans and names: their type is the range.
// NaN and infinities are outside every range.
enum class Kind : std::uint8_t { kNumber, kInteger, kTriple, kString, kBool, kName };
struct KeyRange {
  const char* key;
  Kind kind;
  double lo, hi;
  bool lo_open, hi_open;
  const char* unit;
  const char* why;
};

constexpr double kMaxSmootherCapacity = 120000;  // 2 min at 1 kHz, 1424 B each: 170 MB
constexpr double kMaxHeadroom = 60000;           // 1 min at 1 kHz: 85 MB
constexpr double kMaxPathBytes = 4096;           // PATH_MAX on Linux
constexpr double kMaxNameBytes = 64;

// clang-format off
constexpr KeyRange kRanges[] = {
  {"filter.gravity_mps2", Kind::kNumber, 9.7, 9.9, false, false, "m/s²", "Earth's surface gravity is 9.78..9.83 m/s²"},
  {"filter.process_noise.rate_walk_radps_per_sqrts", Kind::kNumber, 0, 1e5, true, false, "rad/s/√s", "a density must be > 0; above σ·√(max_conditioning_ratio / dt) the cap inflates the gyro rows (docs/filter.md)"},
  {"filter.process_noise.accel_walk_mps2_per_sqrts", Kind::kNumber, 0, 1e5, true, false, "m/s²/√s", "a density must be > 0; 1e5 is far beyond any motion"},
  {"filter.process_noise.accel_time_constant_s", Kind::kNumber, 0, 3600, false, false, "s", "0 = random walk; longer than an hour is a random walk"},
  {"filter.process_noise.vel_walk_mps_per_sqrts", Kind::kNumber, 0, 100, false, false, "m/s/√s", "0 = off"},
  {"filter.process_noise.bias_accel_walk_mps2_per_sqrts", Kind::kNumber, 0, 1, true, false, "m/s²/√s", "a density must be > 0; a bias drifting 1 m/s² per √s is no bias"},
  {"filter.process_noise.bias_rate_walk_radps_per_sqrts", Kind::kNumber, 0, 1, true, false, "rad/s/√s", "a density must be > 0"},
  {"filter.process_noise.bias_rate_walk_per_rate_per_sqrts", Kind::kNumber, 0, 1, false, false, "1/√s", "0 = off; times the rate's norm: 1 would be a 100 % scale error per √s"},
  {"filter.process_noise.scale_accel_walk_per_sqrts", Kind::kNumber, 0, 1, true, false, "1/√s", "a density must be > 0"},
  {"filter.process_noise.quat_rate_cross_term", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"filter.process_noise.noise_over_step", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"filter.measurement_noise.accel_xy_mps2", Kind::kNumber, 0, 100, true, false, "m/s²", "a σ must be > 0; 100 m/s² is 10 g of noise"},
  {"filter.measurement_noise.accel_z_mps2", Kind::kNumber, 0, 100, true, false, "m/s²", "a σ must be > 0"},
  {"filter.measurement_noise.rate_radps", Kind::kNumber, 0, 10, true, false, "rad/s", "a σ must be > 0"},
  {"filter.measurement_noise.zero_velocity_mps", Kind::kNumber, 0, 10, true, false, "m/s", "a σ must be > 0"},
  {"filter.measurement_noise.zero_velocity_lever_m", Kind::kNumber, 0, 1, false, false, "m",
   "0 = off; a foot's sensor is a few cm from where it rolls"},
  {"filter.measurement_noise.zero_rate_radps", Kind::kNumber, 0, 10, true, false, "rad/s", "a σ must be > 0"},
  {"filter.measurement_noise.fuse_zero_velocity", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"filter.measurement_noise.fuse_zero_rate", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"filter.measurement_noise.body_rest_velocity_mps", Kind::kNumber, 0, 10, true, false, "m/s", "a σ must be > 0"},
  {"filter.initial.bias_accel_mps2", Kind::kTriple, -20, 20, false, false, "m/s²", "each entry; 2 g of bias is a broken sensor"},
  {"filter.initial.bias_rate_radps", Kind::kTriple, -10, 10, false, false, "rad/s", "each entry; 570 °/s of bias is a broken sensor"},
  {"filter.initial.scale_accel", Kind::kTriple, 0.5, 2, false, false, "1", "each entry; a sensitivity off by 2x is a wrong range setting"},
  {"filter.initial.sigma_bias_accel_mps2", Kind::kTriple, 0, 20, false, false, "m/s²", "each entry; a σ is >= 0"},
  {"filter.initial.sigma_bias_rate_radps", Kind::kTriple, 0, 10, false, false, "rad/s", "each entry; a σ is >= 0"},
  {"filter.initial.sigma_scale_accel", Kind::kTriple, 0, 1, false, false, "1", "each entry; a σ is >= 0"},
  {"filter.initial.sigma_quat", Kind::kNumber, 0, 1, false, false, "1", "a σ is >= 0; a unit quaternion's entries are <= 1"},
  {"filter.initial.sigma_accel_mps2", Kind::kNumber, 0, 1000, false, false, "m/s²", "a σ is >= 0"},
  {"filter.initial.sigma_vel_mps", Kind::kNumber, 0, 1000, false, false, "m/s", "a σ is >= 0"},
  {"filter.initial.sigma_pos_m", Kind::kNumber, 0, 1e6, false, false, "m", "a σ is >= 0"},
  {"filter.initial.sigma_rate_radps", Kind::kNumber, 0, 100, false, false, "rad/s", "a σ is >= 0"},
  {"filter.safeguards.max_conditioning_ratio", Kind::kNumber, 1, 1e12, false, false, "1", "a ratio >= 1; float P holds about 7 digits"},
  {"filter.safeguards.variance_floor", Kind::kNumber, 0, 1e-2, false, false, "(state unit)²", "0 = no floor; larger would swamp the smallest σ"},
  {"filter.safeguards.max_dt_s", Kind::kNumber, 0, 60, true, false, "s", "a step must be > 0; a minute without samples is a gap"},
  {"filter.safeguards.velocity_reset_nis", Kind::kNumber, 0, 1e9, false, false, "1", "0 = off"},
  {"filter.motion.velocity_sigma_mps", Kind::kNumber, 0, 100, false, false, "m/s", "0 = off"},
  {"filter.motion.velocity_time_s", Kind::kNumber, 0, 3600, true, false, "s", "a time must be > 0 (it scales the variance)"},
  {"filter.motion.accel_gate_nis", Kind::kNumber, 0, 1e9, false, false, "1", "0 = off; 10.83 is the 99.9 % point of χ² with 1 degree of freedom"},
  {"filter.motion.accel_clip_mps2", Kind::kNumber, 0, 2000, false, false, "m/s²", "0 = off; the chip's range, e.g. 156.9 for ±16 g"},
  {"filter.motion.rate_clip_radps", Kind::kNumber, 0, 1000, false, false, "rad/s", "0 = off; the gyroscope's range, e.g. 34.9 for ±2000 °/s"},
  {"filter.motion.rate_clip_sigma_radps", Kind::kNumber, 0, 1000, true, false, "rad/s", "σ of a clipped rate row: how far beyond the range the rate may be"},
  {"rest_detector.enabled", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"rest_detector.window_samples", Kind::kInteger, 1, 256, false, false, "samples", "RestDetector::kMaxWindow, a fixed array"},
  {"rest_detector.lookahead_samples", Kind::kInteger, 0, 256, false, false, "samples", "0 = trailing window; at most RestDetector::kMaxWindow"},
  {"rest_detector.adaptive_window_samples", Kind::kInteger, 1, 4096, false, false, "samples", "RestDetector::kMaxAdaptiveWindow, a fixed array"},
  {"rest_detector.sigma_accel_mps2", Kind::kNumber, 0, 100, true, false, "m/s²", "a σ must be > 0 (it divides)"},
  {"rest_detector.sigma_rate_radps", Kind::kNumber, 0, 100, true, false, "rad/s", "a σ must be > 0 (it divides)"},
  {"rest_detector.threshold", Kind::kNumber, 0, 1e12, true, false, "1", "the statistic is >= 0: a threshold <= 0 never finds rest; pyshoe uses up to 2e8"},
  {"rest_detector.exit_factor", Kind::kNumber, 1, 1000, false, false, "1", "hysteresis: rest ends above threshold x factor, so >= 1"},
  {"rest_detector.adaptive_factor", Kind::kNumber, 0, 1e6, false, false, "1", "0 = off"},
  {"rest_detector.min_rest_s", Kind::kNumber, 0, 60, false, false, "s", "0 = at once"},
  {"rest_detector.adaptive_center_samples", Kind::kInteger, 0, 4095, false, false, "samples", "0 = trailing; RestDetector::kMaxAdaptiveWindow - 1; add it to lookahead_samples"},
  {"rest_detector.adaptive_cap_ratio", Kind::kNumber, 0, 1e12, false, false, "1", "0 = off; the adaptive bar stays below max T / ratio"},
  {"rest_detector.threshold_per_radps", Kind::kNumber, 0, 1e12, false, false, "1/(rad/s)", "0 = off; the floor rises to this x the running mean of |w|"},
  {"rest_detector.intensity_time_constant_s", Kind::kNumber, 0, 3600, true, false, "s", "> 0: the running mean's time constant"},
  {"init.align_from_rest", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"init.gyro_bias_from_first_rest", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"init.duration_s", Kind::kNumber, 0, 60, false, false, "s", "the samples are held in memory; a first rest longer than a minute adds nothing"},
  {"init.wait_for_quiet", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"init.quiet_rate_spread_radps", Kind::kNumber, 0, 10, true, false, "rad/s", "> 0: a spread is >= 0"},
  {"init.quiet_accel_spread_mps2", Kind::kNumber, 0, 100, true, false, "m/s²", "> 0: a spread is >= 0"},
  {"body_rest.enabled", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"body_rest.time_constant_s", Kind::kNumber, 0.001, 60, false, false, "s", "at least 1 ms; a minute would never see a movement end"},
  {"body_rest.window_s", Kind::kNumber, 0, 10, false, false, "s", "0 = the running statistics of time_constant_s; at most 256 samples are held"},
  {"body_rest.accel_std_mps2", Kind::kNumber, 0, 100, true, false, "m/s²", "> 0: a standard deviation bound"},
  {"body_rest.rate_std_radps", Kind::kNumber, 0, 10, true, false, "rad/s", "> 0: a standard deviation bound"},
  {"body_rest.min_rest_s", Kind::kNumber, 0, 60, false, false, "s", "0 = at once"},
  {"body_rest.lookahead_s", Kind::kNumber, 0, 0.25, false, false, "s", "held in the 256-sample delay line: 0.25 s at 1 kHz"},
  {"smoother.enabled", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"smoother.capacity_samples", Kind::kInteger, 2, kMaxSmootherCapacity, false, false, "samples", "allocated at start, 1424 B each: 120000 = 170 MB, what a 1 GB board can spare"},
  {"smoother.margin_s", Kind::kNumber, 0, 60, false, false, "s", "rest before and after a movement"},
  {"smoother.precision", Kind::kString, 0, kMaxNameBytes, false, false, "bytes", "double or float"},
  {"smoother.covariance", Kind::kString, 0, kMaxNameBytes, false, false, "bytes",
   "smoothed or filtered"},
  {"sim.motion", Kind::kString, 0, kMaxNameBytes, false, false, "bytes", "a motion name"},
  {"sim.seed", Kind::kInteger, 0, 1e15, false, false, "1", "any seed; 1e15 stays exact in every TOML reader"},
  {"sim.rate_hz", Kind::kNumber, 0, 100000, true, false, "Hz", "> 0; 100 kHz is beyond any MEMS IMU"},
  {"sim.duration_s", Kind::kNumber, 0, 86400, false, false, "s", "0 = the motion's length; a day at most (the samples are held in memory)"},
  {"sim.sensor", Kind::kString, 0, kMaxNameBytes, false, false, "bytes", "a sensor name"},
  {"sim.jumps", Kind::kInteger, 0, 1000, false, false, "1", "jumps of the jump motion"},
  {"sim.jump_height_m", Kind::kNumber, 0, 3, true, false, "m", "> 0; the high-jump record is 2.45 m"},
  {"sim.timestamp_jitter_s", Kind::kNumber, 0, 1, false, false, "s", "0 = exact timestamps"},
  {"sim.drop_probability", Kind::kNumber, 0, 1, false, true, "1", "a probability; 1 would drop everything"},
  {"sim.accel_range_g", Kind::kNumber, 0, 400, false, false, "g", "0 = the sensor profile's (16 g); chips offer 2 to 400 g (H3LIS331)"},
  {"sim.interval_mean", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"sim.jump.type", Kind::kString, 0, kMaxNameBytes, false, false, "bytes", "cmj, squat, hops, drop or series"},
  {"sim.jump.mount", Kind::kString, 0, kMaxNameBytes, false, false, "bytes", "sacrum, chest, phone, shank or foot"},
  {"sim.jump.box_height_m", Kind::kNumber, 0.1, 1, false, false, "m", "drop-jump boxes are 0.2 to 0.6 m; from above 1 m a landing injures"},
  {"sim.jump.drop_contact_s", Kind::kNumber, 0.08, 1, false, false, "s", "drop jumps touch the floor 0.2 to 0.3 s; below 0.08 s no athlete rebounds"},
  {"sim.jump.squat_hold_s", Kind::kNumber, 0.1, 10, false, false, "s", "a squat jump holds the bottom about 1 s; 10 s is a wall sit"},
  {"sim.jump.hop_contact_s", Kind::kNumber, 0.08, 1, false, false, "s", "hops touch the ground 0.15 to 0.3 s; below 0.08 s no athlete rebounds"},
  {"sim.jump.hop_depth_m", Kind::kNumber, 0.01, 0.5, false, false, "m", "the knee bend before the first hop; deeper is a countermovement jump"},
  {"sim.jump.sway", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"sim.jump.sway_m", Kind::kNumber, 0, 0.1, false, false, "m", "0 = none; quiet standing sways millimetres, 10 cm is a stagger"},
  {"sim.jump.sway_vertical_m", Kind::kNumber, 0, 0.01, false, false, "m", "0 = none; standing bobs well below 1 cm"},
  {"sim.jump.sway_angle_deg", Kind::kNumber, 0, 10, false, false, "°", "0 = none; a trunk tilting 10° RMS is not standing"},
  {"sim.jump.sway_fade_s", Kind::kNumber, 0.05, 5, false, false, "s", "shorter is a jerk; clamped to half of sim.jump.rest_s"},
  {"sim.jump.wobble", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"sim.jump.wobble_hz", Kind::kNumber, 5, 60, false, false, "Hz", "soft tissue and straps ring at 10 to 30 Hz"},
  {"sim.jump.wobble_mps2", Kind::kNumber, 0, 50, false, false, "m/s²", "0 = none; 5 g of wobble is a loose sensor"},
  {"sim.jump.wobble_decay_s", Kind::kNumber, 0.01, 1, false, false, "s", "a ringing strap dies within a second"},
  {"sim.jump.landing_peak_g", Kind::kNumber, 1.5, 50, false, false, "g", "a landing needs more than 1 g; 50 g breaks bones"},
  {"sim.jump.initial_rest_s", Kind::kNumber, 0.5, 1e5, false, false, "s", "the filter aligns on at least 0.5 s of standing"},
  {"sim.jump.rest_s", Kind::kNumber, 0.5, 1e5, false, false, "s", "standing between jumps; at least 0.5 s to count as rest"},
  {"sim.jump.squat_depth_m", Kind::kNumber, 0.01, 1, false, false, "m", "the countermovement; deeper than 1 m is no squat"},
  {"log.path", Kind::kString, 0, kMaxPathBytes, false, false, "bytes", "PATH_MAX"},
  {"log.dir", Kind::kString, 0, kMaxPathBytes, false, false, "bytes", "PATH_MAX"},
  {"log.synchronous", Kind::kString, 0, kMaxNameBytes, false, false, "bytes", "off, normal, full or extra"},
  {"log.estimate_detail", Kind::kString, 0, kMaxNameBytes, false, false, "bytes", "default or full"},
  {"log.commit_interval_s", Kind::kNumber, 0, 60, true, false, "s", "> 0; a crash loses at most one interval"},
  {"log.rotate_size_mb", Kind::kNumber, 0, 1e6, false, false, "MB", "0 = off"},
  {"log.rotate_duration_s", Kind::kNumber, 0, 1e7, false, false, "s", "0 = off"},
  {"log.min_free_mb", Kind::kNumber, 0, 1e6, false, false, "MB", "0 = no check"},
  {"run.sample_queue_capacity", Kind::kInteger, 16, 1 << 20, false, false, "samples", "48 B each: 50 MB at most"},
  {"run.estimate_queue_capacity", Kind::kInteger, 16, 1 << 20, false, false, "estimates", "224 B each: 235 MB at most"},
  {"run.event_queue_capacity", Kind::kInteger, 16, 1 << 16, false, false, "events", "events are rare"},
  {"run.smoothed_queue_capacity", Kind::kInteger, 16, 1 << 20, false, false, "rows", "the smoother waits when full"},
  {"run.smoother_headroom_samples", Kind::kInteger, 0, kMaxHeadroom, false, false, "samples", "history beyond smoother.capacity_samples, 1424 B each: 85 MB at most"},
  {"run.realtime", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"run.realtime_priority", Kind::kInteger, 1, 99, false, false, "1", "SCHED_FIFO priorities"},
  {"run.stream_rate_hz", Kind::kNumber, 0, 1000, true, false, "Hz", "> 0; a terminal reads no more"},
  {"run.calibration", Kind::kString, 0, kMaxPathBytes, false, false, "bytes", "PATH_MAX"},
  {"mounting.roll_deg", Kind::kNumber, -360, 360, false, false, "°", "one turn either way"},
  {"mounting.pitch_deg", Kind::kNumber, -360, 360, false, false, "°", "one turn either way"},
  {"mounting.yaw_deg", Kind::kNumber, -360, 360, false, false, "°", "one turn either way"},
  {"mounting.report_body_frame", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"jumps.flight_threshold_mps2", Kind::kNumber, 0, 9.8, true, true, "m/s²", "free fall reads 0; a standing sensor reads g"},
  {"jumps.min_flight_s", Kind::kNumber, 0, 2, true, false, "s", "> 0; a 2 m jump flies 1.3 s"},
  {"jumps.max_flight_s", Kind::kNumber, 0, 10, true, false, "s", "> 0; longer free fall is a dropped sensor"},
  {"jumps.max_excursion_s", Kind::kNumber, 0, 0.2, false, false, "s", "0 = any sample above the threshold lands"},
  {"jumps.max_contact_s", Kind::kNumber, 0, 5, false, false, "s", "0 = no contacts (every jump from standing)"},
  {"jumps.landing_window_s", Kind::kNumber, 0, 0.4, true, false, "s", "> 0; run --stream reports a jump this long after landing (within 0.5 s)"},
  {"jumps.fall_velocity_mps", Kind::kNumber, -5, 5, false, false, "m/s", "stepping off a box leaves at about 0 m/s"},
  {"jumps.squat_hold_s", Kind::kNumber, 0, 10, false, false, "s", "a squat jump holds the squat about 1-3 s; 0: never a squat jump"},
  {"jumps.interval_mean_samples", Kind::kBool, 0, 0, false, false, "", "true or false"},
  {"device.chip", Kind::kName, 0, 0, false, false, "", "the chips the HAL drives"},
  {"device.bus", Kind::kName, 0, 0, false, false, "", "spi or i2c"},
  {"device.path", Kind::kString, 0, 63, false, false, "bytes", "hal::DeviceConfig's fixed buffer"},
  {"device.spi_speed_hz", Kind::kInteger, 100000, 50000000, false, false, "Hz", "spidev clocks"},
  {"device.spi_mode", Kind::kInteger, 0, 3, false, false, "1", "SPI modes"},
  {"device.i2c_address", Kind::kInteger, 0x08, 0x77, false, false, "1", "7-bit addresses not reserved"},
  {"device.odr_hz", Kind::kInteger, 1, 32000, false, false, "Hz", "the chips' fastest output rate"},
  {"device.accel_range_g", Kind::kInteger, 2, 16, false, false, "g", "2, 4, 8 or 16"},
  {"device.gyro_range_dps", Kind::kInteger, 125, 2000, false, false, "°/s", "250, 500, 1000, 2000 (ICM-42688-P also 125)"},
  {"device.watermark_samples", Kind::kInteger, 1, 512, false, false, "samples", "FIFO size"},
  {"device.max_consecutive_failures", Kind::kInteger, 1, 1000, false, false, "1", "transfers"},
  {"device.data_ready.gpio_chip", Kind::kString, 0, 63, false, false, "bytes", "hal::DeviceConfig's fixed buffer"},
  {"device.data_ready.line_offset", Kind::kInteger, 0, 1023, false, false, "1", "GPIO lines of a chip"},
  {"device.data_ready.edge", Kind::kName, 0, 0, false, false, "", "rising or falling"},
  {"device.data_ready.bias", Kind::kName, 0, 0, false, false, "", "as-is, disabled, pull-up, pull-down"},
  {"device.data_ready.timeout_ms", Kind::kInteger, 1, 60000, false, false, "ms", "a minute at most"},
};
// clang-format on

const KeyRange* find_range(std::string_view key) {
  for (const KeyRange& r : kRanges)
    if (key == r.key) return &r;
  return nullptr;
}

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

/// Short text of a bound: 9.7, 120000, 1048576; round powers as 1e6, 5e7.
std::string bound_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  std::string t(buf);
  std::size_t zeros = 0;
  while (zeros < t.size() && t[t.size() - 1 - zeros] == '0') ++zeros;
  if (t.find_first_of(".e") == std::string::npos && zeros >= 5)
    t = t.substr(0, t.size() - zeros) + "e" + std::to_string(zeros);
  const std::size_t e = t.find("e+");
  if (e != std::string::npos) {
    std::size_t d = e + 2;
    while (d + 1 < t.size() && t[d] == '0') ++d;
    t = t.substr(0, e) + "e" + t.substr(d);
  }
  return t;
}

/// Shortest text that reads back as `v` ("1e+300", "nan", "-1").
std::string value_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string range_text(const KeyRange& r) {
  switch (r.kind) {
    case Kind::kBool:
      return "true or false";
    case Kind::kName:
      return "a name (see meaning)";
    case Kind::kString:
      return "at most " + bound_text(r.hi) + " bytes";
    default:
      return std::string(r.lo_open ? "(" : "[") + bound_text(r.lo) + ", " + bound_text(r.hi) +
             (r.hi_open ? ")" : "]");
  }
}

bool in_range(const KeyRange& r, double v) {
  if (!std::isfinite(v)) return false;
  if (r.lo_open ? !(v > r.lo) : !(v >= r.lo)) return false;
  if (r.hi_open ? !(v < r.hi) : !(v <= r.hi)) return false;
  return true;
}

// What reading one key found: ok, a wrong type (the binding's `expected`), or a value outside
// its range (`found` is the value as text).
struct ReadResult {
  bool ok = true;
  bool wrong_type = false;
  std::string found;
};
ReadResult ok_result() { return {}; }
ReadResult wrong_type() { return {false, true, {}}; }
ReadResult out_of_range(std::string found) { return {false, false, std::move(found)}; }

// One configuration key: how to read it from TOML, how to write it back, what it expects.
struct Binding {
  std::string expected;  ///< e.g. "a number", "true or false", "an array of 3 numbers"
  std::function<ReadResult(const toml::node&, AppConfig&, const KeyRange&)> read;
  std::function<std::string(const AppConfig&)> write;
};

template <typename Get>
Binding number_key(Get get) {
  return {"a number",
          [get](const toml::node& n, AppConfig& c, const KeyRange& r) {
            auto v = n.value<double>();
            if (!v) return wrong_type();
            if (!in_range(r, *v)) return out_of_range(value_text(*v));
            get(c) = *v;
            return ok_result();
          },
          [get](const AppConfig& c) { return fmt(get(const_cast<AppConfig&>(c))); }};
}

template <typename Get>
Binding bool_key(Get get) {
  return {"true or false",
          [get](const toml::node& n, AppConfig& c, const KeyRange&) {
            auto v = n.value_exact<bool>();
            if (!v) return wrong_type();
            get(c) = *v;
            return ok_result();
          },
          [get](const AppConfig& c) { return get(const_cast<AppConfig&>(c)) ? "true" : "false"; }};
}

/// An integer, checked against its range before the cast (no silent wrap).
template <typename T, typename Get>
Binding integer_key(Get get) {
  return {"an integer",
          [get](const toml::node& n, AppConfig& c, const KeyRange& r) {
            auto v = n.value_exact<std::int64_t>();
            if (!v) return wrong_type();
            if (!in_range(r, static_cast<double>(*v))) return out_of_range(std::to_string(*v));
            get(c) = static_cast<T>(*v);
            return ok_result();
          },
          [get](const AppConfig& c) {
            return std::to_string(static_cast<std::int64_t>(get(const_cast<AppConfig&>(c))));
          }};
}

template <typename Get>
Binding string_key(Get get) {
  return {"a string",
          [get](const toml::node& n, AppConfig& c, const KeyRange& r) {
            auto v = n.value_exact<std::string>();
            if (!v) return wrong_type();
            if (static_cast<double>(v->size()) > r.hi)
              return out_of_range("a string of " + std::to_string(v->size()) + " bytes");
            get(c) = *v;
            return ok_result();
          },
          [get](const AppConfig& c) { return toml_quote(get(const_cast<AppConfig&>(c))); }};
}

/// Three entries of a double array (value or sigma of one 3-entry block of the initial state).
Binding triple_key(double* (*get)(AppConfig&)) {
  return {"an array of 3 numbers",
          [get](const toml::node& n, AppConfig& c, const KeyRange& r) {
            const toml::array* a = n.as_array();
            if (!a || a->size() != 3) return wrong_type();
            double tmp[3];
            for (size_t i = 0; i < 3; ++i) {
              auto v = (*a)[i].value<double>();
              if (!v) return wrong_type();
              if (!in_range(r, *v))
                return out_of_range("entry " + std::to_string(i + 1) + " = " + value_text(*v));
              tmp[i] = *v;
            }
            double* dst = get(c);
            for (int i = 0; i < 3; ++i) dst[i] = tmp[i];
            return ok_result();
          },
          [get](const AppConfig& c) {
            const double* v = get(const_cast<AppConfig&>(c));
            return "[" + fmt(v[0]) + ", " + fmt(v[1]) + ", " + fmt(v[2]) + "]";
          }};
}

/// One number applied to every sigma of a block of the initial state (q, a, v, p, w).
template <int N>
Binding block_sigma_key(InitialBlock<N>& (*get)(AppConfig&)) {
  return {"a number",
          [get](const toml::node& n, AppConfig& c, const KeyRange& r) {
            auto v = n.value<double>();
            if (!v) return wrong_type();
            if (!in_range(r, *v)) return out_of_range(value_text(*v));
            for (double& s : get(c).sigma) s = *v;
            return ok_result();
          },
          [get](const AppConfig& c) { return fmt(get(const_cast<AppConfig&>(c)).sigma[0]); }};
}

/// One of a fixed list of names, stored as the matching enum value.
template <typename E, typename Get>
Binding enum_key(Get get, std::vector<std::pair<std::string, E>> names) {
  std::string expected = "one of";
  for (std::size_t i = 0; i < names.size(); ++i)
    expected += (i ? ", \"" : " \"") + names[i].first + "\"";
  return {expected,
          [get, names](const toml::node& n, AppConfig& c, const KeyRange&) {
            auto v = n.value_exact<std::string>();
            if (!v) return wrong_type();
            for (const auto& [name, value] : names)
              if (name == *v) {
                get(c) = value;
                return ok_result();
              }
            return wrong_type();
          },
          [get, names](const AppConfig& c) {
            for (const auto& [name, value] : names)
              if (value == get(const_cast<AppConfig&>(c))) return "\"" + name + "\"";
            return std::string("\"\"");
          }};
}

/// A string into a fixed char array (hal::DeviceConfig has no heap).
template <typename Get>
Binding name_key(Get get) {
  return {"a string of at most " + std::to_string(hal::kNameMax - 1) + " bytes",
          [get](const toml::node& n, AppConfig& c, const KeyRange&) {
            auto v = n.value_exact<std::string>();
            if (!v || v->size() >= hal::kNameMax) return wrong_type();
            char* dst = get(c);
            std::memcpy(dst, v->c_str(), v->size() + 1);
            return ok_result();
          },
          [get](const AppConfig& c) { return toml_quote(get(const_cast<AppConfig&>(c))); }};
}

/// Marks the configuration as having a [device] table when any of its keys is read.
Binding device(Binding b) {
  auto read = b.read;
  b.read = [read](const toml::node& n, AppConfig& c, const KeyRange& r) {
    c.has_device = true;
    return read(n, c, r);
  };
  return b;
}

#define JT_FIELD(expr) \
  [](AppConfig & c) -> auto& { return c.expr; }

std::map<std::string, Binding> make_bindings() {
  {
    std::map<std::string, Binding> m;
    m["filter.gravity_mps2"] = number_key(JT_FIELD(filter.gravity_mps2));
    const std::string pn = "filter.process_noise.";
    m[pn + "rate_walk_radps_per_sqrts"] =
        number_key(JT_FIELD(filter.process.rate_walk_radps_per_sqrts));
    m[pn + "accel_walk_mps2_per_sqrts"] =
        number_key(JT_FIELD(filter.process.accel_walk_mps2_per_sqrts));
    m[pn + "accel_time_constant_s"] = number_key(JT_FIELD(filter.process.accel_time_constant_s));
    m[pn + "vel_walk_mps_per_sqrts"] = number_key(JT_FIELD(filter.process.vel_walk_mps_per_sqrts));
    m[pn + "bias_accel_walk_mps2_per_sqrts"] =
        number_key(JT_FIELD(filter.process.bias_accel_walk_mps2_per_sqrts));
    m[pn + "bias_rate_walk_radps_per_sqrts"] =
        number_key(JT_FIELD(filter.process.bias_rate_walk_radps_per_sqrts));
    m[pn + "bias_rate_walk_per_rate_per_sqrts"] =
        number_key(JT_FIELD(filter.process.bias_rate_walk_per_rate_per_sqrts));
    m[pn + "scale_accel_walk_per_sqrts"] =
        number_key(JT_FIELD(filter.process.scale_accel_walk_per_sqrts));
    m[pn + "quat_rate_cross_term"] = bool_key(JT_FIELD(filter.process.quat_rate_cross_term));
    m[pn + "noise_over_step"] = bool_key(JT_FIELD(filter.process.noise_over_step));
    const std::string mn = "filter.measurement_noise.";
    m[mn + "accel_xy_mps2"] = number_key(JT_FIELD(filter.measurement.accel_xy_mps2));
    m[mn + "accel_z_mps2"] = number_key(JT_FIELD(filter.measurement.accel_z_mps2));
    m[mn + "rate_radps"] = number_key(JT_FIELD(filter.measurement.rate_radps));
    m[mn + "zero_velocity_mps"] = number_key(JT_FIELD(filter.measurement.zero_velocity_mps));
    m[mn + "zero_velocity_lever_m"] =
        number_key(JT_FIELD(filter.measurement.zero_velocity_lever_m));
    m[mn + "zero_rate_radps"] = number_key(JT_FIELD(filter.measurement.zero_rate_radps));
    m[mn + "body_rest_velocity_mps"] =
        number_key(JT_FIELD(filter.measurement.body_rest_velocity_mps));
    m[mn + "fuse_zero_velocity"] = bool_key(JT_FIELD(filter.measurement.fuse_zero_velocity));
    m[mn + "fuse_zero_rate"] = bool_key(JT_FIELD(filter.measurement.fuse_zero_rate));
    const std::string in = "filter.initial.";
    m[in + "bias_accel_mps2"] =
        triple_key([](AppConfig& c) { return c.filter.initial.bias_accel_mps2.value; });
    m[in + "bias_rate_radps"] =
        triple_key([](AppConfig& c) { return c.filter.initial.bias_rate_radps.value; });
    m[in + "scale_accel"] =
        triple_key([](AppConfig& c) { return c.filter.initial.scale_accel.value; });
    m[in + "sigma_bias_accel_mps2"] =
        triple_key([](AppConfig& c) { return c.filter.initial.bias_accel_mps2.sigma; });
    m[in + "sigma_bias_rate_radps"] =
        triple_key([](AppConfig& c) { return c.filter.initial.bias_rate_radps.sigma; });
    m[in + "sigma_scale_accel"] =
        triple_key([](AppConfig& c) { return c.filter.initial.scale_accel.sigma; });
    m[in + "sigma_quat"] =
        block_sigma_key<4>([](AppConfig& c) -> InitialBlock<4>& { return c.filter.initial.quat; });
    m[in + "sigma_accel_mps2"] = block_sigma_key<3>(
        [](AppConfig& c) -> InitialBlock<3>& { return c.filter.initial.accel_global_mps2; });
    m[in + "sigma_vel_mps"] = block_sigma_key<3>(
        [](AppConfig& c) -> InitialBlock<3>& { return c.filter.initial.vel_global_mps; });
    m[in + "sigma_pos_m"] = block_sigma_key<3>(
        [](AppConfig& c) -> InitialBlock<3>& { return c.filter.initial.pos_global_m; });
    m[in + "sigma_rate_radps"] = block_sigma_key<3>(
        [](AppConfig& c) -> InitialBlock<3>& { return c.filter.initial.rate_sensor_radps; });
    const std::string sg = "filter.safeguards.";
    m[sg + "max_conditioning_ratio"] =
        number_key(JT_FIELD(filter.safeguards.max_conditioning_ratio));
    m[sg + "variance_floor"] = number_key(JT_FIELD(filter.safeguards.variance_floor));
    m[sg + "max_dt_s"] = number_key(JT_FIELD(filter.safeguards.max_dt_s));
    m[sg + "velocity_reset_nis"] = number_key(JT_FIELD(filter.safeguards.velocity_reset_nis));
    const std::string mo = "filter.motion.";
    m[mo + "velocity_sigma_mps"] = number_key(JT_FIELD(filter.motion.velocity_sigma_mps));
    m[mo + "velocity_time_s"] = number_key(JT_FIELD(filter.motion.velocity_time_s));
    m[mo + "accel_gate_nis"] = number_key(JT_FIELD(filter.motion.accel_gate_nis));
    m[mo + "accel_clip_mps2"] = number_key(JT_FIELD(filter.motion.accel_clip_mps2));
    m[mo + "rate_clip_radps"] = number_key(JT_FIELD(filter.motion.rate_clip_radps));
    m[mo + "rate_clip_sigma_radps"] = number_key(JT_FIELD(filter.motion.rate_clip_sigma_radps));
    const std::string rd = "rest_detector.";
    m[rd + "enabled"] = bool_key(JT_FIELD(rest.enabled));
    m[rd + "window_samples"] = integer_key<int>(JT_FIELD(rest.window_samples));
    m[rd + "lookahead_samples"] = integer_key<int>(JT_FIELD(rest.lookahead_samples));
    m[rd + "adaptive_window_samples"] = integer_key<int>(JT_FIELD(rest.adaptive_window_samples));
    m[rd + "sigma_accel_mps2"] = number_key(JT_FIELD(rest.sigma_accel_mps2));
    m[rd + "sigma_rate_radps"] = number_key(JT_FIELD(rest.sigma_rate_radps));
    m[rd + "threshold"] = number_key(JT_FIELD(rest.threshold));
    m[rd + "exit_factor"] = number_key(JT_FIELD(rest.exit_factor));
    m[rd + "adaptive_factor"] = number_key(JT_FIELD(rest.adaptive_factor));
    m[rd + "min_rest_s"] = number_key(JT_FIELD(rest.min_rest_s));
    m[rd + "adaptive_cap_ratio"] = number_key(JT_FIELD(rest.adaptive_cap_ratio));
    m[rd + "adaptive_center_samples"] = integer_key<int>(JT_FIELD(rest.adaptive_center_samples));
    m[rd + "threshold_per_radps"] = number_key(JT_FIELD(rest.threshold_per_radps));
    m[rd + "intensity_time_constant_s"] = number_key(JT_FIELD(rest.intensity_time_constant_s));
    m["init.align_from_rest"] = bool_key(JT_FIELD(init.align_from_rest));
    m["init.gyro_bias_from_first_rest"] = bool_key(JT_FIELD(init.gyro_bias_from_first_rest));
    m["init.duration_s"] = number_key(JT_FIELD(init.duration_s));
    m["init.wait_for_quiet"] = bool_key(JT_FIELD(init.wait_for_quiet));
    m["init.quiet_rate_spread_radps"] = number_key(JT_FIELD(init.quiet_rate_spread_radps));
    m["init.quiet_accel_spread_mps2"] = number_key(JT_FIELD(init.quiet_accel_spread_mps2));
    m["body_rest.enabled"] = bool_key(JT_FIELD(body_rest.enabled));
    m["body_rest.time_constant_s"] = number_key(JT_FIELD(body_rest.time_constant_s));
    m["body_rest.window_s"] = number_key(JT_FIELD(body_rest.window_s));
    m["body_rest.accel_std_mps2"] = number_key(JT_FIELD(body_rest.accel_std_mps2));
    m["body_rest.rate_std_radps"] = number_key(JT_FIELD(body_rest.rate_std_radps));
    m["body_rest.min_rest_s"] = number_key(JT_FIELD(body_rest.min_rest_s));
    m["body_rest.lookahead_s"] = number_key(JT_FIELD(body_rest.lookahead_s));
    m["smoother.enabled"] = bool_key(JT_FIELD(smoother.enabled));
    m["smoother.capacity_samples"] = integer_key<int>(JT_FIELD(smoother.capacity_samples));
    m["smoother.margin_s"] = number_key(JT_FIELD(smoother.margin_s));
    m["smoother.precision"] = string_key(JT_FIELD(smoother.precision));
    m["smoother.covariance"] = string_key(JT_FIELD(smoother.covariance));
    m["sim.motion"] = string_key(JT_FIELD(sim.motion));
    m["sim.seed"] = integer_key<std::uint64_t>(JT_FIELD(sim.seed));
    m["sim.rate_hz"] = number_key(JT_FIELD(sim.rate_hz));
    m["sim.duration_s"] = number_key(JT_FIELD(sim.duration_s));
    m["sim.sensor"] = string_key(JT_FIELD(sim.sensor));
    m["sim.jumps"] = integer_key<int>(JT_FIELD(sim.jumps));
    m["sim.jump_height_m"] = number_key(JT_FIELD(sim.jump_height_m));
    m["sim.timestamp_jitter_s"] = number_key(JT_FIELD(sim.timestamp_jitter_s));
    m["sim.drop_probability"] = number_key(JT_FIELD(sim.drop_probability));
    m["sim.accel_range_g"] = number_key(JT_FIELD(sim.accel_range_g));
    m["sim.interval_mean"] = bool_key(JT_FIELD(sim.interval_mean));
    const std::string sj = "sim.jump.";
    m[sj + "type"] = string_key(JT_FIELD(sim.jump.type));
    m[sj + "squat_hold_s"] = number_key(JT_FIELD(sim.jump.squat_hold_s));
    m[sj + "hop_contact_s"] = number_key(JT_FIELD(sim.jump.hop_contact_s));
    m[sj + "hop_depth_m"] = number_key(JT_FIELD(sim.jump.hop_depth_m));
    m[sj + "mount"] = string_key(JT_FIELD(sim.jump.mount));
    m[sj + "box_height_m"] = number_key(JT_FIELD(sim.jump.box_height_m));
    m[sj + "drop_contact_s"] = number_key(JT_FIELD(sim.jump.drop_contact_s));
    m[sj + "sway"] = bool_key(JT_FIELD(sim.jump.sway));
    m[sj + "sway_m"] = number_key(JT_FIELD(sim.jump.sway_m));
    m[sj + "sway_vertical_m"] = number_key(JT_FIELD(sim.jump.sway_vertical_m));
    m[sj + "sway_angle_deg"] = number_key(JT_FIELD(sim.jump.sway_angle_deg));
    m[sj + "sway_fade_s"] = number_key(JT_FIELD(sim.jump.sway_fade_s));
    m[sj + "wobble"] = bool_key(JT_FIELD(sim.jump.wobble));
    m[sj + "wobble_hz"] = number_key(JT_FIELD(sim.jump.wobble_hz));
    m[sj + "wobble_mps2"] = number_key(JT_FIELD(sim.jump.wobble_mps2));
    m[sj + "wobble_decay_s"] = number_key(JT_FIELD(sim.jump.wobble_decay_s));
    m[sj + "landing_peak_g"] = number_key(JT_FIELD(sim.jump.landing_peak_g));
    m[sj + "initial_rest_s"] = number_key(JT_FIELD(sim.jump.initial_rest_s));
    m[sj + "rest_s"] = number_key(JT_FIELD(sim.jump.rest_s));
    m[sj + "squat_depth_m"] = number_key(JT_FIELD(sim.jump.squat_depth_m));
    m["log.path"] = string_key(JT_FIELD(log.path));
    m["log.dir"] = string_key(JT_FIELD(log.dir));
    m["log.synchronous"] = string_key(JT_FIELD(log.synchronous));
    m["log.estimate_detail"] = string_key(JT_FIELD(log.estimate_detail));
    m["log.commit_interval_s"] = number_key(JT_FIELD(log.commit_interval_s));
    m["log.rotate_size_mb"] = number_key(JT_FIELD(log.rotate_size_mb));
    m["log.rotate_duration_s"] = number_key(JT_FIELD(log.rotate_duration_s));
    m["log.min_free_mb"] = number_key(JT_FIELD(log.min_free_mb));
    m["run.sample_queue_capacity"] = integer_key<int>(JT_FIELD(run.sample_queue_capacity));
    m["run.estimate_queue_capacity"] = integer_key<int>(JT_FIELD(run.estimate_queue_capacity));
    m["run.event_queue_capacity"] = integer_key<int>(JT_FIELD(run.event_queue_capacity));
    m["run.smoothed_queue_capacity"] = integer_key<int>(JT_FIELD(run.smoothed_queue_capacity));
    m["run.smoother_headroom_samples"] = integer_key<int>(JT_FIELD(run.smoother_headroom_samples));
    m["run.realtime"] = bool_key(JT_FIELD(run.realtime));
    m["run.realtime_priority"] = integer_key<int>(JT_FIELD(run.realtime_priority));
    m["run.stream_rate_hz"] = number_key(JT_FIELD(run.stream_rate_hz));
    m["run.calibration"] = string_key(JT_FIELD(run.calibration));
    for (const auto& [name, field] :
         std::initializer_list<std::pair<const char*, double JumpsConfig::*>>{
             {"flight_threshold_mps2", &JumpsConfig::flight_threshold_mps2},
             {"min_flight_s", &JumpsConfig::min_flight_s},
             {"max_flight_s", &JumpsConfig::max_flight_s},
             {"max_excursion_s", &JumpsConfig::max_excursion_s},
             {"max_contact_s", &JumpsConfig::max_contact_s},
             {"landing_window_s", &JumpsConfig::landing_window_s},
             {"fall_velocity_mps", &JumpsConfig::fall_velocity_mps},
             {"squat_hold_s", &JumpsConfig::squat_hold_s}}) {
      const auto member = field;
      m[std::string("jumps.") + name] =
          number_key([member](AppConfig& c) -> double& { return c.jumps.*member; });
    }
    m["jumps.interval_mean_samples"] = bool_key(JT_FIELD(jumps.interval_mean_samples));
    m["mounting.roll_deg"] = number_key(JT_FIELD(mounting.roll_deg));
    m["mounting.pitch_deg"] = number_key(JT_FIELD(mounting.pitch_deg));
    m["mounting.yaw_deg"] = number_key(JT_FIELD(mounting.yaw_deg));
    m["mounting.report_body_frame"] = bool_key(JT_FIELD(mounting.report_body_frame));
    using hal::ChipKind;
    m["device.chip"] =
        device(enum_key<ChipKind>(JT_FIELD(device.chip), {{"icm42688", ChipKind::kIcm42688},
                                                          {"mpu6050", ChipKind::kMpu6050},
                                                          {"mpu6500", ChipKind::kMpu6500},
                                                          {"mpu9250", ChipKind::kMpu9250},
                                                          {"icm20602", ChipKind::kIcm20602}}));
    m["device.bus"] = device(enum_key<hal::BusKind>(
        JT_FIELD(device.bus), {{"spi", hal::BusKind::kSpi}, {"i2c", hal::BusKind::kI2c}}));
    m["device.path"] = device(name_key([](AppConfig& c) -> char* { return c.device.path; }));
    m["device.spi_speed_hz"] = device(integer_key<std::uint32_t>(JT_FIELD(device.spi_speed_hz)));
    m["device.spi_mode"] = device(integer_key<std::uint8_t>(JT_FIELD(device.spi_mode)));
    m["device.i2c_address"] = device(integer_key<std::uint8_t>(JT_FIELD(device.i2c_address)));
    m["device.odr_hz"] = device(integer_key<std::uint32_t>(JT_FIELD(device.odr_hz)));
    m["device.accel_range_g"] = device(integer_key<std::uint32_t>(JT_FIELD(device.accel_range_g)));
    m["device.gyro_range_dps"] =
        device(integer_key<std::uint32_t>(JT_FIELD(device.gyro_range_dps)));
    m["device.watermark_samples"] =
        device(integer_key<std::uint16_t>(JT_FIELD(device.watermark_samples)));
    m["device.max_consecutive_failures"] =
        device(integer_key<std::uint16_t>(JT_FIELD(device.max_consecutive_failures)));
    m["device.data_ready.gpio_chip"] =
        device(name_key([](AppConfig& c) -> char* { return c.device.data_ready.gpio_chip; }));
    m["device.data_ready.line_offset"] =
        device(integer_key<std::uint32_t>(JT_FIELD(device.data_ready.line_offset)));
    m["device.data_ready.edge"] = device(enum_key<hal::EdgeKind>(
        JT_FIELD(device.data_ready.edge),
        {{"rising", hal::EdgeKind::kRising}, {"falling", hal::EdgeKind::kFalling}}));
    m["device.data_ready.bias"] = device(enum_key<hal::BiasKind>(
        JT_FIELD(device.data_ready.bias), {{"as-is", hal::BiasKind::kAsIs},
                                           {"disabled", hal::BiasKind::kDisabled},
                                           {"pull-up", hal::BiasKind::kPullUp},
                                           {"pull-down", hal::BiasKind::kPullDown}}));
    m["device.data_ready.timeout_ms"] =
        device(integer_key<std::int32_t>(JT_FIELD(device.data_ready.timeout_ms)));
    return m;
  }
}

// Built at program start, not on first use: the table is constant for the program's life.
const std::map<std::string, Binding> kBindings = make_bindings();
const std::map<std::string, Binding>& bindings() { return kBindings; }

#undef JT_FIELD

std::string where(const std::string& origin, const toml::node& n) {
  const auto& src = n.source();
  return origin + ":" + std::to_string(src.begin.line);
}

/// The first bytes of a key for a message (a hostile key may be megabytes long).
std::string key_excerpt(std::string_view key) {
  constexpr std::size_t kShown = 60;
  if (key.size() <= kShown) return std::string(key);
  return std::string(key.substr(0, kShown)) + "... (" + std::to_string(key.size()) + " bytes)";
}

std::string too_deep(std::string_view path) {
  return "key '" + key_excerpt(path) + "' nests deeper than " + std::to_string(kMaxConfigDepth) +
         " levels (or is longer than " + std::to_string(kMaxConfigKeyBytes) +
         " bytes): no key of the schema does (docs/configuration.md lists them)";
}

// The TOML parser nests one table per part of a dotted key, recursively: a key of 300 000
// parts overflows its stack before walk() sees it. So the text is scanned first: outside
// strings and comments no line may hold more than kMaxDotsPerLine dots. "" when it holds.
constexpr int kMaxDotsPerLine = 64;
std::string check_dots_impl(std::string_view text, const std::string& origin) {
  int line = 1, dots = 0;
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n; ++i) {
    const char c = text[i];
    if (c == '\n') {
      ++line;
      dots = 0;
    } else if (c == '#') {
      while (i + 1 < n && text[i + 1] != '\n') ++i;
    } else if (c == '"' || c == '\'') {
      const std::string_view triple = c == '"' ? R"(""")" : R"(''')";
      const bool multi = text.compare(i, 3, triple) == 0;
      i += multi ? 3 : 1;
      for (; i < n; ++i) {
        if (text[i] == '\n') {
          if (!multi) break;  // an unterminated string: the parser reports it
          ++line;
        } else if (c == '"' && text[i] == '\\') {
          if (i + 1 < n && text[i + 1] == '\n') ++line;
          ++i;
        } else if (text[i] == c && (!multi || text.compare(i, 3, triple) == 0)) {
          if (multi) i += 2;
          break;
        }
      }
      if (i < n && text[i] == '\n') {
        ++line;
        dots = 0;
      }
    } else if (c == '.' && ++dots > kMaxDotsPerLine) {
      return origin + ":" + std::to_string(line) + ": more than " +
             std::to_string(kMaxDotsPerLine) +
             " '.' on one line: a key of the schema has at most " +
             std::to_string(kMaxConfigDepth) + " parts (docs/configuration.md lists them)";
    }
  }
  return "";
}

// Recursion is bounded by kMaxConfigDepth, not by the input.
bool walk(const toml::table& table, const std::string& prefix, int depth, const std::string& origin,
          AppConfig& config, std::string& error) {
  for (const auto& [key, node] : table) {
    if (key.str().size() > kMaxConfigKeyBytes ||
        prefix.size() + 1 + key.str().size() > kMaxConfigKeyBytes) {
      error = where(origin, node) + ": " + too_deep(prefix + "." + std::string(key.str()));
      return false;
    }
    const std::string path =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* sub = node.as_table()) {
      if (depth + 1 >= kMaxConfigDepth) {
        error = where(origin, node) + ": " + too_deep(path + ".");
        return false;
      }
      if (!walk(*sub, path, depth + 1, origin, config, error)) return false;
      continue;
    }
    const auto& b = bindings();
    const auto it = b.find(path);
    if (it == b.end()) {
      std::string known;
      const std::string section = prefix.empty() ? "" : prefix + ".";
      for (const auto& [name, unused] : b) {
        (void)unused;
        if (name.rfind(section, 0) == 0 && name.find('.', section.size()) == std::string::npos)
          known += (known.empty() ? "" : ", ") + name.substr(section.size());
      }
      error = where(origin, node) + ": unknown key '" + path + "'" +
              (known.empty() ? std::string(" (no such section)")
                             : " (known keys in [" + prefix + "]: " + known + ")");
      return false;
    }
    const KeyRange* rp = find_range(path);
    if (rp == nullptr) {
      error = where(origin, node) + ": key '" + path + "' has no range (a bug: add it to kRanges)";
      return false;
    }
    const KeyRange& range = *rp;
    const ReadResult r = it->second.read(node, config, range);
    if (r.wrong_type) {
      error = where(origin, node) + ": key '" + path + "' expects " + it->second.expected;
      return false;
    }
    if (!r.ok) {
      error = where(origin, node) + ": key '" + path + "' = " + r.found +
              " is out of range: " + "expects " + range_text(range) +
              (*range.unit && std::string_view(range.unit) != "1" ? std::string(" ") + range.unit
                                                                  : "") +
              " (" + range.why + "; docs/configuration.md)";
      return false;
    }
  }
  return true;
}

// Value checks after all keys are read: "" when the configuration is usable, else the message.
std::string check_values(const AppConfig& config, const std::string& origin) {
  // Each key's own range is checked as it is read (kRanges); here what depends on several keys
  // or on a list of names.
  if (config.log.synchronous != "off" && config.log.synchronous != "normal" &&
      config.log.synchronous != "full" && config.log.synchronous != "extra")
    return origin +
           ": key 'log.synchronous' expects one of \"off\", \"normal\", \"full\", \"extra\", found "
           "\"" +
           config.log.synchronous + "\"";
  if (config.log.estimate_detail != "default" && config.log.estimate_detail != "full")
    return origin + ": key 'log.estimate_detail' expects one of \"default\", \"full\", found \"" +
           config.log.estimate_detail + "\"";
  if (config.smoother.precision != "double" && config.smoother.precision != "float")
    return origin + ": key 'smoother.precision' expects one of \"double\", \"float\", found \"" +
           config.smoother.precision + "\"";
  if (config.smoother.covariance != "smoothed" && config.smoother.covariance != "filtered")
    return origin +
           ": key 'smoother.covariance' expects one of \"smoothed\", \"filtered\", found \"" +
           config.smoother.covariance + "\"";
  if (config.has_device) {
    const bool icm = config.device.chip == hal::ChipKind::kIcm42688;
    const std::uint32_t g = config.device.accel_range_g, dps = config.device.gyro_range_dps;
    if (g != 2 && g != 4 && g != 8 && g != 16)
      return origin + ": key 'device.accel_range_g' expects 2, 4, 8 or 16, found " +
             std::to_string(g);
    if (dps != 250 && dps != 500 && dps != 1000 && dps != 2000 && !(icm && dps == 125))
      return origin +
             ": key 'device.gyro_range_dps' expects 250, 500, 1000 or 2000 (the ICM-42688-P also "
             "125), found " +
             std::to_string(dps);
    if (config.device.bus == hal::BusKind::kSpi && config.device.chip == hal::ChipKind::kMpu6050)
      return origin + ": key 'device.bus': the MPU-6050 has no SPI, expects \"i2c\"";
  }
  return "";
}

}  // namespace

std::string check_toml_dots(std::string_view text, const std::string& origin) {
  return check_dots_impl(text, origin);
}

std::vector<std::string> config_keys() {
  std::vector<std::string> keys;
  for (const auto& [name, unused] : bindings()) {
    (void)unused;
    keys.push_back(name);
  }
  return keys;
}

std::vector<ConfigKeyRange> config_key_ranges() {
  std::vector<ConfigKeyRange> out;
  for (const KeyRange& r : kRanges) out.push_back({r.key, r.unit, range_text(r), r.why});
  return out;
}

Result<AppConfig> parse_config(const std::string& toml_text, const std::string& origin) {
  return parse_config(toml_text, origin, {});
}

Result<AppConfig> parse_config(const std::string& toml_text, const std::string& origin,
                               const std::vector<std::string>& overrides) {
  AppConfig config;
  config.source_path = origin;
  if (toml_text.size() > kMaxConfigFileBytes)
    return Status::failure(ErrorCode::kUsage,
                           origin + ": configuration is " + std::to_string(toml_text.size()) +
                               " bytes, more than the " + std::to_string(kMaxConfigFileBytes) +
                               " accepted (a configuration is a few kB: wrong file?)");
  if (std::string e = check_toml_dots(toml_text, origin); !e.empty())
    return Status::failure(ErrorCode::kUsage, e);
  toml::table table;
  try {
    table = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    return Status::failure(ErrorCode::kUsage,
                           origin + ":" + std::to_string(e.source().begin.line) +
                               ": not valid TOML: " + std::string(e.description()));
  }
  std::string error;
  if (!walk(table, "", 0, origin, config, error)) return Status::failure(ErrorCode::kUsage, error);
  for (const std::string& o : overrides) {
    // "a.b.c=value" is the TOML dotted key a.b.c = value: parsed alone, applied over the file.
    const std::string what = "--set " + o;
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      return Status::failure(ErrorCode::kUsage,
                             what + ": expects KEY=VALUE, e.g. --set rest_detector.threshold=1e7");
    // Bounded before TOML sees it: a dotted key of 30 000 parts nests 30 000 tables.
    const std::string_view set_key = std::string_view(o).substr(0, eq);
    if (set_key.size() > kMaxConfigKeyBytes ||
        static_cast<std::size_t>(std::count(set_key.begin(), set_key.end(), '.')) >=
            kMaxConfigDepth)
      return Status::failure(ErrorCode::kUsage,
                             "--set " + key_excerpt(o) + ": " + too_deep(set_key));
    if (o.size() - eq - 1 > kMaxConfigValueBytes)
      return Status::failure(ErrorCode::kUsage,
                             "--set " + key_excerpt(o) + ": the value is longer than " +
                                 std::to_string(kMaxConfigValueBytes) + " bytes");
    toml::table one;
    try {
      one = toml::parse(o.substr(0, eq) + " = " + o.substr(eq + 1), what);
    } catch (const toml::parse_error& e) {
      return Status::failure(ErrorCode::kUsage,
                             what + ": not a TOML value (" + std::string(e.description()) +
                                 "); strings need quotes, e.g. --set 'log.synchronous=\"full\"'");
    }
    if (!walk(one, "", 0, what, config, error)) {
      // walk names origin:line; one line here, so drop the ":1"
      const std::string prefix = what + ":1";
      if (error.rfind(prefix, 0) == 0) error = what + error.substr(prefix.size());
      return Status::failure(ErrorCode::kUsage, error);
    }
  }
  // a value given by --set is named with the file, since either may have set it
  if (std::string e = check_values(config, overrides.empty() ? origin : origin + " with --set");
      !e.empty())
    return Status::failure(ErrorCode::kUsage, e);
  return config;
}

Result<AppConfig> load_config(const std::string& path) { return load_config(path, {}); }

Result<AppConfig> load_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) return parse_config("", "(defaults)", overrides);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
    return Status::failure(ErrorCode::kUsage, "cannot read configuration file " + path +
                                                  ": no such file or not readable");
  std::string text;
  char buf[4096];
  size_t n;
  // Read at most one byte past the bound: a huge file is refused without reading it all.
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0 && text.size() <= kMaxConfigFileBytes)
    text.append(buf, n);
  const bool read_error = std::ferror(f) != 0;
  std::fclose(f);
  if (read_error)
    return Status::failure(ErrorCode::kUsage,
                           "cannot read configuration file " + path + ": read error (a folder?)");
  if (text.size() > kMaxConfigFileBytes)
    return Status::failure(ErrorCode::kUsage,
                           path + ": configuration file is larger than " +
                               std::to_string(kMaxConfigFileBytes) +
                               " bytes (a configuration is a few kB: wrong file?)");
  return parse_config(text, path, overrides);
}

JumpDetectorParams jump_detector_params(const JumpsConfig& j) {
  JumpDetectorParams p;
  p.flight_threshold_mps2 = static_cast<float>(j.flight_threshold_mps2);
  p.min_flight_s = static_cast<float>(j.min_flight_s);
  p.max_flight_s = static_cast<float>(j.max_flight_s);
  p.max_excursion_s = static_cast<float>(j.max_excursion_s);
  p.max_contact_s = static_cast<float>(j.max_contact_s);
  p.landing_window_s = static_cast<float>(j.landing_window_s);
  p.interval_mean_samples = j.interval_mean_samples;
  return p;
}

std::string to_toml(const AppConfig& config) {
  // Group keys by their section, in the map's (sorted) order.
  std::map<std::string, std::vector<std::string>> sections;
  for (const auto& [name, b] : bindings()) {
    if (!config.has_device && name.rfind("device.", 0) == 0) continue;  // no [device] table
    const size_t dot = name.rfind('.');
    sections[name.substr(0, dot)].push_back(name.substr(dot + 1) + " = " + b.write(config));
  }
  std::string out;
  for (const auto& [section, lines] : sections) {
    out += "[" + section + "]\n";
    for (const auto& l : lines) out += l + "\n";
    out += "\n";
  }
  return out;
}

std::string toml_quote(std::string_view v) {
  std::string out = "\"";
  for (const char ch : v) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"' || c == '\\') {
      out += '\\';
      out += ch;
    } else if (c < 0x20 || c == 0x7F) {
      char esc[8];
      std::snprintf(esc, sizeof esc, "\\u%04X", static_cast<unsigned>(c));
      out += esc;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

}  // namespace jt::app
