// The SHOE rest detector: its statistic against the formula, hysteresis, and the adaptive
// threshold against a brute-force rolling minimum.
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "jumptrack/core/rest_detector.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;

namespace {

constexpr float kDt = 0.005f;

RestDetectorParams params() {
  RestDetectorParams p;
  p.window_samples = 5;
  p.sigma_accel_mps2 = 0.01;
  p.sigma_rate_radps = 0.001;
  p.threshold = 100.0;
  p.exit_factor = 1.0;
  p.min_rest_s = 0.0;
  return p;
}

// A sample whose statistic is exactly t: accelerometer reads g along z, rate only about x.
bool feed(RestDetector& d, double t, const RestDetectorParams& p) {
  const float rate = static_cast<float>(std::sqrt(t) * p.sigma_rate_radps);
  return d.update(Vec3<float>(0.0f, 0.0f, static_cast<float>(p.gravity_mps2)),
                  Vec3<float>(rate, 0.0f, 0.0f), kDt);
}

// A sample with rate w about x and statistic t >= w^2 / sigma_w^2: the accelerometer's excess over
// g along z makes up the rest.
bool feed_rate(RestDetector& d, double w_radps, double t, const RestDetectorParams& p) {
  const double rate_part = w_radps * w_radps / (p.sigma_rate_radps * p.sigma_rate_radps);
  const double accel = std::sqrt(std::max(t - rate_part, 0.0)) * p.sigma_accel_mps2;
  return d.update(Vec3<float>(0.0f, 0.0f, static_cast<float>(p.gravity_mps2 + accel)),
                  Vec3<float>(static_cast<float>(w_radps), 0.0f, 0.0f), kDt);
}

}  // namespace

TEST_GROUP(RestDetector){};

TEST(RestDetector, StatisticIsTheShoeFormula) {
  // constant samples a = (g + 0.02) z, w = (0.003, 0, 0): T = 0.02^2 / sa^2 + 0.003^2 / sw^2
  RestDetectorParams p = params();
  RestDetector d(p);
  for (int k = 0; k < 5; ++k)
    d.update(Vec3<float>(0.0f, 0.0f, static_cast<float>(p.gravity_mps2 + 0.02)),
             Vec3<float>(0.003f, 0.0f, 0.0f), kDt);
  DOUBLES_EQUAL(4.0 + 9.0, d.statistic(), 1e-3);
}

TEST(RestDetector, EntersAfterTheWindowAndLeavesOnMotion) {
  RestDetectorParams p = params();
  RestDetector d(p);
  for (int k = 0; k < 4; ++k) CHECK_FALSE(feed(d, 1.0, p));  // window not full yet
  CHECK_TRUE(feed(d, 1.0, p));
  for (int k = 0; k < 5; ++k) feed(d, 1e4, p);
  CHECK_FALSE(d.at_rest());
}

TEST(RestDetector, AdaptiveThresholdIsFactorTimesTheRollingMinimum) {
  RestDetectorParams p = params();
  p.window_samples = 1;  // the statistic is then the sample's own
  p.adaptive_factor = 3.0;
  p.adaptive_window_samples = 37;
  RestDetector d(p);
  std::mt19937 rng(7);
  std::lognormal_distribution<double> stat(std::log(1e3), 2.0);
  std::vector<double> t;
  for (int k = 0; k < 2000; ++k) {
    t.push_back(stat(rng));
    feed(d, t.back(), p);
    double m = t.back();
    for (int j = std::max(0, k - 36); j <= k; ++j)
      m = std::min(m, static_cast<double>(static_cast<float>(t[j])));
    const double want = std::max(p.threshold, p.adaptive_factor * m);
    DOUBLES_EQUAL(want, d.threshold(), 1e-4 * want);
  }
}

TEST(RestDetector, IntensityFloorIsTheGainTimesTheRunningMeanOfTheRate) {
  // gamma_k = max(threshold, threshold_per_radps x m_k), m the first-order running mean of |w|
  // with time constant tau: against the same recurrence in double, and against the continuous
  // step response (a constant |w| = W for tau seconds gives m = W (1 - 1/e)).
  RestDetectorParams p = params();
  p.window_samples = 1;
  p.threshold_per_radps = 1e4;
  p.intensity_time_constant_s = 0.5;
  RestDetector d(p);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> rate(0.0, 8.0);
  double m = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double w[3] = {rate(rng) - 4.0, rate(rng) - 4.0, rate(rng) - 4.0};
    d.update(
        Vec3<float>(0.0f, 0.0f, static_cast<float>(p.gravity_mps2)),
        Vec3<float>(static_cast<float>(w[0]), static_cast<float>(w[1]), static_cast<float>(w[2])),
        kDt);
    const double norm = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
    m += kDt / (p.intensity_time_constant_s + kDt) * (norm - m);
    DOUBLES_EQUAL(m, d.intensity_radps(), 1e-4 * m);
    const double want = std::max(p.threshold, p.threshold_per_radps * m);
    DOUBLES_EQUAL(want, d.threshold(), 1e-4 * want);
  }
  RestDetector step(p);
  const int n = static_cast<int>(std::lround(p.intensity_time_constant_s / kDt));
  for (int k = 0; k < n; ++k) feed_rate(step, 3.0, 0.0, p);
  DOUBLES_EQUAL(3.0 * (1.0 - std::exp(-1.0)), step.intensity_radps(), 0.01 * 3.0);
}

TEST(RestDetector, IntensityFloorFindsARunnersStanceAndForgetsTheRun) {
  // A runner's stance: the statistic 30x the fixed threshold (the foot still turns at 0.03
  // rad/s), between swings at 8 rad/s (1e4x). The fixed threshold misses every stance; the floor
  // (1e3 per rad/s, over 0.5 s: about 5e3 at a stance, 50x the fixed threshold) finds them and
  // calls no swing rest. What it costs: a slow movement right after the run (0.04 rad/s,
  // statistic 20x) is rest until the running mean has decayed below 2 rad/s, tau ln(6 / 2) =
  // 0.55 s, and never after a second.
  RestDetectorParams p = params();
  for (double gain : {0.0, 1e3}) {
    p.threshold_per_radps = gain;
    p.intensity_time_constant_s = 0.5;
    RestDetector d(p);
    const auto sample = [&](double w_radps, double t) { return feed_rate(d, w_radps, t, p); };
    int rest_in_stance = 0, rest_in_swing = 0, stances = 0;
    for (int stride = 0; stride < 8; ++stride)
      for (int k = 0; k < 140; ++k) {
        const bool stance = k < 30;
        const bool rest =
            stance ? sample(0.03, 30.0 * p.threshold) : sample(8.0, 1e4 * p.threshold);
        if (stride > 1) {
          (stance ? rest_in_stance : rest_in_swing) += rest ? 1 : 0;
          stances += stance ? 1 : 0;
        }
      }
    int last_rest = -1;
    for (int k = 0; k < 400; ++k)
      if (sample(0.04, 20.0 * p.threshold)) last_rest = k;
    LONGS_EQUAL(0, rest_in_swing);
    if (gain == 0.0) {
      LONGS_EQUAL(0, rest_in_stance);
      LONGS_EQUAL(-1, last_rest);
    } else {
      CHECK(rest_in_stance >= stances * 3 / 4);
      const double rest_s = last_rest * static_cast<double>(kDt);
      CHECK(rest_s > 0.3 && rest_s < 1.0);
    }
  }
}

TEST(RestDetector, AdaptiveThresholdFindsARunnersStance) {
  // Strides of 200 samples: a 20-sample stance whose statistic is 10x the fixed threshold (a
  // runner's foot never gets as quiet as a walker's), then a swing at 1e4x.
  RestDetectorParams p = params();
  for (double factor : {0.0, 3.0}) {
    p.adaptive_factor = factor;
    p.adaptive_window_samples = 200;
    RestDetector d(p);
    int rest_in_stance = 0, rest_in_swing = 0;
    for (int stride = 0; stride < 5; ++stride)
      for (int k = 0; k < 200; ++k) {
        const bool stance = k < 20;
        const bool rest = feed(d, stance ? 10.0 * p.threshold : 1e4 * p.threshold, p);
        if (stride > 0) (stance ? rest_in_stance : rest_in_swing) += rest ? 1 : 0;
      }
    if (factor == 0.0) {
      LONGS_EQUAL(0, rest_in_stance);  // the fixed threshold misses every stance
    } else {
      CHECK(rest_in_stance >= 4 * 14);  // most of each stance (the window straddles its edges)
    }
    LONGS_EQUAL(0, rest_in_swing);
  }
}

TEST(RestDetector, AdaptiveThresholdNeverDropsBelowTheFixedOne) {
  // After a long, very quiet rest the rolling minimum is tiny: the floor keeps a slow movement
  // (statistic 2x the fixed threshold) from counting as rest.
  RestDetectorParams p = params();
  p.adaptive_factor = 3.0;
  RestDetector d(p);
  for (int k = 0; k < 400; ++k) feed(d, 1e-3, p);
  CHECK_TRUE(d.at_rest());
  for (int k = 0; k < 10; ++k) feed(d, 2.0 * p.threshold, p);
  CHECK_FALSE(d.at_rest());
  DOUBLES_EQUAL(p.threshold, d.threshold(), 1e-3);
}

TEST(RestDetector, AdaptiveCapIsTheRollingMaximumOverTheRatio) {
  // gamma_k = max(threshold, min(factor * min T, max T / ratio)) over the last 37 samples,
  // against a brute-force minimum and maximum.
  RestDetectorParams p = params();
  p.window_samples = 1;
  p.adaptive_factor = 3.0;
  p.adaptive_window_samples = 37;
  p.adaptive_cap_ratio = 50.0;
  RestDetector d(p);
  std::mt19937 rng(3);
  std::lognormal_distribution<double> stat(std::log(1e4), 1.2);
  std::vector<double> t;
  int capped = 0;
  for (int k = 0; k < 3000; ++k) {
    t.push_back(stat(rng));
    feed(d, t.back(), p);
    double lo = t.back(), hi = t.back();
    for (int j = std::max(0, k - 36); j <= k; ++j) {
      lo = std::min(lo, static_cast<double>(static_cast<float>(t[j])));
      hi = std::max(hi, static_cast<double>(static_cast<float>(t[j])));
    }
    const double adaptive = std::min(p.adaptive_factor * lo, hi / p.adaptive_cap_ratio);
    capped += hi / p.adaptive_cap_ratio < p.adaptive_factor * lo ? 1 : 0;
    const double want = std::max(p.threshold, adaptive);
    DOUBLES_EQUAL(want, d.threshold(), 1e-4 * want);
  }
  CHECK(capped > 100 && capped < 2900);  // both the cap and the minimum decided
}

TEST(RestDetector, AdaptiveCapKeepsASlowMovementFromRestButFindsARunnersStance) {
  // A slow, continuous movement: the statistic wanders between 30x and 100x the fixed threshold
  // and never gets quiet. Its own rolling minimum (x3) calls it rest; the cap (the loudest moment
  // / 100) does not. The runner's strides of AdaptiveThresholdFindsARunnersStance (stance 10x,
  // swing 1e4x) keep their stance with the same cap.
  RestDetectorParams p = params();
  p.adaptive_factor = 3.0;
  p.adaptive_window_samples = 200;
  for (double ratio : {0.0, 100.0}) {
    p.adaptive_cap_ratio = ratio;
    RestDetector slow(p), run(p);
    int rest_slow = 0, rest_in_stance = 0, rest_in_swing = 0;
    for (int k = 0; k < 1000; ++k) {
      const double t = p.threshold * (65.0 + 35.0 * std::sin(2.0 * M_PI * k / 150.0));
      rest_slow += feed(slow, t, p) && k >= 200 ? 1 : 0;
      const bool stance = k % 200 < 20;
      const bool rest = feed(run, stance ? 10.0 * p.threshold : 1e4 * p.threshold, p);
      if (k >= 200) (stance ? rest_in_stance : rest_in_swing) += rest ? 1 : 0;
    }
    if (ratio == 0.0)
      CHECK(rest_slow > 400);  // without the cap: most of the slow movement is "rest"
    else
      LONGS_EQUAL(0, rest_slow);
    CHECK(rest_in_stance >= 4 * 14);
    LONGS_EQUAL(0, rest_in_swing);
  }
}

TEST(RestDetector, CentredContextDecidesTheStatisticCentreSamplesBack) {
  // adaptive_center_samples = 10, window 21: after update n the decision is for T[n - 10] against
  // max(threshold, factor x min T[n - 20 .. n]) -- a window centred on the decided sample.
  RestDetectorParams p = params();
  p.window_samples = 1;
  p.adaptive_factor = 3.0;
  p.adaptive_window_samples = 21;
  p.adaptive_center_samples = 10;
  RestDetector d(p);
  std::mt19937 rng(5);
  std::lognormal_distribution<double> stat(std::log(300.0), 1.5);
  std::vector<double> t;
  int rests = 0;
  for (int n = 0; n < 3000; ++n) {
    t.push_back(static_cast<double>(static_cast<float>(stat(rng))));
    const bool rest = feed(d, t.back(), p);
    if (n < 10) {
      CHECK_FALSE(rest);  // nothing to decide yet
      continue;
    }
    double lo = t.back();
    for (int j = std::max(0, n - 20); j <= n; ++j) lo = std::min(lo, t[static_cast<size_t>(j)]);
    const double bar = std::max(p.threshold, p.adaptive_factor * lo);
    const double tested = t[static_cast<size_t>(n - 10)];
    if (std::abs(tested - bar) < 1e-3 * bar) continue;  // float rounding at the bar
    CHECK_EQUAL(tested < bar, rest);
    rests += rest ? 1 : 0;
  }
  CHECK(rests > 300 && rests < 2700);  // both decisions occur
}
