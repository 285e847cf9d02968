// jumptrack allan as a library function (use_cases.hpp): Allan deviation of a static recording,
// its noise terms and the noise section of the filter configuration (docs/noise.md).
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <initializer_list>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include <sys/stat.h>

#include "jumptrack/analysis/json.hpp"
#include "jumptrack/app/use_cases.hpp"
#include "jumptrack/analysis/allan.hpp"
#include "jumptrack/recording/atomic_file.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::app {
namespace {

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// Unit suffixes of one axis: the samples, N (unit sqrt(s) = unit / sqrt(Hz) integrated), density,
// walk.
struct Units {
  const char* value;        // "mps2"
  const char* white_key;    // "velocity_random_walk_mps_per_rts"
  const char* density_key;  // "accel_noise_density_mps2_per_rthz"
  const char* shown;        // "m/s^2"
};
Units units_of(int axis) {
  if (allan::axis_is_gyro(axis))
    return {"radps", "angle_random_walk_rad_per_rts", "rate_noise_density_radps_per_rthz", "rad/s"};
  return {"mps2", "velocity_random_walk_mps_per_rts", "accel_noise_density_mps2_per_rthz", "m/s^2"};
}

// The filter configuration keys computed from the curves (only those whose axes were analysed).
std::vector<NoiseKey> noise_keys(const allan::Analysis& an) {
  const double f = an.sampling.rate_hz;
  const allan::AxisResult* by_axis[allan::kAxisCount] = {};
  for (const auto& a : an.axes) by_axis[a.axis] = &a;
  std::vector<NoiseKey> keys;
  auto sigma = [&](int a) { return allan::sigma_per_sample(by_axis[a]->fit.white_at_1s, f); };
  auto largest = [&](std::initializer_list<int> axes, auto value, const char* what,
                     bool* any_bound) {
    double best = 0.0;
    std::string parts;
    for (int a : axes) {
      const double v = value(a);
      best = std::max(best, v);
      parts += std::string(parts.empty() ? "" : ", ") + allan::axis_name(a) + " " + num(v);
      if (any_bound && by_axis[a]->fit.bias_walk_is_upper_bound) *any_bound = true;
    }
    return std::make_pair(best, std::string(what) + ": " + parts);
  };
  auto have = [&](std::initializer_list<int> axes) {
    for (int a : axes)
      if (!by_axis[a]) return false;
    return true;
  };
  const std::string mn = "filter.measurement_noise", pn = "filter.process_noise";
  if (have({0, 1})) {
    auto v = largest({0, 1}, sigma, "largest per-sample sigma of", nullptr);
    keys.push_back({mn, "accel_xy_mps2", v.second, v.first});
  }
  if (have({2})) keys.push_back({mn, "accel_z_mps2", "per-sample sigma of accel_z", sigma(2)});
  if (have({3, 4, 5})) {
    auto v = largest({3, 4, 5}, sigma, "largest per-sample sigma of", nullptr);
    keys.push_back({mn, "rate_radps", v.second, v.first});
  }
  auto walk = [&](int a) { return by_axis[a]->fit.bias_walk_per_sqrts; };
  if (have({0, 1, 2})) {
    bool bound = false;
    auto v = largest({0, 1, 2}, walk, "largest bias random walk of", &bound);
    keys.push_back({pn, "bias_accel_walk_mps2_per_sqrts",
                    v.second + (bound ? " (upper bound)" : ""), v.first});
  }
  if (have({3, 4, 5})) {
    bool bound = false;
    auto v = largest({3, 4, 5}, walk, "largest bias random walk of", &bound);
    keys.push_back({pn, "bias_rate_walk_radps_per_sqrts",
                    v.second + (bound ? " (upper bound)" : ""), v.first});
  }
  return keys;
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return b;
}

std::string noise_toml(const AllanRequest& a, const allan::Analysis& an,
                       const std::vector<NoiseKey>& keys) {
  std::ostringstream o;
  o << "# Noise section of the jumptrack filter configuration (jumptrack filter --config), written "
       "by\n"
    << "# `jumptrack allan " << a.in << "` on " << utc_now() << " from " << an.samples
    << " samples, " << num(an.sampling.duration_s) << " s at " << num(an.sampling.rate_hz)
    << " Hz (mean step).\n"
    << "# How: N = the overlapping Allan deviation's slope -1/2 line at tau = 1 s (white noise, "
       "unit/sqrt(Hz));\n"
    << "# [filter.measurement_noise] takes the white noise per sample at THIS rate, sigma = N * "
       "sqrt(rate_hz)\n"
    << "# (for another rate f use N * sqrt(f): see docs/noise.md); accel_xy is the larger of x and "
       "y, rate the\n"
    << "# largest of the three gyro axes. [filter.process_noise] bias_*_walk = K of the slope +1/2 "
       "line\n"
    << "# (sigma^2 = K^2 tau / 3); \"upper bound\": the curve did not rise within the recording, "
       "so K is at most\n"
    << "# min over tau of sigma_84%(tau) * sqrt(3 / tau). Bias instability has no key in the "
       "filter (see --json).\n";
  std::string section;
  for (const auto& k : keys) {
    if (k.section != section) {
      o << "\n[" << k.section << "]\n";
      section = k.section;
    }
    o << k.key << " = " << num(k.value) << "  # " << k.comment << "\n";
  }
  return o.str();
}

bool parse_axes(const std::vector<std::string>& names, std::array<bool, allan::kAxisCount>& sel,
                std::string& bad) {
  if (names.empty()) return true;
  sel.fill(false);
  for (const auto& n : names) {
    bool found = false;
    for (int a = 0; a < allan::kAxisCount; ++a) {
      const bool match = n == allan::axis_name(a) || n == "all" || (n == "accel" && a < 3) ||
                         (n == "gyro" && a >= 3);
      if (match) sel[static_cast<std::size_t>(a)] = found = true;
    }
    if (!found) {
      bad = n;
      return false;
    }
  }
  return true;
}

bool file_exists(const std::string& p) {
  struct stat st {};
  return ::stat(p.c_str(), &st) == 0;
}

}  // namespace

std::string allan_to_json(const AllanRequest& a, const AllanReport& report) {
  const allan::Analysis& an = report.analysis;
  const std::vector<NoiseKey>& keys = report.keys;
  const auto& s = an.sampling;
  json::Writer w(json::Spacing::kCompact, json::NumberFormat{6, false, false});
  auto curve = [&w](const std::string& name, const std::vector<allan::AllanPoint>& c,
                    double allan::AllanPoint::*field) {
    w.key(name).begin_array();
    for (const auto& p : c) w.value(p.*field);
    w.end_array();
  };
  w.begin_object();
  w.member("input", a.in).member("samples", an.samples).member("duration_s", s.duration_s);
  w.member("rate_hz", s.rate_hz).member("tau0_s", s.tau0_s).member("dt_min_s", s.dt_min_s);
  w.member("dt_median_s", s.dt_median_s).member("dt_max_s", s.dt_max_s);
  w.member("irregular_steps", s.irregular_steps);
  w.member(
      "estimator",
      "overlapping Allan deviation of the integrated samples on a uniform grid of the mean step");
  w.member("confidence",
           "68.3 % chi-square interval, white-FM equivalent degrees of freedom (edf)");
  w.key("axes").begin_array();
  for (const auto& ax : an.axes) {
    const auto& f = ax.fit;
    const Units u = units_of(ax.axis);
    const std::string v = u.value;
    w.begin_object().member("axis", allan::axis_name(ax.axis)).member("unit", u.shown);
    curve("tau_s", ax.curve, &allan::AllanPoint::tau_s);
    curve("adev_" + v, ax.curve, &allan::AllanPoint::adev);
    curve("adev_low_" + v, ax.curve, &allan::AllanPoint::adev_low);
    curve("adev_high_" + v, ax.curve, &allan::AllanPoint::adev_high);
    curve("edf", ax.curve, &allan::AllanPoint::edf);
    w.member(u.white_key, f.white_at_1s);
    w.member(u.density_key, allan::one_sided_density(f.white_at_1s));
    w.member("sigma_per_sample_" + v, allan::sigma_per_sample(f.white_at_1s, s.rate_hz));
    w.member("sample_std_" + v, ax.sample_std);
    w.member("white_relative_sigma", f.white_relative_sigma);
    w.key("white_fit_tau_s")
        .begin_array()
        .value(f.white_fit_tau_min_s)
        .value(f.white_fit_tau_max_s)
        .end_array();
    w.member("white_fit_points", f.white_fit_points).member("white_found", f.white_found);
    w.member("bias_instability_" + v, f.bias_instability);
    w.member("bias_instability_tau_s", f.bias_instability_tau_s);
    w.member("bias_instability_is_upper_bound", f.bias_instability_is_upper_bound);
    w.member("bias_walk_" + v + "_per_sqrts", f.bias_walk_per_sqrts);
    w.member("bias_walk_is_upper_bound", f.bias_walk_is_upper_bound);
    w.end_object();
  }
  w.end_array();
  w.key("noise_toml").begin_object();
  for (const auto& k : keys) w.member(k.section + "." + k.key, k.value);
  w.end_object();
  w.end_object();
  return w.str();
}

Result<AllanReport> allan_recording(const AllanRequest& a) {
  allan::AnalysisOptions opt;
  std::string bad;
  if (!parse_axes(a.axes, opt.axes, bad))
    return Status::failure(
        "unknown axis '" + bad +
        "': expected accel_x, accel_y, accel_z, gyro_x, gyro_y, gyro_z, accel, gyro or all");
  opt.curve.points_per_decade = a.points_per_decade;
  // Refused before the analysis; write_text_file() checks again.
  if (!a.out.empty() && !a.overwrite && file_exists(a.out))
    return Status::failure(ErrorCode::kOutputRefused, rec::already_exists_message(a.out));
  if (!a.out.empty()) {
    if (auto s = rec::check_output_not_input(a.out, {a.in}); !s.ok()) return s;
  }

  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok()) return input_failure(s);
  if (auto s = reader.check_imu_not_empty(); !s.ok()) return input_failure(s);
  auto imu = reader.read_imu();
  if (!imu.ok()) return input_failure(imu);
  std::vector<jt::ImuSample> samples;
  const std::int64_t t0 = imu.value().front().time_ns;
  for (const auto& s : imu.value()) {
    const double t = static_cast<double>(s.time_ns - t0) * 1e-9;
    if ((a.begin_s && t < *a.begin_s) || (a.end_s && t >= *a.end_s)) continue;
    samples.push_back(s);
  }
  if (samples.empty())
    return Status::failure(a.in +
                           ": no samples between --begin-s and --end-s (the recording lasts " +
                           num(static_cast<double>(imu.value().back().time_ns - t0) * 1e-9) +
                           " s from its first sample)");

  auto r = allan::analyse(samples, opt);
  if (!r.ok()) return with_context(r, a.in + ": ");
  const auto keys = noise_keys(r.value());
  if (!a.out.empty()) {
    if (keys.empty())
      return Status::failure(
          "-o " + a.out +
          ": the selected axes give no filter noise key (select accel or gyro axes)");
    // A temporary moved into place when complete: a full disk leaves nothing at a.out.
    if (auto s = rec::write_text_file(a.out, noise_toml(a, r.value(), keys), a.overwrite, {a.in});
        !s.ok())
      return s;
  }
  return AllanReport{std::move(r.value()), keys};
}

}  // namespace jt::app
