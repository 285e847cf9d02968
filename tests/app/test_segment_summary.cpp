// Segment summaries: hand-computed rows, and the simulator's ground truth as the expectation.
#include <cmath>
#include <string>
#include <vector>

#include "jumptrack/app/pipeline.hpp"
#include "jumptrack/analysis/segment_summary.hpp"
#include "jumptrack/host_sim/simulator.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

namespace {

constexpr int kPx = state::kPos.offset;

rec::EstimateRow row_at(std::int64_t t_ns, double x, double y, double z, double var, bool rest) {
  rec::EstimateRow r;
  r.time_ns = t_ns;
  r.state[kPx] = x;
  r.state[kPx + 1] = y;
  r.state[kPx + 2] = z;
  for (int i = 0; i < 3; ++i) r.var[kPx + i] = var;
  r.zero_velocity = rest;
  return r;
}

struct Stats {
  std::vector<double> normalized;  // error / sigma
  std::vector<double> normalized_height;
  double worst_height_error_m = 0.0;
};

// Segments of one simulated run, each compared with the simulator's truth over the same samples.
void collect(const std::string& motion, std::uint64_t seed, Stats& stats, std::string& log) {
  sim::SimOptions o;
  o.motion = motion;
  o.seed = seed;
  o.jump.sway = false;  // perfectly still rests: the jump as before issue 15's realism
  o.jump.wobble = false;
  auto s = sim::simulate(o);
  CHECK_TEXT(s.ok(), s.message().c_str());
  AppConfig config;
  apply_known_sensor_errors(s.value().errors, config.filter);
  Pipeline p(config);
  std::vector<SmoothedSegment> segments;
  p.run(
      s.value().imu, [](const rec::EstimateRow&) {}, [](const PipelineEvent&) {},
      [&](const SmoothedSegment& seg) { segments.push_back(seg); });
  CHECK(!segments.empty());
  for (const auto& seg : segments) {
    CHECK(seg.smoothed);
    const auto& g = seg.summary;
    const auto& truth = s.value().truth;
    const auto first = static_cast<std::size_t>(seg.first),
               last = static_cast<std::size_t>(seg.last);
    const auto& a = truth[first];
    const auto& b = truth[last];
    for (int i = 0; i < 3; ++i) {
      const double err = g.displacement_global_m[i] - (b.pos_global_m[i] - a.pos_global_m[i]);
      stats.normalized.push_back(err / std::max(g.sigma_displacement_global_m[i], 1e-6));
    }
    // true height above the same reference samples (the rows before the first moving one)
    std::size_t first_moving = 0;
    while (first_moving < seg.rows.size() && seg.rows[first_moving].zero_velocity) ++first_moving;
    const std::size_t rest_end = std::max<std::size_t>(first_moving, 1);
    double z_ref = 0.0, z_max = -1e9;
    for (std::size_t k = 0; k < rest_end; ++k) z_ref += truth[first + k].pos_global_m[2];
    z_ref /= static_cast<double>(rest_end);
    for (std::size_t k = first; k <= last; ++k) z_max = std::max(z_max, truth[k].pos_global_m[2]);
    const double height_err = g.peak_height_m - (z_max - z_ref);
    stats.worst_height_error_m = std::max(stats.worst_height_error_m, std::abs(height_err));
    stats.normalized_height.push_back(height_err / std::max(g.sigma_peak_height_m, 1e-6));
    char b2[200];
    std::snprintf(b2, sizeof b2,
                  "%s seed %llu seg %lld: height %.4f (true %.4f, sigma %.4f), |d| %.4f +- %.4f\n",
                  motion.c_str(), static_cast<unsigned long long>(seed),
                  static_cast<long long>(g.segment_id), g.peak_height_m, z_max - z_ref,
                  g.sigma_peak_height_m, g.displacement_m, g.sigma_displacement_m);
    log += b2;
  }
}

}  // namespace

TEST_GROUP(SegmentSummary){};

TEST(SegmentSummary, HandComputedRows) {
  // rest at z = 1.0 (two rows), a move up to 1.5 and across, rest again
  std::vector<rec::EstimateRow> rows = {
      row_at(1000, 0.0, 0.0, 1.0, 1e-4, true), row_at(2000, 0.0, 0.0, 1.0, 1e-4, true),
      row_at(3000, 0.5, 0.0, 1.5, 2e-4, false), row_at(4000, 3.0, 4.0, 1.2, 5e-4, false),
      row_at(5000, 3.0, 4.0, 1.0, 5e-4, true)};
  const rec::SegmentRow g = summarize_segment(7, rows, true, false);
  LONGS_EQUAL(7, g.segment_id);
  LONGS_EQUAL(5, g.samples);
  LONGS_EQUAL(1000, g.start_ns);
  LONGS_EQUAL(5000, g.end_ns);
  LONGS_EQUAL(3000, g.moving_start_ns);
  LONGS_EQUAL(4000, g.moving_end_ns);
  DOUBLES_EQUAL(4e-6, g.duration_s, 1e-15);
  DOUBLES_EQUAL(1e-6, g.moving_duration_s, 1e-15);
  DOUBLES_EQUAL(3.0, g.displacement_global_m[0], 1e-12);
  DOUBLES_EQUAL(4.0, g.displacement_global_m[1], 1e-12);
  DOUBLES_EQUAL(0.0, g.displacement_global_m[2], 1e-12);
  DOUBLES_EQUAL(5.0, g.displacement_m, 1e-12);
  const double sigma_axis = std::sqrt(5e-4 - 1e-4);
  DOUBLES_EQUAL(sigma_axis, g.sigma_displacement_global_m[0], 1e-12);
  DOUBLES_EQUAL(sigma_axis, g.sigma_displacement_m, 1e-12);  // (0.6^2 + 0.8^2) sigma^2
  DOUBLES_EQUAL(0.5, g.peak_height_m, 1e-12);
  DOUBLES_EQUAL(std::sqrt(5e-4 - 1e-4), g.sigma_peak_height_m,
                1e-12);  // the end's, larger than the peak's
  LONGS_EQUAL(3000, g.peak_time_ns);
}

TEST(SegmentSummary, EmptyAndRestOnlySegments) {
  const rec::SegmentRow empty = summarize_segment(0, {}, true, false);
  LONGS_EQUAL(0, empty.samples);
  std::vector<rec::EstimateRow> rows = {row_at(0, 1, 2, 3, 1e-4, true),
                                        row_at(10, 1, 2, 3, 1e-4, true)};
  const rec::SegmentRow g = summarize_segment(1, rows, false, true);
  DOUBLES_EQUAL(0.0, g.displacement_m, 1e-12);
  DOUBLES_EQUAL(0.0, g.peak_height_m, 1e-12);
  CHECK_FALSE(g.smoothed);
  CHECK(g.truncated);
}

TEST(SegmentSummary, JumpHeightsAndDisplacementsAgreeWithTruthWithinTheirSigmas) {
  Stats stats;
  std::string log;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    collect("jump", seed, stats, log);
    collect("cube", seed, stats, log);
  }
  UT_PRINT(log.c_str());
  // issue 4: jump heights within 1 cm of truth; every segment height within 1 cm too
  CHECK_TEXT(stats.worst_height_error_m <= 0.01, log.c_str());
  // the 1-sigma values are honest: normalized displacement errors have an RMS near 1
  for (const auto* z : {&stats.normalized, &stats.normalized_height}) {
    double sum2 = 0.0, worst = 0.0;
    for (double v : *z) {
      sum2 += v * v;
      worst = std::max(worst, std::abs(v));
    }
    const double rms = std::sqrt(sum2 / static_cast<double>(z->size()));
    const std::string msg = std::string(z == &stats.normalized ? "displacement" : "peak height") +
                            ": normalized error RMS " + std::to_string(rms) + ", worst " +
                            std::to_string(worst) + " over " + std::to_string(z->size());
    UT_PRINT(msg.c_str());
    CHECK_TEXT(rms > 0.3 && rms < 2.0, msg.c_str());
    CHECK_TEXT(worst < 5.0, msg.c_str());
  }
}
