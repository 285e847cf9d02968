// `jumptrack calibrate --live`: guides a person through the six faces. A state machine fed one
// IMU sample at a time (simulated source today, the board's driver later):
//   prompt face -> wait until still -> hold (progress 0..1) -> pose accepted if it is a face not
//   done yet (else rejected) -> next prompt (on the next sample) -> wait for movement -> wait until
//   still ... -> after six faces, fit (calib::fit_calibration).
#pragma once

#include <string>
#include <vector>

#include "jumptrack/analysis/calibration.hpp"
#include "jumptrack/core/rest_detector.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::app {

struct LiveCalibrationOptions {
  calib::CalibrationOptions fit;
  double hold_s = 2.0;    ///< still this long per face
  double settle_s = 0.3;  ///< the first part of a hold is not averaged (the hand settles)
  /// Loose detector: the sensor is not calibrated yet (see CalibrationOptions::coarse_rest).
  RestDetectorParams rest{10, 2.0, 0.5, 3.0, 1.2, 0.2, kStandardGravity_mps2};
};

enum class LivePhase { kWaitStill, kHolding, kWaitMove, kDone, kFailed };

struct LiveEvent {
  enum Kind { kNone, kPrompt, kProgress, kPoseAccepted, kPoseRejected, kDone, kFailed };
  Kind kind = kNone;
  calib::Face face;       ///< prompt: the face asked for; accepted/rejected: the face found
  double progress = 0.0;  ///< kProgress: fraction of hold_s
  std::string text;       ///< what to show the person
};

class LiveCalibration {
 public:
  explicit LiveCalibration(const LiveCalibrationOptions& options = LiveCalibrationOptions());

  /// The first prompt.
  LiveEvent start();
  /// One sample (time order). Returns what happened, kNone most of the time.
  LiveEvent update(const jt::ImuSample& sample);

  LivePhase phase() const { return phase_; }
  const calib::Face& requested() const { return requested_; }
  const std::vector<calib::Face>& faces_done() const { return done_; }
  /// Valid once phase() is kDone (or kFailed: the message).
  const calib::Result<calib::CalibrationResult>& result() const { return result_; }
  /// Mean temperature of the samples that had one.
  bool has_temperature() const { return temperature_n_ > 0; }
  double temperature_c() const {
    return temperature_n_ > 0 ? temperature_sum_ / temperature_n_ : 0.0;
  }

 private:
  LiveEvent prompt();
  LiveEvent finish_hold();

  LiveCalibrationOptions options_;
  RestDetector detector_;
  LivePhase phase_ = LivePhase::kWaitStill;
  bool prompt_pending_ = false;
  calib::Face requested_;
  std::vector<calib::Face> done_;
  std::vector<calib::StaticPose> poses_;
  std::int64_t previous_ns_ = -1;
  std::int64_t hold_begin_ns_ = 0;
  // Sums of the samples averaged in the current hold.
  Eigen::Vector3d sum_a_, sum_a2_, sum_w_, sum_w2_;
  int n_ = 0;
  double temperature_sum_ = 0.0;
  double temperature_n_ = 0.0;
  calib::Result<calib::CalibrationResult> result_;
};

}  // namespace jt::app
