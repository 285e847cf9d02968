// Allan deviation of a static recording: see allan.hpp and docs/noise.md.
#include "jumptrack/analysis/allan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace jt::allan {
namespace {

constexpr double kFlickerFloor = 0.664;  // sqrt(2 ln 2 / pi)

std::string fmt(const char* f, double v) {
  char b[64];
  std::snprintf(b, sizeof b, f, v);
  return b;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double sample_value(const jt::ImuSample& s, int axis) {
  return axis < 3 ? static_cast<double>(s.accel_sensor_mps2[axis])
                  : static_cast<double>(s.rate_sensor_radps[axis - 3]);
}

}  // namespace

std::vector<std::int64_t> cluster_sizes(std::int64_t grid_points, const CurveOptions& options) {
  std::vector<std::int64_t> m;
  const double ppd = std::max(1, options.points_per_decade);
  const double m_max =
      std::floor(static_cast<double>(grid_points - 1) / std::max(2.0, options.min_clusters));
  for (int j = 0;; ++j) {
    const double v = std::round(std::pow(10.0, static_cast<double>(j) / ppd));
    if (v > m_max) break;
    const auto k = static_cast<std::int64_t>(v);
    if (m.empty() || k > m.back()) m.push_back(k);
  }
  return m;
}

std::vector<AllanPoint> overlapping_adev(const std::vector<double>& theta, double tau0_s,
                                         const CurveOptions& options) {
  return overlapping_adev(theta, tau0_s,
                          cluster_sizes(static_cast<std::int64_t>(theta.size()), options));
}

std::vector<AllanPoint> overlapping_adev(const std::vector<double>& theta, double tau0_s,
                                         const std::vector<std::int64_t>& sizes) {
  std::vector<AllanPoint> out;
  const auto n = static_cast<std::int64_t>(theta.size());
  for (const std::int64_t m : sizes) {
    if (m < 1 || n - 2 * m < 1) continue;
    const auto um = static_cast<std::size_t>(m);
    const std::size_t terms = static_cast<std::size_t>(n - 2 * m);
    double sum = 0.0;
    for (std::size_t j = 0; j < terms; ++j) {
      const double d = theta[j + 2 * um] - 2.0 * theta[j + um] + theta[j];
      sum += d * d;
    }
    AllanPoint p;
    p.cluster_samples = m;
    p.tau_s = static_cast<double>(m) * tau0_s;
    p.adev = std::sqrt(sum / (2.0 * p.tau_s * p.tau_s * static_cast<double>(terms)));
    p.edf = edf_white_fm(n, m);
    const auto ci = adev_interval(p.adev, p.edf, 1.0);
    p.adev_low = ci.first;
    p.adev_high = ci.second;
    out.push_back(p);
  }
  return out;
}

std::vector<double> integrate_uniform(const std::vector<double>& y, double tau0_s) {
  std::vector<double> theta(y.size() + 1, 0.0);
  for (std::size_t k = 0; k < y.size(); ++k) theta[k + 1] = theta[k] + y[k] * tau0_s;
  return theta;
}

std::vector<double> integrate_on_grid(const std::vector<std::int64_t>& times_ns,
                                      const std::vector<double>& y, double tau0_s) {
  const std::size_t n = std::min(times_ns.size(), y.size());
  if (n == 0) return {};
  double mean = 0.0;
  for (std::size_t k = 0; k < n; ++k) mean += y[k];
  mean /= static_cast<double>(n);
  // theta at the sample times t_0 .. t_{n-1} and at t_{n-1} + tau0 (the last sample's hold).
  std::vector<double> t(n + 1), th(n + 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) t[k] = static_cast<double>(times_ns[k] - times_ns[0]) * 1e-9;
  t[n] = t[n - 1] + tau0_s;
  for (std::size_t k = 0; k < n; ++k) th[k + 1] = th[k] + (y[k] - mean) * (t[k + 1] - t[k]);
  std::vector<double> grid(n + 1);
  std::size_t k = 0;
  for (std::size_t j = 0; j <= n; ++j) {
    const double tj = std::min(static_cast<double>(j) * tau0_s, t[n]);
    while (k + 1 < n && t[k + 1] <= tj) ++k;
    const double span = t[k + 1] - t[k];
    const double u = span > 0.0 ? std::clamp((tj - t[k]) / span, 0.0, 1.0) : 1.0;
    grid[j] = th[k] + u * (th[k + 1] - th[k]);
  }
  return grid;
}

double edf_white_fm(std::int64_t grid_points, std::int64_t m) {
  const double n = static_cast<double>(grid_points), mm = static_cast<double>(m);
  const double e =
      (3.0 * (n - 1.0) / (2.0 * mm) - 2.0 * (n - 2.0) / n) * 4.0 * mm * mm / (4.0 * mm * mm + 5.0);
  return std::max(e, 1.0);
}

double chi2_quantile(double nu, double z) {
  const double a = 2.0 / (9.0 * nu);
  const double c = std::max(1.0 - a + z * std::sqrt(a), 1e-6);
  return nu * c * c * c;
}

std::pair<double, double> adev_interval(double adev, double edf, double z) {
  return {adev * std::sqrt(edf / chi2_quantile(edf, std::fabs(z))),
          adev * std::sqrt(edf / chi2_quantile(edf, -std::fabs(z)))};
}

NoiseFit fit_noise(const std::vector<AllanPoint>& curve) {
  NoiseFit f;
  const std::size_t n = curve.size();
  if (n == 0) return f;
  std::vector<double> lt(n), ls(n), slope(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    lt[i] = std::log(curve[i].tau_s);
    ls[i] = std::log(std::max(curve[i].adev, std::numeric_limits<double>::min()));
  }
  for (std::size_t i = 0; i < n && n >= 2; ++i) {
    const std::size_t a = i == 0 ? 0 : i - 1, b = i + 1 == n ? n - 1 : i + 1;
    slope[i] = (ls[b] - ls[a]) / (lt[b] - lt[a]);
  }
  std::size_t i_min = 0;
  for (std::size_t i = 1; i < n; ++i)
    if (curve[i].adev < curve[i_min].adev) i_min = i;

  // White noise: the slope -1/2 points up to the minimum, N = sigma sqrt(tau), edf-weighted in log.
  double sw = 0.0, swl = 0.0, best_edf = 0.0;
  for (std::size_t i = 0; i <= i_min; ++i) {
    if (std::fabs(slope[i] + 0.5) > 0.1) continue;
    const double w = curve[i].edf;
    sw += w;
    swl += w * (ls[i] + 0.5 * lt[i]);
    best_edf = std::max(best_edf, w);
    if (f.white_fit_points == 0) f.white_fit_tau_min_s = curve[i].tau_s;
    f.white_fit_tau_max_s = curve[i].tau_s;
    ++f.white_fit_points;
  }
  if (f.white_fit_points > 0) {
    f.white_found = true;
    f.white_at_1s = std::exp(swl / sw);
  } else {
    std::size_t best = 0;
    for (std::size_t i = 0; i <= i_min; ++i)
      if (std::fabs(slope[i] + 0.5) < std::fabs(slope[best] + 0.5)) best = i;
    f.white_at_1s = curve[best].adev * std::sqrt(curve[best].tau_s);
    f.white_fit_tau_min_s = f.white_fit_tau_max_s = curve[best].tau_s;
    f.white_fit_points = 1;
    best_edf = curve[best].edf;
  }
  f.white_relative_sigma = 1.0 / std::sqrt(2.0 * best_edf);

  // Bias instability: the minimum. A floor only when the minimum lies clearly (2 sigma) above
  // the white line; otherwise the curve is still falling as white noise does: an upper bound.
  const AllanPoint& lo = curve[i_min];
  f.bias_instability = lo.adev / kFlickerFloor;
  f.bias_instability_tau_s = lo.tau_s;
  const double white_there = f.white_at_1s / std::sqrt(lo.tau_s);
  f.bias_instability_is_upper_bound = lo.adev < white_there * (1.0 + 2.0 / std::sqrt(2.0 * lo.edf));

  // Bias random walk: after the minimum, the points whose wide slope (over a decade, or what the
  // curve has) rises by at least 1/4 and that lie above the white line at 2 sigma; each gives
  // K^2 = 3 (sigma^2 - N^2 / tau) / tau (the white part removed), edf-weighted.
  auto wide_slope = [&](std::size_t i) {
    std::size_t a = i, b = i;
    while (a > 0 && lt[i] - lt[a] < 0.5 * std::log(10.0)) --a;
    while (b + 1 < n && lt[b] - lt[i] < 0.5 * std::log(10.0)) ++b;
    return b > a ? (ls[b] - ls[a]) / (lt[b] - lt[a]) : 0.0;
  };
  double kw = 0.0, kk = 0.0;
  int k_points = 0;
  for (std::size_t i = i_min + 1; i < n; ++i) {
    const AllanPoint& p = curve[i];
    const double white_sq = f.white_at_1s * f.white_at_1s / p.tau_s;
    const double low2 = adev_interval(p.adev, p.edf, 2.0).first;
    if (wide_slope(i) < 0.25 || low2 * low2 <= white_sq) continue;
    kw += p.edf;
    kk += p.edf * 3.0 * (p.adev * p.adev - white_sq) / p.tau_s;
    ++k_points;
  }
  if (k_points >= 2) {
    f.bias_walk_per_sqrts = std::sqrt(kk / kw);
  } else {
    // sigma^2(tau) >= K^2 tau / 3 at every tau: K <= sigma_high(tau) sqrt(3 / tau).
    f.bias_walk_is_upper_bound = true;
    f.bias_walk_per_sqrts = std::numeric_limits<double>::infinity();
    for (const auto& p : curve)
      f.bias_walk_per_sqrts =
          std::min(f.bias_walk_per_sqrts, p.adev_high * std::sqrt(3.0 / p.tau_s));
  }
  return f;
}

Result<Sampling> check_sampling(const std::vector<std::int64_t>& times_ns,
                                const SamplingLimits& limits) {
  const std::size_t n = times_ns.size();
  if (n < 100)
    return Status::failure(std::to_string(n) +
                           " samples are too few for an Allan deviation: record at least 10 s "
                           "(10 minutes or more for the bias instability)");
  Sampling s;
  std::vector<double> dt(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (times_ns[k + 1] < times_ns[k])
      return Status::failure("time goes backwards at sample " + std::to_string(k + 1) +
                             ": expected increasing timestamps (re-import the recording)");
    dt[k] = static_cast<double>(times_ns[k + 1] - times_ns[k]) * 1e-9;
  }
  s.duration_s = static_cast<double>(times_ns[n - 1] - times_ns[0]) * 1e-9;
  s.tau0_s = s.duration_s / static_cast<double>(n - 1);
  s.rate_hz = s.tau0_s > 0.0 ? 1.0 / s.tau0_s : 0.0;
  s.dt_median_s = median_of(dt);
  s.dt_min_s = *std::min_element(dt.begin(), dt.end());
  s.dt_max_s = *std::max_element(dt.begin(), dt.end());
  if (s.dt_median_s <= 0.0)
    return Status::failure(
        "most timestamps repeat (median step 0): expected one timestamp per sample");
  const std::string steps = "(dt min " + fmt("%.3f", s.dt_min_s * 1e3) + " / median " +
                            fmt("%.3f", s.dt_median_s * 1e3) + " / max " +
                            fmt("%.3f", s.dt_max_s * 1e3) + " ms)";
  for (std::size_t k = 0; k < dt.size(); ++k) {
    if (dt[k] > limits.max_gap_steps * s.dt_median_s)
      return Status::failure("gap of " + fmt("%.3f", dt[k]) + " s at " +
                             fmt("%.3f", static_cast<double>(times_ns[k] - times_ns[0]) * 1e-9) +
                             " s (more than " + fmt("%g", limits.max_gap_steps) + " median steps " +
                             steps +
                             "): the Allan deviation needs one continuous stretch of samples; "
                             "select one with --begin-s/--end-s");
    if (std::fabs(dt[k] - s.dt_median_s) > limits.max_step_deviation * s.dt_median_s)
      ++s.irregular_steps;
  }
  const double frac = static_cast<double>(s.irregular_steps) / static_cast<double>(dt.size());
  if (frac > limits.max_irregular_fraction)
    return Status::failure(
        "the sample rate is too irregular for an Allan deviation: " + fmt("%.1f", frac * 100.0) +
        " % of the steps differ from the median by more than " +
        fmt("%g", limits.max_step_deviation * 100.0) + " % " + steps + ", at most " +
        fmt("%g", limits.max_irregular_fraction * 100.0) +
        " % may; record with the sensor's own sample clock (regular timestamps)");
  if (s.duration_s < 10.0)
    return Status::failure("the recording lasts " + fmt("%.2f", s.duration_s) +
                           " s, too short for an Allan deviation: record at least 10 s (10 minutes "
                           "or more for the bias instability)");
  return s;
}

StaticCheck check_static(const std::vector<jt::ImuSample>& samples, const StaticLimits& limits) {
  StaticCheck c;
  if (samples.empty()) return c;
  const std::int64_t t0 = samples.front().time_ns;
  const double w_s = limits.window_s;
  struct Win {
    double begin_s = 0.0;
    int n = 0;
    std::array<double, kAxisCount> sum{}, sum2{};
  };
  std::vector<Win> wins;
  std::int64_t current = -1;
  for (const auto& s : samples) {
    const auto idx =
        static_cast<std::int64_t>(std::floor(static_cast<double>(s.time_ns - t0) * 1e-9 / w_s));
    if (idx != current) {
      wins.emplace_back();
      wins.back().begin_s = static_cast<double>(idx) * w_s;
      current = idx;
    }
    Win& w = wins.back();
    ++w.n;
    for (int a = 0; a < kAxisCount; ++a) {
      const double v = sample_value(s, a);
      w.sum[static_cast<std::size_t>(a)] += v;
      w.sum2[static_cast<std::size_t>(a)] += v * v;
    }
  }
  std::vector<std::array<double, kAxisCount>> mean, sd;
  std::vector<double> begin;
  for (const auto& w : wins) {
    if (w.n < 5) continue;
    std::array<double, kAxisCount> m{}, d{};
    for (std::size_t a = 0; a < kAxisCount; ++a) {
      m[a] = w.sum[a] / w.n;
      d[a] = std::sqrt(std::max(0.0, (w.sum2[a] - w.sum[a] * m[a]) / (w.n - 1)));
    }
    mean.push_back(m);
    sd.push_back(d);
    begin.push_back(w.begin_s);
  }
  c.windows = static_cast<int>(mean.size());
  if (mean.size() < 2) return c;
  std::string parts;
  for (std::size_t a = 0; a < kAxisCount; ++a) {
    const bool gyro = a >= 3;
    const char* unit = gyro ? "rad/s" : "m/s^2";
    std::vector<double> ms, ds;
    for (std::size_t i = 0; i < mean.size(); ++i) {
      ms.push_back(mean[i][a]);
      ds.push_back(sd[i][a]);
    }
    // The spread against the typical window; the mean against the start (so that the first
    // moving window is where the movement begins).
    const double m_ref = ms.front(), d_ref = median_of(ds);
    const double d_max = limits.std_factor * d_ref +
                         (gyro ? limits.rate_std_floor_radps : limits.accel_std_floor_mps2);
    const double m_tol = gyro ? limits.rate_mean_tolerance_radps : limits.accel_mean_tolerance_mps2;
    MovingPart p;
    p.axis = axis_name(static_cast<int>(a));
    double worst_d = 0.0, worst_m = 0.0;
    for (std::size_t i = 0; i < mean.size(); ++i) {
      const bool bad_d = sd[i][a] > d_max, bad_m = std::fabs(mean[i][a] - m_ref) > m_tol;
      if (!bad_d && !bad_m) continue;
      if (p.windows == 0) {
        p.begin_s = begin[i];
        p.end_s = begin[i] + w_s;
      }
      ++p.windows;
      worst_d = std::max(worst_d, sd[i][a]);
      worst_m = std::max(worst_m, std::fabs(mean[i][a] - m_ref));
    }
    if (p.windows == 0) continue;
    p.why = "std up to " + fmt("%.3g", worst_d) + " " + unit + " (typical " + fmt("%.3g", d_ref) +
            "), mean off the start by up to " + fmt("%.3g", worst_m) + " " + unit;
    parts += std::string(parts.empty() ? "" : "; ") + p.axis + " moves in " +
             std::to_string(p.windows) + " of " + std::to_string(c.windows) + " windows of " +
             fmt("%g", w_s) + " s, first at " + fmt("%.1f", p.begin_s) + "-" +
             fmt("%.1f", p.end_s) + " s (" + p.why + ")";
    c.moving.push_back(p);
  }
  if (!c.moving.empty()) {
    c.is_static = false;
    c.message = "not a static recording: " + parts +
                "; the Allan deviation needs the sensor still for the whole recording: record it "
                "standing still on a "
                "solid surface, or select a still part with --begin-s/--end-s";
  }
  return c;
}

const char* axis_name(int axis) {
  static const char* const names[kAxisCount] = {"accel_x", "accel_y", "accel_z",
                                                "gyro_x",  "gyro_y",  "gyro_z"};
  return axis >= 0 && axis < kAxisCount ? names[axis] : "?";
}

bool axis_is_gyro(int axis) { return axis >= 3; }

Result<Analysis> analyse(const std::vector<jt::ImuSample>& samples,
                         const AnalysisOptions& options) {
  if (samples.empty()) return Status::failure("no IMU samples: record a static recording first");
  const std::int64_t t0 = samples.front().time_ns;
  for (const auto& s : samples) {
    bool finite = true;
    for (int a = 0; a < kAxisCount; ++a) finite = finite && std::isfinite(sample_value(s, a));
    const double t = static_cast<double>(s.time_ns - t0) * 1e-9;
    if (!finite)
      return Status::failure("sample at " + fmt("%.3f", t) +
                             " s is not finite (NaN): the Allan deviation needs every "
                             "sample; select a stretch without them with --begin-s/--end-s");
    if ((s.flags & jt::kFlagSaturatedAny) != 0)
      return Status::failure("sample at " + fmt("%.3f", t) +
                             " s is saturated: a static recording must stay within the "
                             "sensor's range; use a larger range");
  }
  std::vector<std::int64_t> times;
  times.reserve(samples.size());
  for (const auto& s : samples) times.push_back(s.time_ns);
  auto sampling = check_sampling(times, options.sampling);
  if (!sampling.ok()) return Status(sampling);
  if (options.check_static) {
    const StaticCheck c = check_static(samples, options.still);
    if (!c.is_static) return Status::failure(c.message);
  }
  Analysis out;
  out.sampling = sampling.value();
  out.samples = static_cast<std::int64_t>(samples.size());
  std::vector<double> y(samples.size());
  for (int a = 0; a < kAxisCount; ++a) {
    if (!options.axes[static_cast<std::size_t>(a)]) continue;
    double mean = 0.0;
    for (std::size_t k = 0; k < samples.size(); ++k) {
      y[k] = sample_value(samples[k], a);
      mean += y[k];
    }
    mean /= static_cast<double>(y.size());
    double ss = 0.0;
    for (const double v : y) ss += (v - mean) * (v - mean);
    AxisResult r;
    r.axis = a;
    r.sample_std = std::sqrt(ss / static_cast<double>(y.size() - 1));
    r.curve = overlapping_adev(integrate_on_grid(times, y, out.sampling.tau0_s),
                               out.sampling.tau0_s, options.curve);
    r.fit = fit_noise(r.curve);
    out.axes.push_back(std::move(r));
  }
  return out;
}

double sigma_per_sample(double white_at_1s, double rate_hz) {
  return white_at_1s * std::sqrt(rate_hz);
}
double one_sided_density(double white_at_1s) { return std::sqrt(2.0) * white_at_1s; }

}  // namespace jt::allan
