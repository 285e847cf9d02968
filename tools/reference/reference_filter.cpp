// The double-precision reference EKF (core/ekf_reference) over a whole recording, for
// experiments on real data: is a result limited by float, or by the model and its noise?
// Zero velocity from the recording's own labels (truth.at_rest), no smoother; prints the
// dataset metric of `jumptrack eval` (filtered) for the run.
//
//   jt_reference_filter IN.db CONFIG.toml [max_conditioning_ratio]
//
// Offline tool: it allocates freely (the float filter is the one that runs on the board).
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "jumptrack/app/config.hpp"
#include "jumptrack/datasets/dataset_metrics.hpp"
#include "jumptrack/analysis/ekf_reference.hpp"
#include "jumptrack/recording/reader.hpp"

using namespace jt;

namespace {
int fail(const std::string& msg) {
  std::fprintf(stderr, "jt_reference_filter: %s\n", msg.c_str());
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4)
    return fail("usage: jt_reference_filter IN.db CONFIG.toml [max_conditioning_ratio]");
  auto config = app::load_config(argv[2]);
  if (!config.ok()) return fail(config.message());
  FilterParams params = config.value().filter;
  if (argc == 4) {
    char* end = nullptr;
    params.safeguards.max_conditioning_ratio = std::strtod(argv[3], &end);
    if (end == argv[3] || *end != '\0' || !(params.safeguards.max_conditioning_ratio > 0))
      return fail(std::string("max_conditioning_ratio: expected a number > 0, found '") + argv[3] +
                  "'");
  }
  rec::RecordingReader reader;
  if (auto s = reader.open(argv[1]); !s.ok()) return fail(s.message());
  auto imu = reader.read_imu();
  auto truth = reader.read_truth();
  auto meta = reader.read_meta();
  if (!imu.ok()) return fail(imu.message());
  if (!truth.ok()) return fail(truth.message());
  if (!meta.ok()) return fail(meta.message());
  if (truth.value().size() != imu.value().size())
    return fail(
        std::string(argv[1]) + ": needs one truth row (with at_rest) per imu sample, found " +
        std::to_string(truth.value().size()) + " for " + std::to_string(imu.value().size()));

  // Initial tilt and gyro bias from the first init.duration_s, as the float pipeline does.
  EkfReference ekf(params);
  const auto& samples = imu.value();
  Vec3<double> sum_a = Vec3<double>::Zero(), sum_w = Vec3<double>::Zero();
  int n = 0;
  for (const auto& s : samples) {
    if (static_cast<double>(s.time_ns - samples.front().time_ns) * 1e-9 >
        config.value().init.duration_s)
      break;
    for (int k = 0; k < 3; ++k) {
      sum_a(k) += s.accel_sensor_mps2[k];
      sum_w(k) += s.rate_sensor_radps[k];
    }
    ++n;
  }
  if (n > 0) {
    ekf.align_from_rest(sum_a / n);
    Eigen::VectorXd x = ekf.x();
    x.segment<3>(state::kBiasRate.offset) = sum_w / n;
    ekf.set_state(x, ekf.P());
  }
  std::vector<rec::EstimateRow> estimates;
  estimates.reserve(samples.size());
  for (std::size_t k = 0; k < samples.size(); ++k) {
    const double dt_s =
        k ? static_cast<double>(samples[k].time_ns - samples[k - 1].time_ns) * 1e-9 : 0.0;
    Vec3<double> accel, rate;
    for (int j = 0; j < 3; ++j) {
      accel(j) = samples[k].accel_sensor_mps2[j];
      rate(j) = samples[k].rate_sensor_radps[j];
    }
    ekf.step(dt_s, accel, rate, truth.value()[k].at_rest);
    rec::EstimateRow row;
    row.time_ns = samples[k].time_ns;
    for (int j = 0; j < state::kSize; ++j) {
      row.state[j] = ekf.x()(j);
      row.var[j] = ekf.P()(j, j);
    }
    estimates.push_back(row);
  }
  auto report = app::dataset_report(meta.value(), truth.value(), estimates, std::nullopt);
  if (!report.ok()) return fail(report.message());
  if (!report.value())
    return fail(std::string(argv[1]) + ": not a dataset recording (meta 'dataset')");
  for (const auto& m : report.value()->metrics)
    std::printf("%s %.6f (published %.6f); inflated updates %lu\n", m.key.c_str(), m.filtered,
                m.published, ekf.counters().inflated_updates);
  return 0;
}
