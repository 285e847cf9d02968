// The jump detector against the simulator's truth (JumpEvent take-off and touchdown) at 100, 200
// and 1000 Hz and heights 0.1 to 0.6 m, no jump in standing, and the real sacrum-belt CMJ
// (../shared/data/jump_belt_imu_mcginnis): exactly one flight, 0.25 to 0.6 s.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "jumptrack/core/jump_detector.hpp"
#include "jumptrack/host_sim/simulator.hpp"
#include "shared_data.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;

namespace {

std::vector<JumpDetection> detect(const std::vector<ImuSample>& imu,
                                  const JumpDetectorParams& p = {}) {
  JumpDetector d(p);
  std::vector<JumpDetection> out;
  JumpDetection j;
  for (const ImuSample& s : imu)
    if (d.update(s, j)) out.push_back(j);
  if (d.finish(j)) out.push_back(j);
  return out;
}

sim::SimResult simulate_jumps(double rate_hz, const std::vector<double>& heights,
                              std::uint64_t seed, const char* type = "cmj") {
  sim::SimOptions o;
  o.motion = "jump";
  o.jump.type = type;
  o.rate_hz = rate_hz;
  o.seed = seed;
  o.jump.heights_m = heights;
  o.jump.rest_s = 2.0;
  auto r = sim::simulate(o);
  CHECK_TEXT(r.ok(), r.message().c_str());
  return std::move(r.value());
}

}  // namespace

TEST_GROUP(JumpDetector){};

// Every simulated jump found, no other; take-off, touchdown and flight time within one sample
// period + 2 ms of the truth (the brief's target). Prints the measured errors.
TEST(JumpDetector, FindsEverySimulatedJumpWithSubSampleTiming) {
  const std::vector<double> heights = {0.1, 0.2, 0.3, 0.45, 0.6};
  for (const double rate_hz : {100.0, 200.0, 1000.0}) {
    const sim::SimResult r = simulate_jumps(rate_hz, heights, 7);
    const std::vector<JumpDetection> found = detect(r.imu);
    LONGS_EQUAL(r.jumps.size(), found.size());
    double max_to = 0.0, max_td = 0.0, max_ft = 0.0;
    for (std::size_t k = 0; k < found.size(); ++k) {
      const sim::JumpEvent& t = r.jumps[k];
      const double to_err = static_cast<double>(found[k].takeoff_ns) * 1e-9 - t.takeoff_s;
      const double td_err = static_cast<double>(found[k].landing_ns) * 1e-9 - t.touchdown_s;
      const double ft_err =
          static_cast<double>(found[k].flight_time_s) - (t.touchdown_s - t.takeoff_s);
      max_to = std::max(max_to, std::abs(to_err));
      max_td = std::max(max_td, std::abs(td_err));
      max_ft = std::max(max_ft, std::abs(ft_err));
      const double tolerance_s = 1.0 / rate_hz + 0.002;
      CHECK_TEXT(std::abs(ft_err) <= tolerance_s, "flight time");
      CHECK_TEXT(std::abs(to_err) <= tolerance_s, "take-off");
      CHECK_TEXT(std::abs(td_err) <= tolerance_s, "touchdown");
      CHECK_FALSE(found[k].after_contact);  // standing between the jumps
      CHECK_FALSE(found[k].landing_saturated);
      // the peak is the impact's: |f| = |a + g| at its peak, sampled
      CHECK(found[k].peak_landing_mps2 > 0.5 * (t.landing_peak_accel_mps2 + 9.8));
      CHECK(found[k].peak_landing_mps2 < 1.2 * (t.landing_peak_accel_mps2 + 9.8));
    }
    std::printf(
        "\n  %6.0f Hz: %zu jumps, max |error| take-off %.2f ms, touchdown %.2f ms, "
        "flight %.2f ms",
        rate_hz, found.size(), max_to * 1e3, max_td * 1e3, max_ft * 1e3);
  }
}

// Contacts: a bout of hops of changing height and drop jumps (the fall off the box, its
// contact, the rebound), where a landing runs straight into the next take-off and the force
// rises from zero like a spring's: every edge within one sample period + 2 ms, every contact
// within 10 ms (the brief's targets; before the edges were fitted, 14 ms at 1 kHz).
TEST(JumpDetector, HopAndDropContactsAtEveryRate) {
  for (const char* type : {"hops", "drop"}) {
    for (const double rate_hz : {100.0, 200.0, 1000.0}) {
      // heights up and down: a landing faster or slower than the next take-off
      const sim::SimResult r = simulate_jumps(rate_hz, {0.2, 0.5, 0.3}, 21, type);
      const std::vector<JumpDetection> found = detect(r.imu);
      LONGS_EQUAL(r.jumps.size(), found.size());
      double max_edge = 0.0, max_contact = 0.0;
      for (std::size_t k = 0; k < found.size(); ++k) {
        const sim::JumpEvent& t = r.jumps[k];
        const double to_err = static_cast<double>(found[k].takeoff_ns) * 1e-9 - t.takeoff_s;
        const double td_err = static_cast<double>(found[k].landing_ns) * 1e-9 - t.touchdown_s;
        max_edge = std::max({max_edge, std::abs(to_err), std::abs(td_err)});
        const double tolerance_s = 1.0 / rate_hz + 0.002;
        CHECK_TEXT(std::abs(to_err) <= tolerance_s, "take-off");
        CHECK_TEXT(std::abs(td_err) <= tolerance_s, "touchdown");
        CHECK_EQUAL(std::isfinite(t.contact_time_s), found[k].after_contact);
        if (found[k].after_contact) {
          const double c_err = static_cast<double>(found[k].contact_time_s) - t.contact_time_s;
          max_contact = std::max(max_contact, std::abs(c_err));
          CHECK_TEXT(std::abs(c_err) <= 0.010, "contact time");
        }
      }
      std::printf("\n  %-4s %6.0f Hz: %zu flights, max |error| edge %.2f ms, contact %.2f ms", type,
                  rate_hz, found.size(), max_edge * 1e3, max_contact * 1e3);
    }
  }
}

TEST(JumpDetector, NoJumpWhileStanding) {
  sim::SimOptions o;
  o.motion = "static";
  o.rate_hz = 200.0;
  o.still.duration_s = 60.0;
  auto r = sim::simulate(o);
  CHECK(r.ok());
  LONGS_EQUAL(0, detect(r.value().imu).size());
}

// Hand-made |f| series: a dip shorter than min_flight_s is no flight; a jolt above the threshold
// shorter than max_excursion_s does not end one; a take-off soon after a landing is a contact.
TEST(JumpDetector, ShortDipsExcursionsAndContacts) {
  const double rate_hz = 100.0;
  std::vector<ImuSample> imu;
  auto add = [&](double duration_s, float f) {
    const int n = static_cast<int>(std::lround(duration_s * rate_hz));
    for (int k = 0; k < n; ++k) {
      ImuSample s;
      s.time_ns = static_cast<std::int64_t>(imu.size()) * 10'000'000;
      s.accel_sensor_mps2[2] = f;
      imu.push_back(s);
    }
  };
  add(1.0, 9.81f);
  add(0.10, 1.0f);  // dip: 0.1 s < 0.15 s
  add(1.0, 9.81f);
  add(0.20, 0.0f);  // flight 1 with a 10 ms jolt inside
  add(0.01, 7.0f);
  add(0.20, 0.0f);
  add(0.20, 30.0f);  // landing, 0.2 s contact
  add(0.35, 0.0f);   // flight 2: a hop
  add(1.0, 9.81f);
  const std::vector<JumpDetection> found = detect(imu);
  LONGS_EQUAL(2, found.size());
  DOUBLES_EQUAL(0.41, found[0].flight_time_s, 0.011);
  CHECK_FALSE(found[0].after_contact);
  DOUBLES_EQUAL(30.0, found[0].peak_landing_mps2, 1e-4);
  DOUBLES_EQUAL(0.35, found[1].flight_time_s, 0.011);
  CHECK_TRUE(found[1].after_contact);
  DOUBLES_EQUAL(0.20, found[1].contact_time_s, 0.011);
  // a saturated axis in the landing window is reported
  imu[static_cast<std::size_t>(std::lround(2.62 * rate_hz))].flags |= kFlagSaturatedAccelZ;
  const std::vector<JumpDetection> sat = detect(imu);
  LONGS_EQUAL(2, sat.size());
  CHECK_TRUE(sat[0].landing_saturated);
  CHECK_FALSE(sat[1].landing_saturated);
}

// Interval means (JumpDetectorParams::interval_mean_samples): each 100 Hz sample is the mean of a
// piecewise-linear |f| over its interval (integrated here on 2000 sub-steps): standing, a push
// that ramps down to zero at the take-off, free fall, an impact that ramps up from zero at the
// touchdown. Take-off and touchdown at five phases inside their intervals: the partial-mean rule
// recovers them within 0.3 ms; the instants' rule, given the same means, is milliseconds off.
TEST(JumpDetector, IntervalMeansEdgesFromThePartialMean) {
  const double dt = 0.01;
  double worst_means = 0.0, worst_instants = 0.0;
  for (const double phase : {0.1, 0.3, 0.5, 0.7, 0.9}) {
    const double t_to = 1.40 + phase * dt, t_td = t_to + 0.4037;
    auto force = [&](double t) {
      if (t < 1.0) return 9.81;
      if (t < t_to - 0.15) return 9.81 + 15.0 * (t - 1.0) / (t_to - 1.15);  // the push builds up
      if (t < t_to) return 24.81 * (t_to - t) / 0.15;                       // ... and eases off
      if (t < t_td) return 0.0;                                             // free fall
      if (t < t_td + 0.03) return 1500.0 * (t - t_td);                      // the impact
      return 9.81;
    };
    std::vector<ImuSample> imu;
    for (int k = 0; k * dt < 3.0; ++k) {
      const double t1 = k * dt, t0 = t1 - dt;
      double sum = 0.0;
      for (int j = 0; j < 2000; ++j) sum += force(t0 + (j + 0.5) * dt / 2000.0);
      ImuSample smp;
      smp.time_ns = static_cast<std::int64_t>(std::llround(t1 * 1e9));
      smp.accel_sensor_mps2[2] = static_cast<float>(sum / 2000.0);
      imu.push_back(smp);
    }
    for (const bool means : {true, false}) {
      JumpDetectorParams p;
      p.interval_mean_samples = means;
      const std::vector<JumpDetection> found = detect(imu, p);
      LONGS_EQUAL(1, found.size());
      const double e = std::max(std::abs(static_cast<double>(found[0].takeoff_ns) * 1e-9 - t_to),
                                std::abs(static_cast<double>(found[0].landing_ns) * 1e-9 - t_td));
      (means ? worst_means : worst_instants) = std::max(means ? worst_means : worst_instants, e);
    }
  }
  std::printf(
      "\n  interval means at 100 Hz: worst edge error %.2f ms with the partial-mean rule, "
      "%.2f ms with the instants' rule\n",
      worst_means * 1e3, worst_instants * 1e3);
  CHECK(worst_means < 0.3e-3);
  CHECK(worst_instants > 1e-3);
}

// The real 128 Hz sacrum-belt recording: one CMJ (flight about 82.3-82.7 s); the dips of the
// countermovement (81.37 s) and after the landing (83.2 s) are no flight.
TEST(JumpDetector, RealSacrumBeltCmjIsOneFlight) {
  const std::string path = test::shared_data_dir() + "/jump_belt_imu_mcginnis/example_cmj.csv";
  if (!test::need_shared_data(path)) return;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<ImuSample> imu;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    double v[7] = {};
    for (double& x : v) {
      std::getline(ss, cell, ',');
      x = std::stod(cell);
    }
    ImuSample s;
    s.time_ns = std::llround(v[0] * 1e9);
    for (int i = 0; i < 3; ++i) s.accel_sensor_mps2[i] = static_cast<float>(v[1 + i]);
    imu.push_back(s);
  }
  CHECK(imu.size() > 12000);
  const std::vector<JumpDetection> found = detect(imu);
  LONGS_EQUAL(1, found.size());
  const double to_s = static_cast<double>(found[0].takeoff_ns) * 1e-9;
  std::printf("\n  belt CMJ: take-off %.3f s, landing %.3f s, flight %.3f s, peak %.1f m/s^2", to_s,
              static_cast<double>(found[0].landing_ns) * 1e-9,
              static_cast<double>(found[0].flight_time_s),
              static_cast<double>(found[0].peak_landing_mps2));
  CHECK(to_s > 82.2 && to_s < 82.4);
  CHECK(found[0].flight_time_s > 0.25f && found[0].flight_time_s < 0.6f);
}
