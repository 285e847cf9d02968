// jumptrack allan: Allan deviation of a static recording, its noise terms, and the noise section
// of the filter configuration (docs/noise.md).
#include <array>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <initializer_list>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "commands.hpp"
#include "jumptrack/analysis/allan.hpp"
#include "jumptrack/recording/reader.hpp"

namespace jt::cli {
namespace {

struct AllanArgs {
  std::string in, out;
  std::vector<std::string> axes;
  bool json = false, overwrite = false;
  std::optional<double> begin_s, end_s;
  int points_per_decade = 10;
};

std::string num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[40];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

std::string json_string(const std::string& v) {
  std::string s = "\"";
  for (const char c : v) {
    if (c == '"' || c == '\\') s += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", static_cast<unsigned>(static_cast<unsigned char>(c)));
      s += b;
      continue;
    }
    s += c;
  }
  return s + "\"";
}

std::string json_array(const std::vector<allan::AllanPoint>& c, double allan::AllanPoint::*field) {
  std::string s = "[";
  for (std::size_t i = 0; i < c.size(); ++i) s += (i ? "," : "") + num(c[i].*field);
  return s + "]";
}

// Unit suffixes of one axis: the samples, N (unit sqrt(s) = unit / sqrt(Hz) integrated), density, walk.
struct Units {
  const char* value;       // "mps2"
  const char* white_key;   // "velocity_random_walk_mps_per_rts"
  const char* density_key; // "accel_noise_density_mps2_per_rthz"
  const char* shown;       // "m/s^2"
};
Units units_of(int axis) {
  if (allan::axis_is_gyro(axis)) return {"radps", "angle_random_walk_rad_per_rts", "rate_noise_density_radps_per_rthz", "rad/s"};
  return {"mps2", "velocity_random_walk_mps_per_rts", "accel_noise_density_mps2_per_rthz", "m/s^2"};
}

// The filter configuration keys computed from the curves (only those whose axes were analysed).
struct NoiseKey {
  std::string section, key, comment;
  double value = 0.0;
};

std::vector<NoiseKey> noise_keys(const allan::Analysis& an) {
  const double f = an.sampling.rate_hz;
  const allan::AxisResult* by_axis[allan::kAxisCount] = {};
  for (const auto& a : an.axes) by_axis[a.axis] = &a;
  std::vector<NoiseKey> keys;
  auto sigma = [&](int a) { return allan::sigma_per_sample(by_axis[a]->fit.white_at_1s, f); };
  auto largest = [&](std::initializer_list<int> axes, auto value, const char* what, bool* any_bound) {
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
    keys.push_back({pn, "bias_accel_walk_mps2_per_sqrts", v.second + (bound ? " (upper bound)" : ""), v.first});
  }
  if (have({3, 4, 5})) {
    bool bound = false;
    auto v = largest({3, 4, 5}, walk, "largest bias random walk of", &bound);
    keys.push_back({pn, "bias_rate_walk_radps_per_sqrts", v.second + (bound ? " (upper bound)" : ""), v.first});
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

std::string noise_toml(const AllanArgs& a, const allan::Analysis& an, const std::vector<NoiseKey>& keys) {
  std::ostringstream o;
  o << "# Noise section of the jumptrack filter configuration (jumptrack filter --config), written by\n"
    << "# `jumptrack allan " << a.in << "` on " << utc_now() << " from " << an.samples << " samples, "
    << num(an.sampling.duration_s) << " s at " << num(an.sampling.rate_hz) << " Hz (mean step).\n"
    << "# How: N = the overlapping Allan deviation's slope -1/2 line at tau = 1 s (white noise, unit/sqrt(Hz));\n"
    << "# [filter.measurement_noise] takes the white noise per sample at THIS rate, sigma = N * sqrt(rate_hz)\n"
    << "# (for another rate f use N * sqrt(f): see docs/noise.md); accel_xy is the larger of x and y, rate the\n"
    << "# largest of the three gyro axes. [filter.process_noise] bias_*_walk = K of the slope +1/2 line\n"
    << "# (sigma^2 = K^2 tau / 3); \"upper bound\": the curve did not rise within the recording, so K is at most\n"
    << "# min over tau of sigma_84%(tau) * sqrt(3 / tau). Bias instability has no key in the filter (see --json).\n";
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

std::string to_json(const AllanArgs& a, const allan::Analysis& an, const std::vector<NoiseKey>& keys) {
  const auto& s = an.sampling;
  std::ostringstream o;
  o << "{\"input\":" << json_string(a.in) << ",\"samples\":" << an.samples << ",\"duration_s\":" << num(s.duration_s)
    << ",\"rate_hz\":" << num(s.rate_hz) << ",\"tau0_s\":" << num(s.tau0_s) << ",\"dt_min_s\":" << num(s.dt_min_s)
    << ",\"dt_median_s\":" << num(s.dt_median_s) << ",\"dt_max_s\":" << num(s.dt_max_s)
    << ",\"irregular_steps\":" << s.irregular_steps
    << ",\"estimator\":\"overlapping Allan deviation of the integrated samples on a uniform grid of the mean step\""
    << ",\"confidence\":\"68.3 % chi-square interval, white-FM equivalent degrees of freedom (edf)\",\"axes\":[";
  for (std::size_t i = 0; i < an.axes.size(); ++i) {
    const auto& ax = an.axes[i];
    const auto& f = ax.fit;
    const Units u = units_of(ax.axis);
    const std::string v = u.value;
    o << (i ? "," : "") << "{\"axis\":\"" << allan::axis_name(ax.axis) << "\",\"unit\":\"" << u.shown << "\""
      << ",\"tau_s\":" << json_array(ax.curve, &allan::AllanPoint::tau_s)
      << ",\"adev_" << v << "\":" << json_array(ax.curve, &allan::AllanPoint::adev)
      << ",\"adev_low_" << v << "\":" << json_array(ax.curve, &allan::AllanPoint::adev_low)
      << ",\"adev_high_" << v << "\":" << json_array(ax.curve, &allan::AllanPoint::adev_high)
      << ",\"edf\":" << json_array(ax.curve, &allan::AllanPoint::edf)
      << ",\"" << u.white_key << "\":" << num(f.white_at_1s)
      << ",\"" << u.density_key << "\":" << num(allan::one_sided_density(f.white_at_1s))
      << ",\"sigma_per_sample_" << v << "\":" << num(allan::sigma_per_sample(f.white_at_1s, s.rate_hz))
      << ",\"sample_std_" << v << "\":" << num(ax.sample_std)
      << ",\"white_relative_sigma\":" << num(f.white_relative_sigma)
      << ",\"white_fit_tau_s\":[" << num(f.white_fit_tau_min_s) << "," << num(f.white_fit_tau_max_s) << "]"
      << ",\"white_fit_points\":" << f.white_fit_points << ",\"white_found\":" << (f.white_found ? "true" : "false")
      << ",\"bias_instability_" << v << "\":" << num(f.bias_instability)
      << ",\"bias_instability_tau_s\":" << num(f.bias_instability_tau_s)
      << ",\"bias_instability_is_upper_bound\":" << (f.bias_instability_is_upper_bound ? "true" : "false")
      << ",\"bias_walk_" << v << "_per_sqrts\":" << num(f.bias_walk_per_sqrts)
      << ",\"bias_walk_is_upper_bound\":" << (f.bias_walk_is_upper_bound ? "true" : "false") << "}";
  }
  o << "],\"noise_toml\":{";
  for (std::size_t i = 0; i < keys.size(); ++i)
    o << (i ? "," : "") << "\"" << keys[i].section << "." << keys[i].key << "\":" << num(keys[i].value);
  o << "}}";
  return o.str();
}

void print_table(const AllanArgs& a, const allan::Analysis& an) {
  const auto& s = an.sampling;
  std::printf("%s: %lld samples, %.1f s at %.2f Hz (dt min %.3f / median %.3f / max %.3f ms); overlapping Allan "
              "deviation, %d points per decade, 68 %% intervals\n",
              a.in.c_str(), static_cast<long long>(an.samples), s.duration_s, s.rate_hz, s.dt_min_s * 1e3,
              s.dt_median_s * 1e3, s.dt_max_s * 1e3, a.points_per_decade);
  std::printf("%-8s %-26s %-14s %-24s %-30s %s\n", "axis", "white N = adev(1 s)", "sigma/sample", "density (one-sided)",
              "bias instability (at tau)", "bias random walk");
  for (const auto& ax : an.axes) {
    const auto& f = ax.fit;
    const bool g = allan::axis_is_gyro(ax.axis);
    char white[64], sig[32], dens[48], bi[64], walk[48];
    std::snprintf(white, sizeof white, "%.4g %s +-%.1f%%%s", f.white_at_1s, g ? "rad/rts" : "m/s/rts",
                  100.0 * f.white_relative_sigma, f.white_found ? "" : " (?)");
    std::snprintf(sig, sizeof sig, "%.4g", allan::sigma_per_sample(f.white_at_1s, s.rate_hz));
    std::snprintf(dens, sizeof dens, "%.4g /rtHz", allan::one_sided_density(f.white_at_1s));
    std::snprintf(bi, sizeof bi, "%s%.3g (%.3g s)", f.bias_instability_is_upper_bound ? "<= " : "", f.bias_instability,
                  f.bias_instability_tau_s);
    std::snprintf(walk, sizeof walk, "%s%.3g /rts", f.bias_walk_is_upper_bound ? "<= " : "", f.bias_walk_per_sqrts);
    std::printf("%-8s %-26s %-14s %-24s %-30s %s\n", allan::axis_name(ax.axis), white, sig, dens, bi, walk);
  }
  std::printf("units: accel m/s^2, gyro rad/s; white fit where the slope is -1/2 +- 0.1, (?) = no such point; "
              "'<=' = upper bound (no floor / no rise within the recording)\n");
}

bool parse_axes(const std::vector<std::string>& names, std::array<bool, allan::kAxisCount>& sel, std::string& bad) {
  if (names.empty()) return true;
  sel.fill(false);
  for (const auto& n : names) {
    bool found = false;
    for (int a = 0; a < allan::kAxisCount; ++a) {
      const bool match = n == allan::axis_name(a) || n == "all" || (n == "accel" && a < 3) || (n == "gyro" && a >= 3);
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
  struct stat st{};
  return ::stat(p.c_str(), &st) == 0;
}

int run_allan(const AllanArgs& a) {
  allan::AnalysisOptions opt;
  std::string bad;
  if (!parse_axes(a.axes, opt.axes, bad))
    return fail("unknown axis '" + bad + "': expected accel_x, accel_y, accel_z, gyro_x, gyro_y, gyro_z, accel, gyro or all");
  opt.curve.points_per_decade = a.points_per_decade;
  if (!a.out.empty() && !a.overwrite && file_exists(a.out))
    return fail(a.out + " already exists: refusing to overwrite it (use --overwrite, or another -o)");

  rec::RecordingReader reader;
  if (auto s = reader.open(a.in); !s.ok) return fail(s.message);
  if (auto s = reader.check_imu_not_empty(); !s.ok) return fail(s.message);
  auto imu = reader.read_imu();
  if (!imu.ok) return fail(imu.message);
  std::vector<jt::ImuSample> samples;
  const std::int64_t t0 = imu.value.front().time_ns;
  for (const auto& s : imu.value) {
    const double t = static_cast<double>(s.time_ns - t0) * 1e-9;
    if ((a.begin_s && t < *a.begin_s) || (a.end_s && t >= *a.end_s)) continue;
    samples.push_back(s);
  }
  if (samples.empty())
    return fail(a.in + ": no samples between --begin-s and --end-s (the recording lasts " +
                num(static_cast<double>(imu.value.back().time_ns - t0) * 1e-9) + " s from its first sample)");

  auto r = allan::analyse(samples, opt);
  if (!r.ok) return fail(a.in + ": " + r.message);
  const auto keys = noise_keys(r.value);
  if (!a.out.empty()) {
    if (keys.empty()) return fail("-o " + a.out + ": the selected axes give no filter noise key (select accel or gyro axes)");
    std::ofstream f(a.out, std::ios::trunc);
    f << noise_toml(a, r.value, keys);
    f.close();
    if (!f) return fail("cannot write " + a.out + ": check that the folder exists and is writable");
  }
  if (a.json) {
    std::printf("%s\n", to_json(a, r.value, keys).c_str());
  } else {
    print_table(a, r.value);
    if (!a.out.empty()) std::printf("wrote %s\n", a.out.c_str());
  }
  return 0;
}

}  // namespace

Command add_allan(CLI::App& app) {
  auto a = std::make_shared<AllanArgs>();
  CLI::App* sub = app.add_subcommand("allan", "Allan deviation of a static recording: white noise, bias instability, filter noise");
  sub->add_option("input", a->in, "static recording (the sensor still for the whole recording)")->required();
  sub->add_flag("--json", a->json, "print one JSON object (curves and noise terms) instead of the table");
  sub->add_option("--axis", a->axes, "axes to analyse: accel_x..gyro_z, accel, gyro, all (default all; comma-separated)")
      ->delimiter(',');
  sub->add_option("-o,--output", a->out, "write the filter's noise section (TOML for jumptrack filter --config)");
  sub->add_flag("--overwrite", a->overwrite, "replace an existing -o file");
  sub->add_option("--begin-s", a->begin_s, "use samples from this time (s after the first sample)")->check(CLI::NonNegativeNumber);
  sub->add_option("--end-s", a->end_s, "use samples before this time (s after the first sample)")->check(CLI::PositiveNumber);
  sub->add_option("--points-per-decade", a->points_per_decade, "cluster times per decade of tau (default 10)")
      ->check(CLI::Range(1, 100));
  return {sub, [a] { return run_allan(*a); }};
}

}  // namespace jt::cli
