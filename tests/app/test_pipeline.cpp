// The pipeline on simulated recordings: ground truth from the simulator is the expectation.
#include <cmath>
#include <vector>

#include "jumptrack/analysis/eval.hpp"
#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/host_sim/simulator.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

struct Run {
  sim::SimResult sim;
  std::vector<rec::EstimateRow> estimates;
  std::vector<SmoothedSegment> segments;
  PipelineSummary summary;
};

Run simulate_and_filter(const std::string& motion, bool calibrated) {
  sim::SimOptions o;
  o.motion = motion;
  o.seed = 3;
  o.jump.sway = false;  // perfectly still rests: the jump as before issue 15's realism
  o.jump.wobble = false;
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok(), s.message().c_str());
  Run run{s.value(), {}, {}, {}};
  AppConfig config;
  if (calibrated) apply_known_sensor_errors(run.sim.errors, config.filter);
  Pipeline p(config);
  run.summary = p.run(
      run.sim.imu, [&](const rec::EstimateRow& r) { run.estimates.push_back(r); },
      [](const PipelineEvent&) {},
      [&](const SmoothedSegment& seg) { run.segments.push_back(seg); });
  return run;
}

}  // namespace

TEST_GROUP(Pipeline){};

TEST(Pipeline, RestDetectorAgreesWithTruthOnCubeAndJump) {
  // issue 4: per-sample precision and recall >= 0.98 against the simulator's rest flags
  for (const char* motion : {"cube", "jump"}) {
    Run run = simulate_and_filter(motion, true);
    size_t tp = 0, fp = 0, fn = 0;
    for (size_t k = 0; k < run.estimates.size(); ++k) {
      const bool truth_rest = run.sim.truth[k].at_rest;
      const bool detected = run.estimates[k].zero_velocity;
      tp += truth_rest && detected;
      fp += !truth_rest && detected;
      fn += truth_rest && !detected;
    }
    const double precision = static_cast<double>(tp) / static_cast<double>(tp + fp);
    const double recall = static_cast<double>(tp) / static_cast<double>(tp + fn);
    const std::string msg = std::string(motion) + ": precision " + std::to_string(precision) +
                            ", recall " + std::to_string(recall);
    UT_PRINT(msg.c_str());
    CHECK_TEXT(precision >= 0.98, msg.c_str());
    CHECK_TEXT(recall >= 0.98, msg.c_str());
  }
}

TEST(Pipeline, CalibratedCubeTracksTruth) {
  Run run = simulate_and_filter("cube", true);
  LONGS_EQUAL(run.sim.imu.size(), run.estimates.size());
  auto r = evaluate(run.sim.truth, run.estimates, run.sim.errors, Alignment::kFirst);
  CHECK(r.ok());
  const std::string msg = "orientation RMS " + std::to_string(r.value().orientation_rms_deg) +
                          " deg, position RMS " + std::to_string(r.value().position_rms_m) + " m";
  UT_PRINT(msg.c_str());
  CHECK_TEXT(r.value().orientation_rms_deg < 0.2, msg.c_str());
  CHECK_TEXT(r.value().position_rms_m < 0.03, msg.c_str());
  LONGS_EQUAL(0, run.summary.rejected_samples);
}

TEST(Pipeline, UncalibratedSeedSetupDoesNotConverge) {
  // The seed's negative result: from x0/P0 without calibration the sensor errors are not
  // recovered and position drifts (docs/filter.md#numerics-of-the-float-filter).
  Run run = simulate_and_filter("cube", false);
  auto r = evaluate(run.sim.truth, run.estimates, run.sim.errors, Alignment::kFirst);
  CHECK(r.ok());
  double worst_scale_error = 0;
  for (const auto& s : r.value().sensor_errors)
    if (s.name.rfind("scale_accel", 0) == 0)
      worst_scale_error = std::max(worst_scale_error, std::abs(s.error));
  CHECK(worst_scale_error > 0.02 || r.value().position_rms_m > 1.0);
  // the smoother must not turn that into NaN or astronomical numbers: diverged segments are
  // rejected (and counted), the others stay finite
  for (const auto& seg : run.segments)
    for (const auto& row : seg.rows)
      for (double v : row.state) CHECK(std::isfinite(v) && std::abs(v) < 1e4);
  LONGS_EQUAL(run.summary.segments, run.segments.size());
  size_t rejected = 0;
  for (const auto& seg : run.segments) rejected += seg.smoothed ? 0 : 1;
  LONGS_EQUAL(run.summary.rejected_segments, rejected);
}

TEST(Pipeline, SmootherClosesOneSegmentPerMovement) {
  // Every true movement of the cube (six turns and the return) lies inside one segment;
  // segments come in order and do not overlap.
  Run run = simulate_and_filter("cube", true);
  LONGS_EQUAL(run.segments.size(), run.summary.segments);
  std::uint64_t previous_last = 0;
  for (size_t i = 0; i < run.segments.size(); ++i) {
    const auto& seg = run.segments[i];
    CHECK_FALSE(seg.truncated);
    LONGS_EQUAL(seg.last - seg.first + 1, seg.rows.size());
    if (i > 0) CHECK(seg.first > previous_last);
    previous_last = seg.last;
  }
  size_t movements = 0;
  for (size_t k = 1; k < run.sim.truth.size(); ++k) {
    if (run.sim.truth[k - 1].at_rest && !run.sim.truth[k].at_rest) {
      size_t end = k;
      while (end < run.sim.truth.size() && !run.sim.truth[end].at_rest) ++end;
      ++movements;
      bool covered = false;
      for (const auto& seg : run.segments) covered |= seg.first <= k && seg.last >= end - 1;
      CHECK_TEXT(covered,
                 ("movement at sample " + std::to_string(k) + " not inside one segment").c_str());
    }
  }
  CHECK(movements >= 6);
  CHECK(run.segments.size() <= movements + 3);  // a few spurious short segments at most
  // smoothed rows replace the filtered ones: velocity error is lower than the forward filter's
  std::vector<rec::SmoothedRow> smoothed;
  for (const auto& seg : run.segments)
    for (const auto& row : seg.rows) smoothed.push_back({row, seg.id});
  auto f = evaluate(run.sim.truth, run.estimates, std::nullopt, Alignment::kFirst);
  auto s = evaluate(run.sim.truth, merge_smoothed(run.estimates, smoothed), std::nullopt,
                    Alignment::kFirst);
  const std::string msg = "velocity RMS filtered " + std::to_string(f.value().velocity_rms_mps) +
                          ", smoothed " + std::to_string(s.value().velocity_rms_mps);
  UT_PRINT(msg.c_str());
  CHECK_TEXT(s.value().velocity_rms_mps < f.value().velocity_rms_mps, msg.c_str());
  // issue 4's accuracy targets on the cube (known sensor errors): smoothed orientation
  // <= 0.3 deg RMS and position <= 1 cm RMS over the run
  const std::string acc = "smoothed orientation RMS " +
                          std::to_string(s.value().orientation_rms_deg) + " deg, position RMS " +
                          std::to_string(s.value().position_rms_m) + " m";
  UT_PRINT(acc.c_str());
  CHECK_TEXT(s.value().orientation_rms_deg <= 0.3, acc.c_str());
  CHECK_TEXT(s.value().position_rms_m <= 0.01, acc.c_str());
}

TEST(Pipeline, MovementLongerThanTheHistoryIsSmoothedInParts) {
  sim::SimOptions o;
  o.motion = "cube";
  o.seed = 3;
  auto sim = sim::simulate(o);
  CHECK(sim.ok());
  AppConfig config;
  apply_known_sensor_errors(sim.value().errors, config.filter);
  config.smoother.capacity_samples = 500;  // shorter than one turn
  Pipeline p(config);
  size_t overflow_events = 0, truncated = 0;
  p.run(
      sim.value().imu, [](const rec::EstimateRow&) {},
      [&](const PipelineEvent& e) { overflow_events += e.kind == "smoother_overflow"; },
      [&](const SmoothedSegment& seg) {
        truncated += seg.truncated;
        CHECK(seg.rows.size() <= 500);
      });
  CHECK(overflow_events > 0);
  LONGS_EQUAL(overflow_events, truncated);
}

TEST(Pipeline, SmoothedJumpHeightsWithinOneCentimetre) {
  // issue 4's jump target: the sensor's highest point in flight above its standing height,
  // from the smoothed trajectory, within 1 cm of the simulator's truth for every jump.
  Run run = simulate_and_filter("jump", true);
  std::vector<rec::SmoothedRow> smoothed;
  for (const auto& seg : run.segments)
    for (const auto& row : seg.rows) smoothed.push_back({row, seg.id});
  auto s = evaluate(run.sim.truth, merge_smoothed(run.estimates, smoothed), std::nullopt,
                    Alignment::kFirst);
  CHECK(s.ok());
  LONGS_EQUAL(run.sim.jump_heights_m.size(), s.value().movements.size());
  for (size_t i = 0; i < s.value().movements.size(); ++i) {
    const auto& m = s.value().movements[i];
    DOUBLES_EQUAL(run.sim.jump_heights_m[i], m.true_height_m, 1e-5);  // apex between samples
    const std::string msg = "jump " + std::to_string(i) + ": true " +
                            std::to_string(m.true_height_m) + " m, smoothed " +
                            std::to_string(m.estimated_height_m) + " m";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(std::abs(m.error_m) <= 0.01, msg.c_str());
  }
}

TEST(Pipeline, SmoothedPositionWithinOneCentimetreAtEveryRestOfTheCube) {
  // issue 4: smoothed position error <= 1 cm at every rest of `sim cube` (known sensor errors),
  // on three fixed seeds; smoothing must also cut the worst position error and the velocity error.
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    sim::SimOptions o;
    o.motion = "cube";
    o.seed = seed;
    auto sim = sim::simulate(o);
    CHECK(sim.ok());
    AppConfig config;
    apply_known_sensor_errors(sim.value().errors, config.filter);
    Pipeline p(config);
    std::vector<rec::EstimateRow> est;
    std::vector<rec::SmoothedRow> smoothed;
    p.run(
        sim.value().imu, [&](const rec::EstimateRow& r) { est.push_back(r); },
        [](const PipelineEvent&) {},
        [&](const SmoothedSegment& seg) {
          if (seg.smoothed)
            for (const auto& row : seg.rows) smoothed.push_back({row, seg.id});
        });
    auto f = evaluate(sim.value().truth, est, std::nullopt, Alignment::kFirst);
    auto s =
        evaluate(sim.value().truth, merge_smoothed(est, smoothed), std::nullopt, Alignment::kFirst);
    CHECK(f.ok() && s.ok());
    CHECK(s.value().rests.size() >= 6);
    for (const auto& rest : s.value().rests) {
      const std::string msg = "seed " + std::to_string(seed) + ", rest at " +
                              std::to_string(rest.start_s) + " s: smoothed position error " +
                              std::to_string(rest.position_error_m) + " m";
      CHECK_TEXT(rest.position_error_m <= 0.01, msg.c_str());
    }
    const std::string msg = "seed " + std::to_string(seed) + ": position max filtered " +
                            std::to_string(f.value().position_max_m) + ", smoothed " +
                            std::to_string(s.value().position_max_m) +
                            " m; velocity RMS filtered " +
                            std::to_string(f.value().velocity_rms_mps) + ", smoothed " +
                            std::to_string(s.value().velocity_rms_mps) + " m/s";
    UT_PRINT(msg.c_str());
    CHECK_TEXT(s.value().position_max_m <= 0.8 * f.value().position_max_m, msg.c_str());
    CHECK_TEXT(s.value().velocity_rms_mps * 1.5 <= f.value().velocity_rms_mps, msg.c_str());
    CHECK_TEXT(s.value().position_rms_m <= f.value().position_rms_m, msg.c_str());
  }
}

TEST(Pipeline, ExactDuplicateSamplesAreNotFusedAgain) {
  // x-io's short_walk repeats 205 rows exactly (same time and values). Fusing such a copy
  // counts the measurement twice; the pipeline must give what the recording without the
  // copies gives.
  sim::SimOptions o;
  o.motion = "cube";
  o.seed = 2;
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok(), s.message().c_str());
  std::vector<jt::ImuSample> with_copies;
  std::vector<size_t> original_index;  // for each row of with_copies, its sample in s.value.imu
  for (size_t k = 0; k < s.value().imu.size(); ++k) {
    with_copies.push_back(s.value().imu[k]);
    original_index.push_back(k);
    if (k % 97 == 50) {
      with_copies.push_back(s.value().imu[k]);
      original_index.push_back(k);
    }
  }
  const size_t copies = with_copies.size() - s.value().imu.size();
  AppConfig config;
  apply_known_sensor_errors(s.value().errors, config.filter);
  auto run = [&](const std::vector<jt::ImuSample>& imu, PipelineSummary& summary) {
    std::vector<rec::EstimateRow> rows;
    Pipeline p(config);
    summary = p.run(
        imu, [&](const rec::EstimateRow& r) { rows.push_back(r); }, [](const PipelineEvent&) {});
    return rows;
  };
  PipelineSummary plain_summary, copies_summary;
  const auto plain = run(s.value().imu, plain_summary);
  const auto with = run(with_copies, copies_summary);
  LONGS_EQUAL(with_copies.size(), with.size());  // still one estimate per sample
  double worst_m = 0.0;
  for (size_t r = 0; r < with.size(); ++r) {
    const auto& a = with[r];
    const auto& b = plain[original_index[r]];
    for (int i = 0; i < 3; ++i)
      worst_m = std::max(
          worst_m, std::abs(a.state[state::kPos.offset + i] - b.state[state::kPos.offset + i]));
  }
  // The detector's look-ahead counts rows, so decisions near a copy may shift by a sample.
  CHECK_TEXT(worst_m < 1e-3, std::to_string(worst_m).c_str());
  LONGS_EQUAL(0, plain_summary.duplicate_samples);
  LONGS_EQUAL(copies, copies_summary.duplicate_samples);
}

TEST(Pipeline, ARecordingThatStartsMovingStartsTheFilterAtTheFirstQuietWindow) {
  // Five seconds of handling (the sensor being put on: 2 rad/s, several m/s^2) before the
  // simulated cube run. The filter must not align on the handling: it waits for the first
  // quiet init.duration_s, which is the cube's first rest, and from there gives what the run
  // without the handling gives, sample for sample; one `init` event says so, and there is no
  // gap event for the samples it skipped.
  sim::SimOptions o;
  o.motion = "cube";
  o.seed = 3;
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok(), s.message().c_str());
  const std::vector<jt::ImuSample>& plain = s.value().imu;
  constexpr std::int64_t kHandling_ns = 5'000'000'000;
  std::vector<jt::ImuSample> handled;
  const std::int64_t dt_ns = plain[1].time_ns - plain[0].time_ns;
  for (std::int64_t t = 0; t < kHandling_ns; t += dt_ns) {
    const double ts = static_cast<double>(t) * 1e-9;
    jt::ImuSample h = plain.front();
    h.time_ns = t;
    for (int i = 0; i < 3; ++i) {
      h.rate_sensor_radps[i] = static_cast<float>(2.0 * std::sin(3.0 * ts + i));
      h.accel_sensor_mps2[i] =
          static_cast<float>((i == 2 ? 9.81 : 0.0) + 4.0 * std::sin(5.0 * ts + 2.0 * i));
    }
    handled.push_back(h);
  }
  const std::size_t prefix = handled.size();
  for (jt::ImuSample x : plain) {
    x.time_ns += kHandling_ns;
    handled.push_back(x);
  }
  AppConfig config;
  apply_known_sensor_errors(s.value().errors, config.filter);
  auto run = [&](const std::vector<jt::ImuSample>& imu, std::vector<PipelineEvent>& events,
                 PipelineSummary& summary) {
    std::vector<rec::EstimateRow> rows;
    Pipeline p(config);
    summary = p.run(
        imu, [&](const rec::EstimateRow& r) { rows.push_back(r); },
        [&](const PipelineEvent& e) { events.push_back(e); });
    return rows;
  };
  std::vector<PipelineEvent> plain_events, events;
  PipelineSummary plain_summary, summary;
  const auto want = run(plain, plain_events, plain_summary);
  const auto got = run(handled, events, summary);
  LONGS_EQUAL(prefix, summary.waited_samples);
  LONGS_EQUAL(want.size(), got.size());
  int init_events = 0;
  for (const auto& e : events) {
    CHECK_TEXT(e.kind != "gap", e.text.c_str());
    if (e.kind == "init") {
      ++init_events;
      CHECK_TEXT(e.text.find("starts moving") != std::string::npos, e.text.c_str());
      CHECK_TEXT(e.text.find("5.00 s later") != std::string::npos, e.text.c_str());
    }
  }
  LONGS_EQUAL(1, init_events);
  double worst = 0.0;
  for (size_t k = 0; k < want.size(); ++k) {
    LONGS_EQUAL(want[k].time_ns + kHandling_ns, got[k].time_ns);
    for (int i = 0; i < state::kSize; ++i)
      worst = std::max(worst, std::abs(want[k].state[i] - got[k].state[i]));
  }
  DOUBLES_EQUAL(0.0, worst, 0.0);  // the same samples from the same start: the same floats

  // Without waiting (the old behaviour) the filter aligns on the handling and warns.
  config.init.wait_for_quiet = false;
  std::vector<PipelineEvent> old_events;
  PipelineSummary old_summary;
  const auto old_rows = run(handled, old_events, old_summary);
  LONGS_EQUAL(handled.size(), old_rows.size());
  bool warned = false;
  for (const auto& e : old_events) warned |= e.kind == "init";
  CHECK(warned);
}
