// calibration.toml: the result of `jumptrack calibrate`, read by `jumptrack filter --calibration`.
// Every parameter with its 1 sigma, the number of poses, residual RMS, g, sensor id, date and
// temperature (docs/calibration.md lists every key). Reading rejects unknown and missing keys.
#pragma once

#include <string>
#include <vector>

#include "jumptrack/app/config.hpp"
#include "jumptrack/core/result.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/hal/imu_source.hpp"
#include "jumptrack/analysis/calibration.hpp"
#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::app {

struct CalibrationRecord {
  SensorErrors errors;  ///< the parameter values
  SensorErrors
      sigma;  ///< 1 sigma of each value, same layout (scale entries: 1 sigma, not 1 + sigma)
  /// Parameter names (jt::calib::param_name, plus "scale_rate_x" ...) held at nominal, not fitted.
  std::vector<std::string> not_estimated;
  int poses = 0;
  double residual_rms_mps2 = 0.0;
  double gravity_mps2 = kStandardGravity_mps2;
  std::string sensor_id;
  std::string date_utc;  ///< ISO 8601, e.g. 2025-03-01T12:00:00Z
  bool has_temperature = false;
  double temperature_c = 0.0;
  std::string source;  ///< the recording it came from, or "live"

  bool estimated(const std::string& name) const;
};

/// The record of a fit (date: now, UTC).
CalibrationRecord make_record(const calib::CalibrationResult& result, const std::string& sensor_id,
                              const std::string& source);
/// The current time as ISO 8601 UTC.
std::string utc_now_iso8601();

std::string calibration_to_toml(const CalibrationRecord& record);
/// Parses calibration TOML; errors name the origin, line, key, what was expected and found.
Result<CalibrationRecord> parse_calibration(const std::string& toml_text,
                                            const std::string& origin);
Result<CalibrationRecord> load_calibration(const std::string& path);
/// Writes the file atomically (a temporary moved into place: recording/atomic_file.hpp); refuses
/// (kOutputRefused) to replace an existing one unless `overwrite`, and one of `inputs` always.
Status save_calibration(const std::string& path, const CalibrationRecord& record, bool overwrite,
                        const std::vector<std::string>& inputs = {});

/// `jumptrack filter --calibration/--calibrate`: parameters with a state (b_a, s_a, b_w) set x0
/// and sigma0 from value and 1 sigma; the gyro bias then no longer comes from the first rest.
void apply_calibration(const CalibrationRecord& c, FilterParams& p, InitOptions& init);
/// Misalignment and gyro sensitivity have no state: corrected in the samples. Returns the samples
/// corrected (0 when there is nothing to correct).
std::size_t correct_samples(const SensorErrors& e, std::vector<jt::ImuSample>& imu);
/// Whether `e` has anything correct_sample() changes (misalignment, gyro sensitivity).
bool needs_sample_correction(const SensorErrors& e);
/// One sample of correct_samples(); no allocation (the per-sample path of `jumptrack run`).
void correct_sample(const SensorErrors& e, jt::ImuSample& s);

/// `jumptrack run` with a calibration: the source's samples corrected by correct_sample().
class CalibratedSource final : public hal::ImuSource {
 public:
  CalibratedSource(hal::ImuSource& inner, const SensorErrors& errors)
      : inner_(inner), errors_(errors) {}
  hal::Status start() override { return inner_.start(); }
  hal::Status read(jt::ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                   hal::SourceRead& result) override;
  bool poll_event(hal::SourceEvent& event) override { return inner_.poll_event(event); }
  double nominal_rate_hz() const override { return inner_.nominal_rate_hz(); }
  const char* name() const override { return inner_.name(); }
  std::uint64_t lost_samples() const override { return inner_.lost_samples(); }

 private:
  hal::ImuSource& inner_;
  SensorErrors errors_;
};
/// Mean temperature of the samples that have one; false when none has.
bool mean_temperature(const std::vector<jt::ImuSample>& imu, double& mean_c);

/// One JSON object of a fit (for `jumptrack calibrate --json`).
std::string calibration_to_json(const CalibrationRecord& record,
                                const calib::CalibrationResult& result);

}  // namespace jt::app
