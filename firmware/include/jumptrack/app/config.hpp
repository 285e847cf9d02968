// The one configuration schema of every jumptrack command (docs/configuration.md).
// A TOML file sets any subset; command-line options override it; unknown keys are errors.
#pragma once

#include <cstdint>
#include <string>

#include "jumptrack/app/status.hpp"
#include "jumptrack/core/params.hpp"
#include "jumptrack/core/rest_detector.hpp"

namespace jt::app {

/// How the filter starts on a recording.
struct InitOptions {
  /// Tilt from the mean accelerometer over the first `duration_s` (heading zero).
  bool align_from_rest = true;
  /// Gyroscope bias x0 from the mean rate over the same interval (off on a foot: errata 10).
  bool gyro_bias_from_first_rest = true;
  double duration_s = 0.5;
};

/// The deferred RTS pass over each movement (docs/smoother.md).
struct SmootherConfig {
  bool enabled = true;
  int capacity_samples = 30000;  ///< history ring: 30 s at 1 kHz, 1.4 kB per sample
  double margin_s = 0.2;         ///< rest included before and after each movement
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
};

struct AppConfig {
  FilterParams filter;
  RestDetectorParams rest;
  InitOptions init;
  SmootherConfig smoother;
  SimConfig sim;
  std::string source_path;  ///< the file it came from ("" for defaults)
};

/// Loads a configuration file over the defaults. Errors name the file, line and key.
Result<AppConfig> load_config(const std::string& path);
/// Parses TOML text (for tests and for configurations stored in recordings).
Result<AppConfig> parse_config(const std::string& toml_text, const std::string& origin);
/// The full configuration as TOML (stored in each recording's meta.config).
std::string to_toml(const AppConfig& config);

}  // namespace jt::app
