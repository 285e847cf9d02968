// Allan deviation (issue 5, noise analysis). Expectations: the closed forms of the Allan
// variance for white noise (sigma^2 / (tau f)) and for a random walk (K^2 tau / 3) on synthetic
// series of known parameters, and the simulator's configured noise (its sensor profile) for
// `sim static`.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "jumptrack/analysis/allan.hpp"
#include "jumptrack/host_sim/random.hpp"
#include "jumptrack/host_sim/sensor_profile.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "jumptrack/core/constants.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::allan;

namespace {

std::vector<double> white(std::size_t n, double sigma, std::uint64_t seed) {
  sim::Rng rng(seed);
  std::vector<double> y(n);
  for (auto& v : y) v = sigma * rng.normal();
  return y;
}

std::vector<double> random_walk(std::size_t n, double k_per_sqrts, double tau0_s,
                                std::uint64_t seed) {
  sim::Rng rng(seed);
  std::vector<double> y(n);
  double b = 0.0;
  for (auto& v : y) {
    b += k_per_sqrts * std::sqrt(tau0_s) * rng.normal();
    v = b;
  }
  return y;
}

double adev_at(const std::vector<AllanPoint>& c, double tau_s) {
  const AllanPoint* best = &c.front();
  for (const auto& p : c)
    if (std::fabs(std::log(p.tau_s / tau_s)) < std::fabs(std::log(best->tau_s / tau_s))) best = &p;
  CHECK_TEXT(std::fabs(std::log(best->tau_s / tau_s)) < 0.01, "no curve point at the asked tau");
  return best->adev;
}

sim::SimResult sim_static(const std::string& sensor, double rate_hz, double duration_s,
                          double gyro_range_dps = 0.0, double accel_range_g = 0.0) {
  sim::SimOptions o;
  o.motion = "static";
  o.sensor = sensor;
  o.rate_hz = rate_hz;
  o.duration_s = duration_s;
  o.seed = 3;
  o.imu.gyro_range_dps = gyro_range_dps;
  o.imu.accel_range_g = accel_range_g;
  auto r = sim::simulate(o);
  CHECK_TEXT(r.ok(), r.message().c_str());
  return r.value();
}

}  // namespace

TEST_GROUP(Allan){};

// White noise of per-sample sigma at rate f: sigma(tau) = sigma / sqrt(tau f) at every tau,
// inside each point's confidence interval.
TEST(Allan, WhiteNoiseIsSigmaOverSqrtTauRate) {
  const double f = 100.0, sigma = 0.05, tau0 = 1.0 / f;
  const auto curve = overlapping_adev(integrate_uniform(white(200000, sigma, 11), tau0), tau0);
  CHECK(curve.size() >= 40);
  int inside_1 = 0;
  for (const auto& p : curve) {
    const double expected = sigma / std::sqrt(p.tau_s * f);
    // 4 sigma per point: about 40 correlated points, so that one run passes by chance with ~0.3 %.
    const auto ci4 = adev_interval(p.adev, p.edf, 4.0);
    char line[200];
    std::snprintf(line, sizeof line,
                  "tau %8.3f s adev %.4e expected %.4e 68%% [%.4e, %.4e] edf %.0f", p.tau_s, p.adev,
                  expected, p.adev_low, p.adev_high, p.edf);
    CHECK_TEXT(expected >= ci4.first && expected <= ci4.second, line);
    if (expected >= p.adev_low && expected <= p.adev_high) ++inside_1;
  }
  // 68 % expected inside the 1-sigma interval; neighbouring points are correlated, so loosely.
  const double frac = static_cast<double>(inside_1) / static_cast<double>(curve.size());
  CHECK_TEXT(frac >= 0.45, ("fraction inside the 68 % interval: " + std::to_string(frac)).c_str());

  const NoiseFit fit = fit_noise(curve);
  CHECK(fit.white_found);
  const double n_true = sigma / std::sqrt(f);
  DOUBLES_EQUAL(n_true, fit.white_at_1s, 3.0 * fit.white_relative_sigma * n_true);
  DOUBLES_EQUAL(sigma, sigma_per_sample(fit.white_at_1s, f), 0.03 * sigma);
  // Nothing but white noise: no floor and no walk, only bounds.
  CHECK(fit.bias_instability_is_upper_bound);
  CHECK(fit.bias_walk_is_upper_bound);
  CHECK(fit.bias_instability >= curve.back().adev / 0.664 * 0.999);
}

// The confidence is right: over 40 independent runs, sigma(tau) / expected has mean 1 and the
// relative spread 1 / sqrt(2 edf) that the interval assumes (white FM edf), at tau = 0.1, 1, 10 s.
TEST(Allan, ConfidenceMatchesTheSpreadOverRuns) {
  const double f = 100.0, sigma = 0.05, tau0 = 1.0 / f;
  const std::vector<std::int64_t> m = {10, 100, 1000};
  std::vector<double> sum(3, 0.0), sum2(3, 0.0), edf(3, 0.0);
  const int runs = 40;
  for (int r = 0; r < runs; ++r) {
    const auto c = overlapping_adev(
        integrate_uniform(white(100000, sigma, 100 + static_cast<std::uint64_t>(r)), tau0), tau0,
        m);
    LONGS_EQUAL(3, static_cast<long>(c.size()));
    for (std::size_t i = 0; i < 3; ++i) {
      const double ratio = c[i].adev / (sigma / std::sqrt(c[i].tau_s * f));
      sum[i] += ratio;
      sum2[i] += ratio * ratio;
      edf[i] = c[i].edf;
    }
  }
  for (std::size_t i = 0; i < 3; ++i) {
    const double mean = sum[i] / runs, sd = std::sqrt((sum2[i] - runs * mean * mean) / (runs - 1));
    const double predicted = 1.0 / std::sqrt(2.0 * edf[i]);
    char line[160];
    std::snprintf(line, sizeof line,
                  "m %lld: mean ratio %.4f, spread %.4f, predicted %.4f (edf %.0f)",
                  static_cast<long long>(m[i]), mean, sd, predicted, edf[i]);
    UT_PRINT(line);
    CHECK_TEXT(std::fabs(mean - 1.0) <= 4.0 * predicted / std::sqrt(static_cast<double>(runs)),
               line);
    // The spread of a standard deviation from 40 runs is itself known to about 11 %.
    CHECK_TEXT(sd >= 0.6 * predicted && sd <= 1.4 * predicted, line);
  }
}

// A random walk b of K per sqrt(s): sigma^2(tau) = K^2 tau / 3: slope +1/2.
TEST(Allan, RandomWalkHasSlopePlusHalf) {
  const double f = 100.0, tau0 = 1.0 / f, k = 1e-3;
  const auto curve =
      overlapping_adev(integrate_uniform(random_walk(200000, k, tau0, 12), tau0), tau0);
  const double s1 = adev_at(curve, 1.0), s10 = adev_at(curve, 10.0), s100 = adev_at(curve, 100.0);
  const double slope_short = std::log(s10 / s1) / std::log(10.0);
  const double slope_long = std::log(s100 / s10) / std::log(10.0);
  DOUBLES_EQUAL(0.5, slope_short, 0.05);
  DOUBLES_EQUAL(0.5, slope_long, 0.2);  // few clusters at 100 s of 2000 s
  DOUBLES_EQUAL(k * std::sqrt(1.0 / 3.0), s1, 0.1 * k * std::sqrt(1.0 / 3.0));
  DOUBLES_EQUAL(k * std::sqrt(10.0 / 3.0), s10, 0.25 * k * std::sqrt(10.0 / 3.0));
}

// White noise plus a walk: both terms, each from its own part of the curve.
TEST(Allan, WhitePlusWalkRecoversBoth) {
  const double f = 100.0, tau0 = 1.0 / f, sigma = 0.05, k = 1e-3;
  const std::size_t n = 400000;
  std::vector<double> y = white(n, sigma, 21);
  const std::vector<double> b = random_walk(n, k, tau0, 22);
  for (std::size_t i = 0; i < n; ++i) y[i] += b[i];
  const auto curve = overlapping_adev(integrate_uniform(y, tau0), tau0);
  const NoiseFit fit = fit_noise(curve);
  DOUBLES_EQUAL(sigma / std::sqrt(f), fit.white_at_1s, 0.05 * sigma / std::sqrt(f));
  CHECK_FALSE(fit.bias_walk_is_upper_bound);
  DOUBLES_EQUAL(k, fit.bias_walk_per_sqrts, 0.3 * k);
  // The minimum is near where white and walk cross, N^2 / tau = K^2 tau / 3 at tau = sqrt(3) N / K
  // = 8.7 s.
  CHECK(fit.bias_instability_tau_s > 3.0 && fit.bias_instability_tau_s < 25.0);
  CHECK_FALSE(fit.bias_instability_is_upper_bound);
}

// Real timestamps: regular ones give exactly the uniform integral of y - mean; jittered ones
// (the host's clock, the samples still regular) give the same white noise.
TEST(Allan, TimestampsAreUsed) {
  const double f = 200.0, tau0 = 1.0 / f, sigma = 0.02;
  const std::vector<double> y = white(20000, sigma, 31);
  std::vector<std::int64_t> t(y.size());
  for (std::size_t i = 0; i < t.size(); ++i) t[i] = static_cast<std::int64_t>(i) * 5000000;
  double mean = 0.0;
  for (const double v : y) mean += v;
  mean /= static_cast<double>(y.size());
  std::vector<double> centred(y);
  for (auto& v : centred) v -= mean;
  const auto a = integrate_on_grid(t, y, tau0), b = integrate_uniform(centred, tau0);
  LONGS_EQUAL(static_cast<long>(b.size()), static_cast<long>(a.size()));
  for (std::size_t i = 0; i < a.size(); ++i) DOUBLES_EQUAL(b[i], a[i], 1e-12);

  sim::Rng rng(32);
  for (std::size_t i = 1; i + 1 < t.size(); ++i)
    t[i] += static_cast<std::int64_t>(std::lround(1e5 * rng.normal()));
  auto s = check_sampling(t);
  CHECK_TEXT(s.ok(), s.message().c_str());
  const NoiseFit fit =
      fit_noise(overlapping_adev(integrate_on_grid(t, y, s.value().tau0_s), s.value().tau0_s));
  DOUBLES_EQUAL(sigma, sigma_per_sample(fit.white_at_1s, s.value().rate_hz), 0.05 * sigma);
}

TEST(Allan, IrregularSamplingIsRefused) {
  std::vector<std::int64_t> t;
  for (std::int64_t i = 0; i < 3000; ++i) t.push_back(i * 10000000);
  CHECK(check_sampling(t).ok());
  DOUBLES_EQUAL(100.0, check_sampling(t).value().rate_hz, 1e-9);

  std::vector<std::int64_t> gap(t);
  for (std::size_t i = 1500; i < gap.size(); ++i) gap[i] += 2000000000;  // 2 s lost at 15 s
  auto g = check_sampling(gap);
  CHECK_FALSE(g.ok());
  STRCMP_CONTAINS("gap of 2.010 s at 14.990 s", g.message().c_str());
  STRCMP_CONTAINS("--begin-s/--end-s", g.message().c_str());

  std::vector<std::int64_t> irr(t);
  for (std::size_t i = 0; i < irr.size(); ++i)
    irr[i] += (i % 2) * 4000000;  // steps 14, 6, 14, ... ms
  auto r = check_sampling(irr);
  CHECK_FALSE(r.ok());
  STRCMP_CONTAINS("too irregular", r.message().c_str());

  std::vector<std::int64_t> shortrec(t.begin(), t.begin() + 500);  // 5 s
  auto sh = check_sampling(shortrec);
  CHECK_FALSE(sh.ok());
  STRCMP_CONTAINS("too short", sh.message().c_str());
}

// The static check names the axes that move; a static run passes.
TEST(Allan, MovingRecordingIsRefused) {
  sim::SimOptions o;
  o.motion = "cube";
  o.rate_hz = 200.0;
  auto cube = sim::simulate(o);
  CHECK_TEXT(cube.ok(), cube.message().c_str());
  const StaticCheck c = check_static(cube.value().imu);
  CHECK_FALSE(c.is_static);
  CHECK(c.moving.size() >= 4);
  // The cube's first tip starts after its 3 s initial rest: no axis moves before, some at once.
  double first_s = 1e9;
  for (const auto& m : c.moving) {
    CHECK_TEXT(m.begin_s >= 3.0, (m.axis + " " + m.why).c_str());
    first_s = std::min(first_s, m.begin_s);
  }
  DOUBLES_EQUAL(3.0, first_s, 1e-9);
  STRCMP_CONTAINS("not a static recording: accel_x moves in", c.message.c_str());
  auto a = analyse(cube.value().imu);
  CHECK_FALSE(a.ok());
  STRCMP_CONTAINS("not a static recording", a.message().c_str());

  const auto still = sim_static("mpu6050", 200.0, 60.0);
  const StaticCheck s = check_static(still.imu);
  CHECK_TEXT(s.is_static, s.message.c_str());
  LONGS_EQUAL(60, s.windows);
}

TEST(Allan, ConfidenceQuantiles) {
  // chi-square quantiles (scipy 1.x: chi2.ppf(norm.cdf(z), nu)): nu 10, z -1 / +1: 5.6806, 14.3255;
  // nu 100, z +1: 114.095.
  DOUBLES_EQUAL(5.6806, chi2_quantile(10.0, -1.0), 0.02);
  DOUBLES_EQUAL(14.3255, chi2_quantile(10.0, 1.0), 0.02);
  DOUBLES_EQUAL(114.095, chi2_quantile(100.0, 1.0), 0.05);
  // edf of m = 1 for N phase points (white FM): (1.5 (N - 1) - 2 (N - 2) / N) 4 / 9.
  DOUBLES_EQUAL((1.5 * 999.0 - 2.0 * 998.0 / 1000.0) * 4.0 / 9.0, edf_white_fm(1000, 1), 1e-9);
}

TEST_GROUP(AllanSim){};

// Issue 5: on sim static the recovered white noise matches the configured profile within 10 %.
// MPU-6050: noise given per sample (0.045, 0.045, 0.07 m/s^2; 0.055 deg/s), at 200 Hz; the
// default +-2000 deg/s range quantises the gyro (LSB 0.061 deg/s, about sigma), which adds
// LSB^2 / 12 to the variance (+5 % in sigma): checked against both.
TEST(AllanSim, Mpu6050StaticRecoversConfiguredNoise) {
  const double f = 200.0;
  const auto r = sim_static("mpu6050", f, 600.0);
  auto a = analyse(r.imu);
  CHECK_TEXT(a.ok(), a.message().c_str());
  DOUBLES_EQUAL(f, a.value().sampling.rate_hz, 1e-6);
  const auto cfg_a = sim::accel_noise_sigma_mps2(r.profile, f),
             cfg_w = sim::gyro_noise_sigma_radps(r.profile, f);
  for (const auto& ax : a.value().axes) {
    const std::size_t i = static_cast<std::size_t>(ax.axis % 3);
    const double configured = axis_is_gyro(ax.axis) ? cfg_w[i] : cfg_a[i];
    const double lsb = axis_is_gyro(ax.axis) ? r.gyro_lsb_radps : r.accel_lsb_mps2;
    const double with_quantisation = std::sqrt(configured * configured + lsb * lsb / 12.0);
    const double got = sigma_per_sample(ax.fit.white_at_1s, f);
    char line[200];
    std::snprintf(
        line, sizeof line,
        "%s: sigma per sample %.5g, configured %.5g (%+.1f %%), with quantisation %.5g (%+.1f %%)",
        axis_name(ax.axis), got, configured, 100.0 * (got / configured - 1.0), with_quantisation,
        100.0 * (got / with_quantisation - 1.0));
    UT_PRINT(line);
    CHECK_TEXT(ax.fit.white_found, line);
    CHECK_TEXT(std::fabs(got / configured - 1.0) <= 0.10, line);
    CHECK_TEXT(std::fabs(got / with_quantisation - 1.0) <= 3.0 * ax.fit.white_relative_sigma + 0.01,
               line);
    // The one-sided density, the profile's convention: sigma = density sqrt(f / 2).
    DOUBLES_EQUAL(configured / std::sqrt(f / 2.0), one_sided_density(ax.fit.white_at_1s),
                  0.10 * configured / std::sqrt(f / 2.0));
    CHECK(ax.fit.bias_instability_is_upper_bound);  // constant biases: no floor
  }
}

// ICM-42688-P: the profile gives densities (70 ug/rtHz, 0.0028 deg/s/rtHz, one-sided). Small
// ranges (2 g, 250 deg/s) keep the quantisation out, so the density itself is checked.
TEST(AllanSim, Icm42688StaticRecoversConfiguredDensity) {
  const double f = 200.0;
  const auto r = sim_static("icm42688", f, 600.0, 250.0, 2.0);
  auto a = analyse(r.imu);
  CHECK_TEXT(a.ok(), a.message().c_str());
  for (const auto& ax : a.value().axes) {
    const std::size_t i = static_cast<std::size_t>(ax.axis % 3);
    const double configured = axis_is_gyro(ax.axis)
                                  ? r.profile.gyro_noise_density_radps_per_rthz[i]
                                  : r.profile.accel_noise_density_mps2_per_rthz[i];
    const double got = one_sided_density(ax.fit.white_at_1s);
    char line[160];
    std::snprintf(line, sizeof line, "%s: density %.5g, configured %.5g per rtHz (%+.1f %%)",
                  axis_name(ax.axis), got, configured, 100.0 * (got / configured - 1.0));
    UT_PRINT(line);
    CHECK_TEXT(std::fabs(got / configured - 1.0) <= 0.10, line);
  }
  DOUBLES_EQUAL(70e-6 * kStandardGravity_mps2, r.profile.accel_noise_density_mps2_per_rthz[0],
                1e-9);
  DOUBLES_EQUAL(0.0028 * kDegToRad, r.profile.gyro_noise_density_radps_per_rthz[0], 1e-9);
}

// A bias random walk configured in the simulator shows up as the walk term.
TEST(AllanSim, GyroBiasWalkIsRecovered) {
  sim::SimOptions o;
  o.motion = "static";
  o.rate_hz = 100.0;
  o.duration_s = 2000.0;
  o.seed = 4;
  o.imu.gyro_range_dps = 250.0;
  o.imu.gyro_bias_walk_radps_per_sqrts = 2e-4;
  auto r = sim::simulate(o);
  CHECK_TEXT(r.ok(), r.message().c_str());
  AnalysisOptions ao;
  ao.axes = {false, false, false, true, true, true};
  auto a = analyse(r.value().imu, ao);
  CHECK_TEXT(a.ok(), a.message().c_str());
  LONGS_EQUAL(3, static_cast<long>(a.value().axes.size()));
  for (const auto& ax : a.value().axes) {
    char line[160];
    std::snprintf(
        line, sizeof line, "%s: bias walk %.4g rad/s/sqrt(s) (configured 2e-4), upper bound %d",
        axis_name(ax.axis), ax.fit.bias_walk_per_sqrts, ax.fit.bias_walk_is_upper_bound ? 1 : 0);
    UT_PRINT(line);
    CHECK_TEXT(!ax.fit.bias_walk_is_upper_bound, line);
    DOUBLES_EQUAL(2e-4, ax.fit.bias_walk_per_sqrts, 0.35 * 2e-4);
  }
}
