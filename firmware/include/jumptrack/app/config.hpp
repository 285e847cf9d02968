// The one configuration schema of every jumptrack command (docs/configuration.md).
// A TOML file sets any subset; command-line options override it; unknown keys are errors.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "jumptrack/core/result.hpp"
#include "jumptrack/core/jump_detector.hpp"
#include "jumptrack/core/params.hpp"
#include "jumptrack/core/body_rest_detector.hpp"
#include "jumptrack/core/rest_detector.hpp"
#include "jumptrack/hal/device_config.hpp"

namespace jt::app {

/// How the filter starts on a recording.
struct InitOptions {
  /// Tilt from the mean accelerometer over the first `duration_s` (heading zero).
  bool align_from_rest = true;
  /// Gyroscope bias x0 from the mean rate over the same interval (off on a foot:
  /// docs/filter.md#correction-10).
  bool gyro_bias_from_first_rest = true;
  double duration_s = 0.5;
  /// A recording may start in motion (the sensor being put on): when the first duration_s are
  /// not quiet, slide the window on until one is, and start the filter there (no estimates
  /// before it), instead of aligning on motion (docs/jumps.md#starting-in-motion).
  bool wait_for_quiet = true;
  /// Quiet: the spread sqrt(sum of the per-axis variances) of the raw rate and specific force
  /// over the window below these: a sensor being handled spreads by about 1 rad/s and several m/s²,
  /// a foot at rest with the 3DM-GX5 of PyShoe by up to 0.08 rad/s.
  double quiet_rate_spread_radps = 0.1;
  double quiet_accel_spread_mps2 = 0.5;
};

/// The deferred RTS pass over each movement (docs/smoother.md).
struct SmootherConfig {
  bool enabled = true;
  int capacity_samples = 30000;     ///< history ring: 30 s at 1 kHz, 1.4 kB per sample
  double margin_s = 0.2;            ///< rest included before and after each movement
  std::string precision = "float";  ///< float or double: the backward pass's arithmetic
  /// smoothed (the covariance recursion) or filtered (the state alone; the rows keep the
  /// filtered variance, an upper bound)
  std::string covariance = "smoothed";
};

/// [sim.jump]: the jump motion's realism and shape (host_sim JumpOptions, docs/simulator.md).
struct SimJumpConfig {
  std::string type = "cmj";      ///< cmj, squat, hops, drop, series
  std::string mount = "sacrum";  ///< sacrum, chest, phone, shank, foot
  double squat_hold_s = 1.0;
  double hop_contact_s = 0.2;
  double hop_depth_m = 0.08;
  double box_height_m = 0.3;     ///< drop jumps
  double drop_contact_s = 0.25;  ///< drop jumps: floor contact before the rebound
  bool sway = true;              ///< postural sway while standing
  double sway_m = 0.004;         ///< horizontal RMS
  double sway_vertical_m = 0.0003;
  double sway_angle_deg = 0.5;  ///< RMS of each tilt
  double sway_fade_s = 1.0;
  bool wobble = true;  ///< strap / soft-tissue wobble after each landing
  double wobble_hz = 18.0;
  double wobble_mps2 = 3.0;
  double wobble_decay_s = 0.1;
  double landing_peak_g = 7.5;  ///< peak kinematic acceleration of a 0.3 m landing
  double initial_rest_s = 3.0;
  double rest_s = 3.0;
  double squat_depth_m = 0.3;
};

struct SimConfig {
  std::string motion = "cube";
  std::uint64_t seed = 1;
  double rate_hz = 1000.0;
  double duration_s = 0.0;  ///< 0: the motion's natural length
  std::string sensor = "mpu6050";
  int jumps = 3;
  double jump_height_m = 0.3;
  double timestamp_jitter_s = 0.0;  ///< 1-sigma error of the IMU timestamps
  double drop_probability = 0.0;    ///< each sample lost with this probability
  double accel_range_g = 0.0;       ///< accelerometer full scale; 0 = the sensor profile's
  bool interval_mean = false;       ///< samples are their interval's means (a chip's filter)
  SimJumpConfig jump;
};

/// Where and how `jumptrack run` records (docs/logging.md).
struct LogConfig {
  std::string path;  ///< fixed recording file; "" = a name in `dir` (or -o)
  std::string dir;   ///< directory for run-<bootid8>-<counter>.db names (no real-time clock needed)
  /// SQLite PRAGMA synchronous: off | normal | full | extra. normal: in WAL mode a commit is
  /// not fsynced, only checkpoints are: an SD card sees few syncs; a power cut can lose the
  /// commits since the last sync but never corrupts the file (docs/logging.md).
  std::string synchronous = "normal";
  /// How `filter` and `run` store estimate and smoothed rows: "default" packs them as float32
  /// (q, vel, pos per sample, the rest at key samples: docs/recording-format.md), "full" keeps
  /// every state and variance as a REAL column.
  std::string estimate_detail = "default";
  double commit_interval_s = 0.1;  ///< batched commits: one transaction per interval
  double rotate_size_mb = 0.0;     ///< a new file past this size (0: off)
  double rotate_duration_s = 0.0;  ///< a new file after this long (0: off)
  double min_free_mb = 100.0;      ///< refuse to start below this free space in the log directory
};

/// Queues and threads of `jumptrack run` (docs/logging.md states the sizes against disk stalls).
struct RunConfig {
  int sample_queue_capacity = 16384;    ///< raw samples to the logger: 16.4 s at 1 kHz
  int estimate_queue_capacity = 16384;  ///< live estimates to the logger: 16.4 s at 1 kHz
  int event_queue_capacity = 1024;
  int smoothed_queue_capacity = 8192;  ///< smoothed rows to the logger (the smoother waits)
  int smoother_headroom_samples =
      10000;                     ///< history beyond smoother.capacity_samples: 10 s at 1 kHz
  bool realtime = true;          ///< try SCHED_FIFO and mlockall (a warning when not permitted)
  int realtime_priority = 50;    ///< SCHED_FIFO priority 1..99
  double stream_rate_hz = 10.0;  ///< --stream lines per second
  /// calibration.toml of this sensor (`jumptrack calibrate`), relative to the configuration
  /// file's folder; "" for none. Applied as `filter --calibration` applies it.
  std::string calibration;
};

/// Jump detection and metrics (docs/jumps.md): the JumpDetector's parameters and the fall rule.
struct JumpsConfig {
  double flight_threshold_mps2 = 5.0;  ///< |f| below: free fall
  double min_flight_s = 0.15;          ///< shorter dips are no flight
  double max_flight_s = 2.0;           ///< longer free fall: a dropped sensor
  double max_excursion_s = 0.02;   ///< |f| above the threshold this briefly in flight: no landing
  double max_contact_s = 0.5;      ///< take-off this soon after a landing: a contact (hop)
  double landing_window_s = 0.15;  ///< landing peak searched this long; reported then
  double fall_velocity_mps = 0.3;  ///< take-off velocity below this: a fall (off a box)
  double squat_hold_s = 0.3;       ///< a push from a held squat this long: a squat jump
  bool interval_mean_samples = false;  ///< samples are their interval's means (edge timing)
};
/// The detector's parameters of a configuration.
JumpDetectorParams jump_detector_params(const JumpsConfig& jumps);

/// Sensor-to-body mounting rotation (roll, then pitch, then yaw about the sensor axes).
struct MountingConfig {
  double roll_deg = 0.0, pitch_deg = 0.0, yaw_deg = 0.0;
  bool report_body_frame = false;  ///< --stream attitude of the body instead of the sensor
};

struct AppConfig {
  FilterParams filter;
  RestDetectorParams rest;
  BodyRestParams body_rest;  ///< [body_rest]: quiet standing, a soft v = 0
  InitOptions init;
  SmootherConfig smoother;
  SimConfig sim;
  LogConfig log;
  RunConfig run;
  MountingConfig mounting;
  JumpsConfig jumps;
  hal::DeviceConfig device;
  bool has_device = false;  ///< the file has a [device] table
  std::string source_path;  ///< the file it came from ("" for defaults)
};

/// Whether the estimate's velocity carries the right sum's offset g dt / 2 that the jump metrics
/// take out (docs/jumps.md#metrics): instantaneous samples under the seed's Q. Interval means
/// make the right sum exact, noise over the step makes it a trapezoid.
/// smoother.precision as the core's enum (checked to be "double" or "float" when read).
inline SmootherPrecision smoother_precision(const AppConfig& c) {
  return c.smoother.precision == "float" ? SmootherPrecision::kFloat : SmootherPrecision::kDouble;
}
/// smoother.covariance as the core's enum (checked to be "smoothed" or "filtered" when read).
inline SmootherCovariance smoother_covariance(const AppConfig& c) {
  return c.smoother.covariance == "filtered" ? SmootherCovariance::kFiltered
                                             : SmootherCovariance::kSmoothed;
}

inline bool right_sum_offset(const AppConfig& c) {
  return !c.filter.process.noise_over_step && !c.jumps.interval_mean_samples;
}

/// Bounds on what a configuration file or --set may hold (docs/configuration.md#limits).
constexpr std::size_t kMaxConfigFileBytes = std::size_t{1} << 20;  ///< 1 MiB; ours are a few kB
constexpr int kMaxConfigDepth = 4;                  ///< parts of a dotted key; ours have at most 3
constexpr std::size_t kMaxConfigKeyBytes = 128;     ///< a full dotted key
constexpr std::size_t kMaxConfigValueBytes = 8192;  ///< the value text of one --set

/// The accepted range of one key, as docs/configuration.md's range table shows it.
struct ConfigKeyRange {
  std::string key;    ///< e.g. "filter.gravity_mps2"
  std::string unit;   ///< e.g. "m/s²" ("" for booleans and names)
  std::string range;  ///< e.g. "[9.7, 9.9]", "(0, 1e5]", "at most 4096 bytes", "true or false"
  std::string why;    ///< the reason for the bound
};
/// Every key's range (the single source; values outside are refused when read).
std::vector<ConfigKeyRange> config_key_ranges();
/// "" when no line of the TOML text holds more than 64 '.' outside strings and comments, else
/// "ORIGIN:LINE: ..." (the TOML parser recurses once per part of a dotted key: checked first).
std::string check_toml_dots(std::string_view text, const std::string& origin);

/// `v` as a TOML basic string: quotes and backslashes escaped, control characters as \uXXXX, so
/// that what to_toml() and calibration_to_toml() write always parses again (a fuzz finding).
std::string toml_quote(std::string_view v);
/// Every key of the schema.
std::vector<std::string> config_keys();

/// Loads a configuration file over the defaults. Errors name the file, line and key.
Result<AppConfig> load_config(const std::string& path);
/// Parses TOML text (for tests and for configurations stored in recordings).
Result<AppConfig> parse_config(const std::string& toml_text, const std::string& origin);
/// As above, then each override "section.key=value" (the command line's --set; the value in
/// TOML syntax: 1e7, true, "text", [1, 2, 3]) replaces that key. Checked like the file's keys.
Result<AppConfig> parse_config(const std::string& toml_text, const std::string& origin,
                               const std::vector<std::string>& overrides);
/// load_config with overrides.
Result<AppConfig> load_config(const std::string& path, const std::vector<std::string>& overrides);
/// The full configuration as TOML (stored in each recording's meta.config).
std::string to_toml(const AppConfig& config);

}  // namespace jt::app
