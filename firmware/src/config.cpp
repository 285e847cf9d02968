#include "jumptrack/app/config.hpp"

#include <toml++/toml.h>

#include <cstring>
#include <functional>
#include <map>
#include <sstream>
#include <vector>

namespace jt::app {

namespace {

using state::Block;

// One configuration key: how to read it from TOML, how to write it back, what it expects.
struct Binding {
  std::string expected;  ///< e.g. "a number", "true or false", "an array of 3 numbers"
  std::function<bool(const toml::node&, AppConfig&)> read;
  std::function<std::string(const AppConfig&)> write;
};

std::string fmt(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

template <typename Get>
Binding number_key(Get get) {
  return {"a number",
          [get](const toml::node& n, AppConfig& c) {
            if (auto v = n.value<double>()) {
              get(c) = *v;
              return true;
            }
            return false;
          },
          [get](const AppConfig& c) { return fmt(get(const_cast<AppConfig&>(c))); }};
}

template <typename Get>
Binding bool_key(Get get) {
  return {"true or false",
          [get](const toml::node& n, AppConfig& c) {
            if (auto v = n.value_exact<bool>()) {
              get(c) = *v;
              return true;
            }
            return false;
          },
          [get](const AppConfig& c) { return get(const_cast<AppConfig&>(c)) ? "true" : "false"; }};
}

template <typename T, typename Get>
Binding integer_key(Get get) {
  return {"an integer",
          [get](const toml::node& n, AppConfig& c) {
            if (auto v = n.value_exact<std::int64_t>()) {
              if (*v < 0) return false;
              get(c) = static_cast<T>(*v);
              return true;
            }
            return false;
          },
          [get](const AppConfig& c) { return std::to_string(get(const_cast<AppConfig&>(c))); }};
}

template <typename Get>
Binding string_key(Get get) {
  return {"a string",
          [get](const toml::node& n, AppConfig& c) {
            if (auto v = n.value_exact<std::string>()) {
              get(c) = *v;
              return true;
            }
            return false;
          },
          [get](const AppConfig& c) { return "\"" + get(const_cast<AppConfig&>(c)) + "\""; }};
}

/// Three entries of a double array (value or sigma of one 3-entry block of the initial state).
Binding triple_key(double* (*get)(AppConfig&)) {
  return {"an array of 3 numbers",
          [get](const toml::node& n, AppConfig& c) {
            const toml::array* a = n.as_array();
            if (!a || a->size() != 3) return false;
            double tmp[3];
            for (size_t i = 0; i < 3; ++i) {
              auto v = (*a)[i].value<double>();
              if (!v) return false;
              tmp[i] = *v;
            }
            double* dst = get(c);
            for (int i = 0; i < 3; ++i) dst[i] = tmp[i];
            return true;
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
          [get](const toml::node& n, AppConfig& c) {
            auto v = n.value<double>();
            if (!v || *v < 0) return false;
            for (double& s : get(c).sigma) s = *v;
            return true;
          },
          [get](const AppConfig& c) { return fmt(get(const_cast<AppConfig&>(c)).sigma[0]); }};
}

/// An integer within [lo, hi] (fixed-size fields of the device table).
template <typename T, typename Get>
Binding bounded_key(Get get, std::int64_t lo, std::int64_t hi) {
  return {"an integer in " + std::to_string(lo) + ".." + std::to_string(hi),
          [get, lo, hi](const toml::node& n, AppConfig& c) {
            auto v = n.value_exact<std::int64_t>();
            if (!v || *v < lo || *v > hi) return false;
            get(c) = static_cast<T>(*v);
            return true;
          },
          [get](const AppConfig& c) {
            return std::to_string(static_cast<std::int64_t>(get(const_cast<AppConfig&>(c))));
          }};
}

/// One of a fixed list of names, stored as the matching enum value.
template <typename E, typename Get>
Binding enum_key(Get get, std::vector<std::pair<std::string, E>> names) {
  std::string expected = "one of";
  for (std::size_t i = 0; i < names.size(); ++i)
    expected += (i ? ", \"" : " \"") + names[i].first + "\"";
  return {expected,
          [get, names](const toml::node& n, AppConfig& c) {
            auto v = n.value_exact<std::string>();
            if (!v) return false;
            for (const auto& [name, value] : names)
              if (name == *v) {
                get(c) = value;
                return true;
              }
            return false;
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
          [get](const toml::node& n, AppConfig& c) {
            auto v = n.value_exact<std::string>();
            if (!v || v->size() >= hal::kNameMax) return false;
            char* dst = get(c);
            std::memcpy(dst, v->c_str(), v->size() + 1);
            return true;
          },
          [get](const AppConfig& c) {
            return "\"" + std::string(get(const_cast<AppConfig&>(c))) + "\"";
          }};
}

/// Marks the configuration as having a [device] table when any of its keys is read.
Binding device(Binding b) {
  auto read = b.read;
  b.read = [read](const toml::node& n, AppConfig& c) {
    c.has_device = true;
    return read(n, c);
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
    m[pn + "scale_accel_walk_per_sqrts"] =
        number_key(JT_FIELD(filter.process.scale_accel_walk_per_sqrts));
    m[pn + "quat_rate_cross_term"] = bool_key(JT_FIELD(filter.process.quat_rate_cross_term));
    const std::string mn = "filter.measurement_noise.";
    m[mn + "accel_xy_mps2"] = number_key(JT_FIELD(filter.measurement.accel_xy_mps2));
    m[mn + "accel_z_mps2"] = number_key(JT_FIELD(filter.measurement.accel_z_mps2));
    m[mn + "rate_radps"] = number_key(JT_FIELD(filter.measurement.rate_radps));
    m[mn + "zero_velocity_mps"] = number_key(JT_FIELD(filter.measurement.zero_velocity_mps));
    m[mn + "zero_rate_radps"] = number_key(JT_FIELD(filter.measurement.zero_rate_radps));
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
    const std::string rd = "rest_detector.";
    m[rd + "window_samples"] = integer_key<int>(JT_FIELD(rest.window_samples));
    m[rd + "lookahead_samples"] = integer_key<int>(JT_FIELD(rest.lookahead_samples));
    m[rd + "adaptive_window_samples"] = integer_key<int>(JT_FIELD(rest.adaptive_window_samples));
    m[rd + "sigma_accel_mps2"] = number_key(JT_FIELD(rest.sigma_accel_mps2));
    m[rd + "sigma_rate_radps"] = number_key(JT_FIELD(rest.sigma_rate_radps));
    m[rd + "threshold"] = number_key(JT_FIELD(rest.threshold));
    m[rd + "exit_factor"] = number_key(JT_FIELD(rest.exit_factor));
    m[rd + "adaptive_factor"] = number_key(JT_FIELD(rest.adaptive_factor));
    m[rd + "min_rest_s"] = number_key(JT_FIELD(rest.min_rest_s));
    m["init.align_from_rest"] = bool_key(JT_FIELD(init.align_from_rest));
    m["init.gyro_bias_from_first_rest"] = bool_key(JT_FIELD(init.gyro_bias_from_first_rest));
    m["init.duration_s"] = number_key(JT_FIELD(init.duration_s));
    m["smoother.enabled"] = bool_key(JT_FIELD(smoother.enabled));
    m["smoother.capacity_samples"] = integer_key<int>(JT_FIELD(smoother.capacity_samples));
    m["smoother.margin_s"] = number_key(JT_FIELD(smoother.margin_s));
    m["sim.motion"] = string_key(JT_FIELD(sim.motion));
    m["sim.seed"] = integer_key<std::uint64_t>(JT_FIELD(sim.seed));
    m["sim.rate_hz"] = number_key(JT_FIELD(sim.rate_hz));
    m["sim.duration_s"] = number_key(JT_FIELD(sim.duration_s));
    m["sim.sensor"] = string_key(JT_FIELD(sim.sensor));
    m["sim.jumps"] = integer_key<int>(JT_FIELD(sim.jumps));
    m["sim.jump_height_m"] = number_key(JT_FIELD(sim.jump_height_m));
    m["sim.timestamp_jitter_s"] = number_key(JT_FIELD(sim.timestamp_jitter_s));
    m["sim.drop_probability"] = number_key(JT_FIELD(sim.drop_probability));
    m["log.path"] = string_key(JT_FIELD(log.path));
    m["log.dir"] = string_key(JT_FIELD(log.dir));
    m["log.synchronous"] = string_key(JT_FIELD(log.synchronous));
    m["log.commit_interval_s"] = number_key(JT_FIELD(log.commit_interval_s));
    m["log.rotate_size_mb"] = number_key(JT_FIELD(log.rotate_size_mb));
    m["log.rotate_duration_s"] = number_key(JT_FIELD(log.rotate_duration_s));
    m["log.min_free_mb"] = number_key(JT_FIELD(log.min_free_mb));
    m["run.sample_queue_capacity"] =
        bounded_key<int>(JT_FIELD(run.sample_queue_capacity), 16, 1 << 22);
    m["run.estimate_queue_capacity"] =
        bounded_key<int>(JT_FIELD(run.estimate_queue_capacity), 16, 1 << 22);
    m["run.event_queue_capacity"] =
        bounded_key<int>(JT_FIELD(run.event_queue_capacity), 16, 1 << 20);
    m["run.smoothed_queue_capacity"] =
        bounded_key<int>(JT_FIELD(run.smoothed_queue_capacity), 16, 1 << 22);
    m["run.smoother_headroom_samples"] =
        bounded_key<int>(JT_FIELD(run.smoother_headroom_samples), 0, 1 << 22);
    m["run.realtime"] = bool_key(JT_FIELD(run.realtime));
    m["run.realtime_priority"] = bounded_key<int>(JT_FIELD(run.realtime_priority), 1, 99);
    m["run.stream_rate_hz"] = number_key(JT_FIELD(run.stream_rate_hz));
    m["run.calibration"] = string_key(JT_FIELD(run.calibration));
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
    m["device.spi_speed_hz"] =
        device(bounded_key<std::uint32_t>(JT_FIELD(device.spi_speed_hz), 100000, 50000000));
    m["device.spi_mode"] = device(bounded_key<std::uint8_t>(JT_FIELD(device.spi_mode), 0, 3));
    m["device.i2c_address"] =
        device(bounded_key<std::uint8_t>(JT_FIELD(device.i2c_address), 0x08, 0x77));
    m["device.odr_hz"] = device(bounded_key<std::uint32_t>(JT_FIELD(device.odr_hz), 1, 32000));
    m["device.accel_range_g"] =
        device(bounded_key<std::uint32_t>(JT_FIELD(device.accel_range_g), 2, 16));
    m["device.gyro_range_dps"] =
        device(bounded_key<std::uint32_t>(JT_FIELD(device.gyro_range_dps), 125, 2000));
    m["device.watermark_samples"] =
        device(bounded_key<std::uint16_t>(JT_FIELD(device.watermark_samples), 1, 512));
    m["device.max_consecutive_failures"] =
        device(bounded_key<std::uint16_t>(JT_FIELD(device.max_consecutive_failures), 1, 1000));
    m["device.data_ready.gpio_chip"] =
        device(name_key([](AppConfig& c) -> char* { return c.device.data_ready.gpio_chip; }));
    m["device.data_ready.line_offset"] =
        device(bounded_key<std::uint32_t>(JT_FIELD(device.data_ready.line_offset), 0, 1023));
    m["device.data_ready.edge"] = device(enum_key<hal::EdgeKind>(
        JT_FIELD(device.data_ready.edge),
        {{"rising", hal::EdgeKind::kRising}, {"falling", hal::EdgeKind::kFalling}}));
    m["device.data_ready.bias"] = device(enum_key<hal::BiasKind>(
        JT_FIELD(device.data_ready.bias), {{"as-is", hal::BiasKind::kAsIs},
                                           {"disabled", hal::BiasKind::kDisabled},
                                           {"pull-up", hal::BiasKind::kPullUp},
                                           {"pull-down", hal::BiasKind::kPullDown}}));
    m["device.data_ready.timeout_ms"] =
        device(bounded_key<std::int32_t>(JT_FIELD(device.data_ready.timeout_ms), 1, 60000));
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

bool walk(const toml::table& table, const std::string& prefix, const std::string& origin,
          AppConfig& config, std::string& error) {
  for (const auto& [key, node] : table) {
    const std::string path =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    if (const toml::table* sub = node.as_table()) {
      if (!walk(*sub, path, origin, config, error)) return false;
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
    if (!it->second.read(node, config)) {
      error = where(origin, node) + ": key '" + path + "' expects " + it->second.expected;
      return false;
    }
  }
  return true;
}

// Value checks after all keys are read: "" when the configuration is usable, else the message.
std::string check_values(const AppConfig& config, const std::string& origin) {
  if (config.sim.rate_hz <= 0) return origin + ": key 'sim.rate_hz' must be > 0";
  if (config.smoother.capacity_samples < 2)
    return origin + ": key 'smoother.capacity_samples' must be at least 2";
  if (config.sim.drop_probability < 0 || config.sim.drop_probability >= 1)
    return origin + ": key 'sim.drop_probability' must be in [0, 1)";
  if (config.filter.safeguards.max_dt_s <= 0)
    return origin + ": key 'filter.safeguards.max_dt_s' must be > 0";
  if (config.rest.window_samples < 1 || config.rest.window_samples > RestDetector::kMaxWindow)
    return origin + ": key 'rest_detector.window_samples' must be in 1.." +
           std::to_string(RestDetector::kMaxWindow);
  if (!(config.filter.process.accel_time_constant_s >= 0.0))
    return origin +
           ": key 'filter.process_noise.accel_time_constant_s' must be >= 0 (0 = the seed's "
           "random walk), found " +
           std::to_string(config.filter.process.accel_time_constant_s);
  if (!(config.filter.safeguards.velocity_reset_nis >= 0.0))
    return origin + ": key 'filter.safeguards.velocity_reset_nis' must be >= 0 (0 = off), found " +
           std::to_string(config.filter.safeguards.velocity_reset_nis);
  if (!(config.filter.process.vel_walk_mps_per_sqrts >= 0.0))
    return origin +
           ": key 'filter.process_noise.vel_walk_mps_per_sqrts' must be >= 0 (0 = off), found " +
           std::to_string(config.filter.process.vel_walk_mps_per_sqrts);
  if (config.rest.adaptive_factor < 0)
    return origin + ": key 'rest_detector.adaptive_factor' must be >= 0 (0 = off), found " +
           std::to_string(config.rest.adaptive_factor);
  if (config.rest.adaptive_window_samples < 1 ||
      config.rest.adaptive_window_samples > RestDetector::kMaxAdaptiveWindow)
    return origin + ": key 'rest_detector.adaptive_window_samples' must be in 1.." +
           std::to_string(RestDetector::kMaxAdaptiveWindow) + ", found " +
           std::to_string(config.rest.adaptive_window_samples);
  if (config.log.synchronous != "off" && config.log.synchronous != "normal" &&
      config.log.synchronous != "full" && config.log.synchronous != "extra")
    return origin +
           ": key 'log.synchronous' expects one of \"off\", \"normal\", \"full\", \"extra\", found "
           "\"" +
           config.log.synchronous + "\"";
  for (const auto& [key, v] :
       {std::pair<const char*, double>{"log.commit_interval_s", config.log.commit_interval_s},
        {"run.stream_rate_hz", config.run.stream_rate_hz}})
    if (!(v > 0)) return origin + ": key '" + key + "' must be > 0, found " + std::to_string(v);
  for (const auto& [key, v] :
       {std::pair<const char*, double>{"log.rotate_size_mb", config.log.rotate_size_mb},
        {"log.rotate_duration_s", config.log.rotate_duration_s},
        {"log.min_free_mb", config.log.min_free_mb}})
    if (!(v >= 0))
      return origin + ": key '" + key + "' must be >= 0 (0 = off), found " + std::to_string(v);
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
  if (config.rest.lookahead_samples < 0 || config.rest.lookahead_samples > RestDetector::kMaxWindow)
    return origin + ": key 'rest_detector.lookahead_samples' must be in 0.." +
           std::to_string(RestDetector::kMaxWindow) + ", found " +
           std::to_string(config.rest.lookahead_samples);
  return "";
}

}  // namespace

Result<AppConfig> parse_config(const std::string& toml_text, const std::string& origin) {
  return parse_config(toml_text, origin, {});
}

Result<AppConfig> parse_config(const std::string& toml_text, const std::string& origin,
                               const std::vector<std::string>& overrides) {
  AppConfig config;
  config.source_path = origin;
  toml::table table;
  try {
    table = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    return Status::failure(origin + ":" + std::to_string(e.source().begin.line) +
                           ": not valid TOML: " + std::string(e.description()));
  }
  std::string error;
  if (!walk(table, "", origin, config, error)) return Status::failure(error);
  for (const std::string& o : overrides) {
    // "a.b.c=value" is the TOML dotted key a.b.c = value: parsed alone, applied over the file.
    const std::string what = "--set " + o;
    const std::size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0)
      return Status::failure(what + ": expects KEY=VALUE, e.g. --set rest_detector.threshold=1e7");
    toml::table one;
    try {
      one = toml::parse(o.substr(0, eq) + " = " + o.substr(eq + 1), what);
    } catch (const toml::parse_error& e) {
      return Status::failure(what + ": not a TOML value (" + std::string(e.description()) +
                             "); strings need quotes, e.g. --set 'log.synchronous=\"full\"'");
    }
    if (!walk(one, "", what, config, error)) {
      // walk names origin:line; one line here, so drop the ":1"
      const std::string prefix = what + ":1";
      if (error.rfind(prefix, 0) == 0) error = what + error.substr(prefix.size());
      return Status::failure(error);
    }
  }
  // a value given by --set is named with the file, since either may have set it
  if (std::string e = check_values(config, overrides.empty() ? origin : origin + " with --set");
      !e.empty())
    return Status::failure(e);
  return config;
}

Result<AppConfig> load_config(const std::string& path) { return load_config(path, {}); }

Result<AppConfig> load_config(const std::string& path, const std::vector<std::string>& overrides) {
  if (path.empty()) return parse_config("", "(defaults)", overrides);
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
    return Status::failure("cannot read configuration file " + path +
                           ": no such file or not readable");
  std::string text;
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) text.append(buf, n);
  std::fclose(f);
  return parse_config(text, path, overrides);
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

}  // namespace jt::app
