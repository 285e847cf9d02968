#include "jumptrack/app/calibration_file.hpp"
#include "jumptrack/analysis/json.hpp"
#include "jumptrack/app/config.hpp"

#include "jumptrack/core/state.hpp"
#include "jumptrack/recording/atomic_file.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <functional>
#include <map>
#include <sstream>

namespace jt::app {

namespace {

constexpr std::int64_t kFormatVersion = 1;
constexpr std::size_t kMaxCalibrationFileBytes = 64 * 1024;  // ours are about 1 kB
const char* const kRateScaleNames[3] = {"scale_rate_x", "scale_rate_y", "scale_rate_z"};

std::string num(double v) {
  std::ostringstream s;
  s.precision(10);
  s << v;
  std::string out = s.str();
  if (out.find_first_of(".eEn") == std::string::npos) out += ".0";
  return out;
}

std::string triple(const double v[3]) {
  return "[" + num(v[0]) + ", " + num(v[1]) + ", " + num(v[2]) + "]";
}

std::string quoted(const std::string& s) { return toml_quote(s); }

std::string found(const toml::node& n) {
  if (n.is_string()) return "a string";
  if (n.is_integer()) return "an integer";
  if (n.is_floating_point()) return "a number";
  if (n.is_boolean()) return "true/false";
  if (const toml::array* a = n.as_array()) return "an array of " + std::to_string(a->size());
  if (n.is_table()) return "a table";
  return "something else";
}

enum class Kind { kTriple, kNumber, kInteger, kString, kStringArray };

struct Key {
  Kind kind;
  bool required;
  std::function<bool(const toml::node&, CalibrationRecord&, std::string&)>
      read;  // string: what is wrong
};

const char* expected(Kind k) {
  switch (k) {
    case Kind::kTriple:
      return "an array of 3 numbers";
    case Kind::kNumber:
      return "a number";
    case Kind::kInteger:
      return "an integer";
    case Kind::kString:
      return "a string";
    case Kind::kStringArray:
      return "an array of strings";
  }
  return "";
}

/// Three finite entries within [lo, hi] (physical bounds:
/// docs/configuration.md#calibration-file-bounds).
Key triple_key(double* (*get)(CalibrationRecord&), double lo, double hi, const char* unit) {
  return {Kind::kTriple, true,
          [get, lo, hi, unit](const toml::node& n, CalibrationRecord& r, std::string& why) {
            const toml::array* a = n.as_array();
            if (!a || a->size() != 3) return false;
            double v[3];
            for (std::size_t i = 0; i < 3; ++i) {
              auto x = (*a)[i].value<double>();
              if (!x) return false;
              if (!(*x >= lo && *x <= hi)) {  // NaN and inf fail too
                why = "entry " + std::to_string(i + 1) + " = " + num(*x) +
                      " is out of range: expects [" + num(lo) + ", " + num(hi) + "] " + unit;
                return false;
              }
              v[i] = *x;
            }
            std::copy(v, v + 3, get(r));
            return true;
          }};
}

/// A string of at most kMaxCalibrationString bytes.
constexpr std::size_t kMaxCalibrationString = 256;
bool read_string(const toml::node& n, std::string& out, std::string& why) {
  auto v = n.value_exact<std::string>();
  if (!v) return false;
  if (v->size() > kMaxCalibrationString) {
    why = "is a string of " + std::to_string(v->size()) + " bytes: expects at most " +
          std::to_string(kMaxCalibrationString);
    return false;
  }
  out = *v;
  return true;
}

#define JT_R(expr) [](CalibrationRecord& r) -> double* { return r.expr; }

std::map<std::string, Key> make_keys() {
  {
    std::map<std::string, Key> m;
    m["calibration.format_version"] = {
        Kind::kInteger, true, [](const toml::node& n, CalibrationRecord&, std::string& why) {
          auto v = n.value_exact<std::int64_t>();
          if (!v) return false;
          if (*v != kFormatVersion) {
            why = "this program reads format_version " + std::to_string(kFormatVersion) +
                  ", found " + std::to_string(*v);
            return false;
          }
          return true;
        }};
    m["calibration.sensor_id"] = {Kind::kString, true,
                                  [](const toml::node& n, CalibrationRecord& r, std::string& why) {
                                    return read_string(n, r.sensor_id, why);
                                  }};
    m["calibration.source"] = {Kind::kString, true,
                               [](const toml::node& n, CalibrationRecord& r, std::string& why) {
                                 return read_string(n, r.source, why);
                               }};
    m["calibration.date_utc"] = {
        Kind::kString, true, [](const toml::node& n, CalibrationRecord& r, std::string& why) {
          auto v = n.value_exact<std::string>();
          if (!v) return false;
          int Y, M, D, h, mi, s;
          char z = 0;
          if (std::sscanf(v->c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%c", &Y, &M, &D, &h, &mi, &s, &z) !=
                  7 ||
              z != 'Z' || v->size() != 20) {
            why = "expects ISO 8601 UTC like 2025-03-01T12:00:00Z, found \"" + *v + "\"";
            return false;
          }
          r.date_utc = *v;
          return true;
        }};
    m["calibration.gravity_mps2"] = {
        Kind::kNumber, true, [](const toml::node& n, CalibrationRecord& r, std::string& why) {
          auto v = n.value<double>();
          if (!v) return false;
          if (!(*v > 1.0 && *v < 30.0)) {
            why = "must be in (1, 30) m/s^2, found " + num(*v);
            return false;
          }
          r.gravity_mps2 = *v;
          return true;
        }};
    m["calibration.poses"] = {Kind::kInteger, true,
                              [](const toml::node& n, CalibrationRecord& r, std::string& why) {
                                auto v = n.value_exact<std::int64_t>();
                                if (!v) return false;
                                if (*v < 1 || *v > 1000000) {
                                  why = "must be at least 1, found " + std::to_string(*v);
                                  return false;
                                }
                                r.poses = static_cast<int>(*v);
                                return true;
                              }};
    m["calibration.residual_rms_mps2"] = {
        Kind::kNumber, true, [](const toml::node& n, CalibrationRecord& r, std::string& why) {
          auto v = n.value<double>();
          if (!v) return false;
          if (!(*v >= 0.0 && *v <= 100.0)) {
            why = "must be in [0, 100] m/s^2, found " + num(*v);
            return false;
          }
          r.residual_rms_mps2 = *v;
          return true;
        }};
    m["calibration.temperature_c"] = {
        Kind::kNumber, false, [](const toml::node& n, CalibrationRecord& r, std::string& why) {
          auto v = n.value<double>();
          if (!v) return false;
          if (!(*v >= -100.0 && *v <= 200.0)) {
            why = "must be in [-100, 200] °C, found " + num(*v);
            return false;
          }
          r.has_temperature = true;
          r.temperature_c = *v;
          return true;
        }};
    m["calibration.not_estimated"] = {
        Kind::kStringArray, true, [](const toml::node& n, CalibrationRecord& r, std::string& why) {
          const toml::array* a = n.as_array();
          if (!a) return false;
          r.not_estimated.clear();
          if (a->size() > 64) {
            why = "lists " + std::to_string(a->size()) + " names: expects at most 64";
            return false;
          }
          for (const auto& e : *a) {
            auto v = e.value_exact<std::string>();
            if (!v) return false;
            bool known = std::find(std::begin(kRateScaleNames), std::end(kRateScaleNames), *v) !=
                         std::end(kRateScaleNames);
            for (int p = 0; p < calib::kParamCount; ++p)
              known = known || *v == calib::param_name(p);
            if (!known) {
              why = "unknown parameter name \"" + *v +
                    "\" (names as in [accel] and [gyro], e.g. scale_accel_y)";
              return false;
            }
            r.not_estimated.push_back(*v);
          }
          return true;
        }};
    m["accel.bias_mps2"] = triple_key(JT_R(errors.bias_accel_mps2), -20, 20, "m/s^2");
    m["accel.sigma_bias_mps2"] = triple_key(JT_R(sigma.bias_accel_mps2), 0, 20, "m/s^2");
    m["accel.scale"] = triple_key(JT_R(errors.scale_accel), 0.5, 2, "(sensitivity)");
    m["accel.sigma_scale"] = triple_key(JT_R(sigma.scale_accel), 0, 1, "");
    m["accel.misalignment_rad"] = triple_key(JT_R(errors.misalignment_accel_rad), -0.5, 0.5, "rad");
    m["accel.sigma_misalignment_rad"] =
        triple_key(JT_R(sigma.misalignment_accel_rad), 0, 0.5, "rad");
    m["gyro.bias_radps"] = triple_key(JT_R(errors.bias_rate_radps), -10, 10, "rad/s");
    m["gyro.sigma_bias_radps"] = triple_key(JT_R(sigma.bias_rate_radps), 0, 10, "rad/s");
    m["gyro.scale"] = triple_key(JT_R(errors.scale_rate), 0.5, 2, "(sensitivity)");
    m["gyro.sigma_scale"] = triple_key(JT_R(sigma.scale_rate), 0, 1, "");
    return m;
  }
}

// Built at program start, not on first use: the table is constant for the program's life.
const std::map<std::string, Key> kKeys = make_keys();
const std::map<std::string, Key>& keys() { return kKeys; }

#undef JT_R

std::string line_of(const std::string& origin, const toml::node& n) {
  return origin + ":" + std::to_string(n.source().begin.line);
}

bool walk(const toml::table& t, const std::string& prefix, const std::string& origin,
          CalibrationRecord& r, std::vector<std::string>& seen, std::string& error) {
  for (const auto& [key, node] : t) {
    const std::string path =
        prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
    const auto it = keys().find(path);
    if (it == keys().end()) {
      if (const toml::table* sub = node.as_table();
          sub && prefix.empty() && (path == "calibration" || path == "accel" || path == "gyro")) {
        if (!walk(*sub, path, origin, r, seen, error)) return false;
        continue;
      }
      std::string known;
      for (const auto& [name, unused] : keys()) {
        (void)unused;
        if (name.rfind(prefix + ".", 0) == 0)
          known += (known.empty() ? "" : ", ") + name.substr(prefix.size() + 1);
      }
      error = line_of(origin, node) + ": unknown key '" + path + "'" +
              (prefix.empty() ? std::string(" (sections: [calibration], [accel], [gyro])")
                              : " (known keys in [" + prefix + "]: " + known + ")");
      return false;
    }
    std::string why;
    if (!it->second.read(node, r, why)) {
      error = line_of(origin, node) + ": key '" + path + "' " +
              (why.empty()
                   ? "expects " + std::string(expected(it->second.kind)) + ", found " + found(node)
                   : why);
      return false;
    }
    seen.push_back(path);
  }
  return true;
}

}  // namespace

bool CalibrationRecord::estimated(const std::string& name) const {
  return std::find(not_estimated.begin(), not_estimated.end(), name) == not_estimated.end();
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

CalibrationRecord make_record(const calib::CalibrationResult& res, const std::string& sensor_id,
                              const std::string& source) {
  CalibrationRecord r;
  r.errors = res.errors;
  for (int i = 0; i < 3; ++i) {
    const std::size_t k = static_cast<std::size_t>(i);
    r.sigma.bias_accel_mps2[i] = res.sigma[calib::kBiasAccelX + k];
    r.sigma.scale_accel[i] = res.sigma[calib::kScaleAccelX + k];
    r.sigma.misalignment_accel_rad[i] = res.sigma[calib::kMisalignYZ + k];
    r.sigma.bias_rate_radps[i] = res.sigma[calib::kBiasRateX + k];
    r.sigma.scale_rate[i] = 0.0;
  }
  for (int p = 0; p < calib::kParamCount; ++p)
    if (!res.estimated[static_cast<std::size_t>(p)])
      r.not_estimated.push_back(calib::param_name(p));
  for (const char* n : kRateScaleNames) r.not_estimated.push_back(n);  // not fitted yet
  r.poses = res.poses;
  r.residual_rms_mps2 = res.residual_rms_mps2;
  r.gravity_mps2 = res.gravity_mps2;
  r.sensor_id = sensor_id;
  r.date_utc = utc_now_iso8601();
  r.has_temperature = res.has_temperature;
  r.temperature_c = res.temperature_c;
  r.source = source;
  return r;
}

std::string calibration_to_toml(const CalibrationRecord& r) {
  std::string o =
      "# jumptrack calibration (docs/calibration.md). Model: accel = scale o (M f) + bias,\n"
      "# M = I + N, N symmetric with N_yz = m_yz/2, N_zx = m_zx/2, N_xy = m_xy/2; rate = scale o w "
      "+ bias.\n"
      "# Every sigma is 1 sigma; parameters in not_estimated were held at nominal.\n";
  o += "[calibration]\n";
  o += "format_version = " + std::to_string(kFormatVersion) + "\n";
  o += "sensor_id = " + quoted(r.sensor_id) + "\n";
  o += "source = " + quoted(r.source) + "\n";
  o += "date_utc = " + quoted(r.date_utc) + "\n";
  o += "gravity_mps2 = " + num(r.gravity_mps2) + "\n";
  o += "poses = " + std::to_string(r.poses) + "\n";
  o += "residual_rms_mps2 = " + num(r.residual_rms_mps2) + "\n";
  if (r.has_temperature) o += "temperature_c = " + num(r.temperature_c) + "\n";
  o += "not_estimated = [";
  for (std::size_t i = 0; i < r.not_estimated.size(); ++i)
    o += (i ? ", " : "") + quoted(r.not_estimated[i]);
  o += "]\n\n[accel]\n";
  o += "bias_mps2 = " + triple(r.errors.bias_accel_mps2) + "\n";
  o += "sigma_bias_mps2 = " + triple(r.sigma.bias_accel_mps2) + "\n";
  o += "scale = " + triple(r.errors.scale_accel) + "\n";
  o += "sigma_scale = " + triple(r.sigma.scale_accel) + "\n";
  o += "misalignment_rad = " + triple(r.errors.misalignment_accel_rad) + "  # yz, zx, xy\n";
  o += "sigma_misalignment_rad = " + triple(r.sigma.misalignment_accel_rad) + "\n\n[gyro]\n";
  o += "bias_radps = " + triple(r.errors.bias_rate_radps) + "\n";
  o += "sigma_bias_radps = " + triple(r.sigma.bias_rate_radps) + "\n";
  o += "scale = " + triple(r.errors.scale_rate) + "\n";
  o += "sigma_scale = " + triple(r.sigma.scale_rate) + "\n";
  return o;
}

Result<CalibrationRecord> parse_calibration(const std::string& text, const std::string& origin) {
  if (text.size() > kMaxCalibrationFileBytes)
    return Status::failure(ErrorCode::kBadInput,
                           origin + ": calibration file is larger than " +
                               std::to_string(kMaxCalibrationFileBytes) +
                               " bytes (`jumptrack calibrate` writes about 1 kB: wrong file?)");
  if (std::string e = check_toml_dots(text, origin); !e.empty())
    return Status::failure(ErrorCode::kBadInput, e);
  toml::table table;
  try {
    table = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    return Status::failure(ErrorCode::kBadInput,
                           origin + ":" + std::to_string(e.source().begin.line) +
                               ": not valid TOML: " + std::string(e.description()));
  }
  CalibrationRecord r;
  std::vector<std::string> seen;
  std::string error;
  if (!walk(table, "", origin, r, seen, error)) return Status::failure(ErrorCode::kBadInput, error);
  for (const auto& [name, key] : keys())
    if (key.required && std::find(seen.begin(), seen.end(), name) == seen.end())
      return Status::failure(
          ErrorCode::kBadInput,
          origin + ": missing key '" + name + "' (" + expected(key.kind) +
              "); write the file with `jumptrack calibrate` or see docs/calibration.md");
  return r;
}

Result<CalibrationRecord> load_calibration(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f)
    return Status::failure(ErrorCode::kBadInput, "cannot read calibration file " + path +
                                                     ": no such file or not readable");
  std::string text;
  char buf[4096];
  std::size_t n;
  // At most one buffer past the bound: a huge file is refused without reading it all.
  while (text.size() <= kMaxCalibrationFileBytes && (n = std::fread(buf, 1, sizeof buf, f)) > 0)
    text.append(buf, n);
  std::fclose(f);
  return parse_calibration(text, path);
}

Status save_calibration(const std::string& path, const CalibrationRecord& record, bool overwrite,
                        const std::vector<std::string>& inputs) {
  // A full disk or a signal leaves nothing at `path`; an existing file keeps what it had.
  return rec::write_text_file(path, calibration_to_toml(record), overwrite, inputs);
}

std::string calibration_to_json(const CalibrationRecord& r, const calib::CalibrationResult& res) {
  // The numbers as in calibration.toml (10 digits, integral values with ".0").
  json::Writer w(json::Spacing::kSpaced, json::NumberFormat{10, false, true});
  auto xyz = [&w](const char* name, const double v[3]) {
    w.key(name).begin_array().value(v[0]).value(v[1]).value(v[2]).end_array();
  };
  w.begin_object();
  w.member("sensor_id", r.sensor_id).member("source", r.source).member("date_utc", r.date_utc);
  w.member("gravity_mps2", r.gravity_mps2).member("poses", r.poses);
  w.member("residual_rms_mps2", r.residual_rms_mps2).key("temperature_c");
  if (r.has_temperature)
    w.value(r.temperature_c);
  else
    w.null();
  xyz("bias_accel_mps2", r.errors.bias_accel_mps2);
  xyz("sigma_bias_accel_mps2", r.sigma.bias_accel_mps2);
  xyz("scale_accel", r.errors.scale_accel);
  xyz("sigma_scale_accel", r.sigma.scale_accel);
  xyz("misalignment_accel_rad", r.errors.misalignment_accel_rad);
  xyz("sigma_misalignment_accel_rad", r.sigma.misalignment_accel_rad);
  xyz("bias_rate_radps", r.errors.bias_rate_radps);
  xyz("sigma_bias_rate_radps", r.sigma.bias_rate_radps);
  w.key("not_estimated").begin_array();
  for (const auto& name : r.not_estimated) w.value(name);
  w.end_array();
  w.member("condition", res.observability.condition).member("rank", res.observability.rank);
  w.key("faces_missing").begin_array();
  for (const auto& f : res.observability.faces_missing) w.value(f.label());
  w.end_array();
  w.key("pose_list").begin_array();
  for (const auto& p : res.pose_info) {
    const double up[3] = {p.up_sensor(0), p.up_sensor(1), p.up_sensor(2)};
    w.begin_object();
    w.member("begin_s", static_cast<double>(p.pose.begin_ns) * 1e-9);
    w.member("end_s", static_cast<double>(p.pose.end_ns) * 1e-9);
    w.member("samples", p.pose.samples);
    xyz("up_sensor", up);
    w.key("face");
    if (p.is_face)
      w.value(p.face.label());
    else
      w.null();
    w.member("residual_mps2", p.residual_mps2);
    w.end_object();
  }
  w.end_array().end_object();
  return w.str();
}

// Parameters with a state set x0 and sigma0 from value and 1 sigma; the gyro bias then no longer
// comes from the first rest (the calibration averaged every rest).
void apply_calibration(const CalibrationRecord& c, FilterParams& p, InitOptions& init) {
  using namespace state;
  constexpr double kFloor = 1e-6;  // keeps P0 positive when a sigma is 0 (exact fit)
  for (int i = 0; i < 3; ++i) {
    const std::string a(1, "xyz"[i]);
    if (c.estimated("bias_accel_" + a + "_mps2")) {
      p.initial.bias_accel_mps2.value[i] = c.errors.bias_accel_mps2[i];
      p.initial.bias_accel_mps2.sigma[i] = std::max(kFloor, c.sigma.bias_accel_mps2[i]);
    }
    if (c.estimated("scale_accel_" + a)) {
      p.initial.scale_accel.value[i] = c.errors.scale_accel[i];
      p.initial.scale_accel.sigma[i] = std::max(kFloor, c.sigma.scale_accel[i]);
    }
    if (c.estimated("bias_rate_" + a + "_radps")) {
      p.initial.bias_rate_radps.value[i] = c.errors.bias_rate_radps[i];
      p.initial.bias_rate_radps.sigma[i] = std::max(kFloor, c.sigma.bias_rate_radps[i]);
      init.gyro_bias_from_first_rest = false;
    }
  }
}

// Misalignment and gyro sensitivity have no state: corrected in the samples (bias and scale stay).
bool needs_sample_correction(const SensorErrors& e) {
  bool any = false;
  for (int i = 0; i < 3; ++i)
    any = any || e.misalignment_accel_rad[i] != 0.0 || e.scale_rate[i] != 1.0;
  return any;
}

void correct_sample(const SensorErrors& e, jt::ImuSample& s) {
  const Eigen::Vector3d a = calib::correct_misalignment(
      Eigen::Vector3d(s.accel_sensor_mps2[0], s.accel_sensor_mps2[1], s.accel_sensor_mps2[2]), e);
  const Eigen::Vector3d w = calib::correct_rate_scale(
      Eigen::Vector3d(s.rate_sensor_radps[0], s.rate_sensor_radps[1], s.rate_sensor_radps[2]), e);
  for (int i = 0; i < 3; ++i) {
    s.accel_sensor_mps2[i] = static_cast<float>(a(i));
    s.rate_sensor_radps[i] = static_cast<float>(w(i));
  }
}

std::size_t correct_samples(const SensorErrors& e, std::vector<jt::ImuSample>& imu) {
  if (!needs_sample_correction(e)) return 0;
  for (auto& s : imu) correct_sample(e, s);
  return imu.size();
}

hal::Status CalibratedSource::read(jt::ImuSample* out, std::uint16_t capacity,
                                   std::int32_t timeout_ms, hal::SourceRead& result) {
  const hal::Status st = inner_.read(out, capacity, timeout_ms, result);
  for (std::uint16_t i = 0; i < result.samples; ++i) correct_sample(errors_, out[i]);
  return st;
}

bool mean_temperature(const std::vector<jt::ImuSample>& imu, double& mean_c) {
  double sum = 0.0;
  double n = 0.0;
  for (const auto& s : imu)
    if (s.has_temperature && std::isfinite(s.temperature_c)) {
      sum += static_cast<double>(s.temperature_c);
      n += 1.0;
    }
  if (n == 0.0) return false;
  mean_c = sum / n;
  return true;
}

}  // namespace jt::app
