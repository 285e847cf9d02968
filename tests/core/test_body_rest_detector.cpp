// BodyRestDetector: quiet standing (sway) is rest, a movement is not, the same in seconds at
// any rate, and the running standard deviation is the one of the samples.

#include <cmath>
#include <string>
#include <vector>

#include "jumptrack/core/body_rest_detector.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A standing body: gravity on +x tilted 17 deg (the belt recording), sway of the trunk (specific
// force wobbling by `sway_mps2` at 0.3 and 0.8 Hz, rate by `sway_radps`), from t = 0; from
// `move_s` on, a countermovement: a 1.5 Hz oscillation of 4 m/s^2 along the vertical.
struct Standing {
  double sway_mps2 = 0.05, sway_radps = 0.02, move_s = 1e9;
  double hz = 1.0;  ///< scales the sway frequencies (0.3, 0.8, 0.5, 0.4 Hz)
  Vec3<float> accel(double t) const {
    const double up = 9.81 + sway_mps2 * std::sin(2 * kPi * 0.3 * hz * t) +
                      (t >= move_s ? 4.0 * std::sin(2 * kPi * 1.5 * (t - move_s)) : 0.0);
    const double side = sway_mps2 * std::sin(2 * kPi * 0.8 * hz * t + 1.0);
    return Vec3<float>(static_cast<float>(up * std::cos(0.3)), static_cast<float>(side),
                       static_cast<float>(up * std::sin(0.3)));
  }
  Vec3<float> rate(double t) const {
    return Vec3<float>(static_cast<float>(sway_radps * std::sin(2 * kPi * 0.5 * hz * t)),
                       static_cast<float>(sway_radps * std::cos(2 * kPi * 0.4 * hz * t)),
                       0.01f);  // a constant gyroscope bias: the detector must not care
  }
};

// Runs the detector at rate_hz for duration_s; returns the time of each change of decision.
std::vector<double> transitions(const Standing& m, double rate_hz, double duration_s,
                                const BodyRestParams& p = BodyRestParams()) {
  BodyRestDetector d(p);
  std::vector<double> at;
  bool prev = false;
  const double dt = 1.0 / rate_hz;
  for (int k = 0; k * dt < duration_s; ++k) {
    const double t = k * dt;
    const bool r = d.update(m.accel(t), m.rate(t), k == 0 ? 0.0f : static_cast<float>(dt));
    if (r != prev) at.push_back(t);
    prev = r;
  }
  return at;
}

}  // namespace

TEST_GROUP(BodyRestDetector){};

TEST(BodyRestDetector, SwayIsRestAndACountermovementEndsItAtOnce) {
  Standing m;
  m.move_s = 5.0;
  const std::vector<double> at = transitions(m, 128.0, 8.0);
  // rest after the warm-up (one time constant) and min_rest_s: about 0.65 s
  LONGS_EQUAL(2, at.size());
  CHECK(at[0] >= 0.15 + 0.5 - 0.01 && at[0] < 0.8);
  // the movement's first samples (4 m/s^2 within 30 ms) end it
  CHECK_TEXT(at[1] >= 5.0 && at[1] < 5.08, std::to_string(at[1]).c_str());
}

TEST(BodyRestDetector, TheSameInSecondsAt100HzAnd1kHz) {
  Standing m;
  m.move_s = 4.0;
  const std::vector<double> slow = transitions(m, 100.0, 6.0);
  const std::vector<double> fast = transitions(m, 1000.0, 6.0);
  LONGS_EQUAL(slow.size(), fast.size());
  for (size_t i = 0; i < slow.size(); ++i) CHECK(std::abs(slow[i] - fast[i]) < 0.02);
}

TEST(BodyRestDetector, WalkingLikeMotionOrATurningTrunkIsNotRest) {
  // The running variance sees what changes within about a time constant (0.15 s): motion at a
  // step's 2-6 Hz, not the slow drift of a standing body. 1 m/s^2 at 2.4 and 6.4 Hz: a std of
  // ~0.6 m/s^2 after the running mean, above 0.3; 0.5 rad/s at 4 and 3.2 Hz likewise above 0.1.
  Standing walking;
  walking.sway_mps2 = 1.0;
  walking.hz = 8.0;
  CHECK(transitions(walking, 200.0, 5.0).empty());
  Standing turning;
  turning.sway_radps = 0.5;
  turning.hz = 8.0;
  CHECK(transitions(turning, 200.0, 5.0).empty());
  // the same amplitudes at the sway's own frequencies are standing
  Standing slow = walking;
  slow.sway_mps2 = 0.2;
  slow.hz = 1.0;
  CHECK_FALSE(transitions(slow, 200.0, 5.0).empty());
}

TEST(BodyRestDetector, RunningStdIsTheSamplesStd) {
  // White noise of known sigma per axis: the running std over the three axes is sqrt(3) sigma.
  BodyRestParams p;
  p.time_constant_s = 0.5;
  BodyRestDetector d(p);
  unsigned state = 12345;
  auto uniform = [&]() {
    state = state * 1664525u + 1013904223u;
    return (static_cast<double>(state >> 8) / 16777216.0) - 0.5;  // std 1/sqrt(12)
  };
  const double sigma = 0.1;  // per axis: 0.1 sqrt(12) times a uniform of std 1/sqrt(12)
  double sum = 0.0;
  int n = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3<float> a(static_cast<float>(9.81 + 0.1 * std::sqrt(12.0) * uniform()),
                        static_cast<float>(0.1 * std::sqrt(12.0) * uniform()),
                        static_cast<float>(0.1 * std::sqrt(12.0) * uniform()));
    d.update(a, Vec3<float>::Zero(), 0.005f);
    if (k > 2000) {
      sum += static_cast<double>(d.accel_std_mps2());
      ++n;
    }
  }
  const double mean_std = sum / n;
  const double want = std::sqrt(3.0) * sigma;
  CHECK_TEXT(std::abs(mean_std - want) < 0.05 * want,
             (std::to_string(mean_std) + " vs " + std::to_string(want)).c_str());
}

TEST(BodyRestDetector, AWindowForgetsAMovementThatARunningVarianceRemembers) {
  // 1 s of standing, 0.5 s of a squat's descent (4 m/s^2 at 2 Hz), then a 1 s hold, at 100 Hz:
  // the 0.2 s window is below its bound once the descent has left it, so standing starts at
  // 1.5 + 0.2 + min_rest_s = 2.2 s, up to 5 samples earlier (the descent's last samples are
  // small, so the window is below the bound before they have all left it); the running variance
  // (tau 0.15 s) needs 2 tau ln(std / bound) more and misses the hold.
  const double rate_hz = 100.0, dt = 1.0 / rate_hz;
  auto accel = [](double t) {
    const double up =
        9.81 + (t >= 1.0 && t < 1.5 ? 4.0 * std::sin(2 * kPi * 2.0 * (t - 1.0)) : 0.0);
    return Vec3<float>(static_cast<float>(up), 0.0f, 0.0f);
  };
  BodyRestParams windowed;
  windowed.window_s = 0.2;
  BodyRestDetector w(windowed), r{BodyRestParams()};
  double w_start = -1.0, r_start = -1.0;
  for (int k = 0; k * dt < 2.5; ++k) {
    const double t = k * dt;
    const float step = k == 0 ? 0.0f : static_cast<float>(dt);
    const bool wr = w.update(accel(t), Vec3<float>::Zero(), step);
    const bool rr = r.update(accel(t), Vec3<float>::Zero(), step);
    if (t > 1.5 && wr && w_start < 0) w_start = t;
    if (t > 1.5 && rr && r_start < 0) r_start = t;
  }
  UT_PRINT(("windowed standing from " + std::to_string(w_start) + " s, running from " +
            std::to_string(r_start) + " s")
               .c_str());
  CHECK_TEXT(w_start >= 2.2 - 5 * dt && w_start <= 2.2 + dt, std::to_string(w_start).c_str());
  CHECK_TEXT(r_start < 0, std::to_string(r_start).c_str());  // not within the hold
}

TEST(BodyRestDetector, WindowedDeviationsAreThoseOfTheLastSamples) {
  // Against the standard deviation of exactly the last n samples, computed directly in double.
  BodyRestParams p;
  p.window_s = 0.05;  // 50 samples at 1 kHz
  BodyRestDetector d(p);
  std::vector<Vec3<double>> a, w;
  unsigned s = 12345u;
  auto noise = [&s]() {
    s = s * 1103515245u + 12345u;
    return static_cast<double>((s >> 8) & 0xffff) / 65536.0 - 0.5;
  };
  for (int k = 0; k < 3000; ++k) {
    const Vec3<double> ak(9.81 + 0.3 * noise(), 0.2 * noise(), 1.0 + noise());
    const Vec3<double> wk(0.05 * noise(), 0.01 * noise(), 0.02 * noise());
    // float samples, as the detector sees them
    a.push_back(ak.cast<float>().cast<double>());
    w.push_back(wk.cast<float>().cast<double>());
    d.update(ak.cast<float>(), wk.cast<float>(), k == 0 ? 0.0f : 0.001f);
    if (k < 60 || k % 250 != 0) continue;
    auto std_of = [k](const std::vector<Vec3<double>>& v) {
      Vec3<double> m = Vec3<double>::Zero(), q = Vec3<double>::Zero();
      for (int i = k - 49; i <= k; ++i) m += v[static_cast<std::size_t>(i)];
      m /= 50.0;
      for (int i = k - 49; i <= k; ++i) q += (v[static_cast<std::size_t>(i)] - m).cwiseAbs2();
      return std::sqrt((q / 50.0).sum());
    };
    DOUBLES_EQUAL(std_of(a), d.accel_std_mps2(), 1e-5 * std_of(a));
    DOUBLES_EQUAL(std_of(w), d.rate_std_radps(), 1e-5 * std_of(w));
  }
}

TEST(BodyRestDetector, FreeFallIsNotStanding) {
  // A long flight (0.7 s of a 0.6 m jump) is as steady as standing; the window saw it as
  // standing until the detector asked for about g.
  BodyRestParams p;
  p.window_s = 0.2;
  p.min_rest_s = 0.1;
  BodyRestDetector d(p);
  bool any = false;
  for (int k = 0; k < 200; ++k)  // 2 s of free fall at 100 Hz
    any |= d.update(Vec3<float>(0.05f, 0.0f, 0.0f), Vec3<float>::Zero(), k == 0 ? 0.0f : 0.01f);
  CHECK_FALSE(any);
}

TEST(BodyRestDetector, ADuplicateTimeStampDoesNotEndStanding) {
  // A sample with dt = 0 (x-io's recording has 205 exact copies) keeps the window's length:
  // standing goes on through it, with the window and with the running statistics.
  for (const double window_s : {0.0, 0.2}) {
    BodyRestParams p;
    p.window_s = window_s;
    BodyRestDetector d(p);
    const Vec3<float> a(9.81f, 0.0f, 0.0f), w = Vec3<float>::Zero();
    for (int k = 0; k < 200; ++k) d.update(a, w, k == 0 ? 0.0f : 0.01f);  // 2 s of standing
    CHECK_TRUE(d.at_rest());
    CHECK_TRUE(d.update(a, w, 0.0f));
    CHECK_TRUE(d.update(a, w, 0.01f));
  }
}
