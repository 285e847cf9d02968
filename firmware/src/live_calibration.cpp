#include "jumptrack/app/live_calibration.hpp"

#include <algorithm>
#include <cmath>

namespace jt::app {

namespace {
// The order of the prompts: flat on the table first.
const calib::Face kOrder[6] = {{2, 1}, {2, -1}, {0, 1}, {0, -1}, {1, 1}, {1, -1}};

std::string how_to(const calib::Face& f) {
  const char axis = "xyz"[f.axis];
  const char down = f.sign > 0 ? '-' : '+';
  return "turn the sensor so that its " + std::string(1, down) + axis + " face points down (" +
         f.label() + ") and hold it still";
}
}  // namespace

LiveCalibration::LiveCalibration(const LiveCalibrationOptions& o)
    : options_(o), detector_([&] {
        RestDetectorParams p = o.rest;
        p.gravity_mps2 = o.fit.gravity_mps2;
        return p;
      }()) {
  sum_a_ = sum_a2_ = sum_w_ = sum_w2_ = Eigen::Vector3d::Zero();
}

LiveEvent LiveCalibration::start() { return prompt(); }

LiveEvent LiveCalibration::prompt() {
  for (const calib::Face& f : kOrder)
    if (std::find(done_.begin(), done_.end(), f) == done_.end()) {
      requested_ = f;
      break;
    }
  phase_ = LivePhase::kWaitStill;
  LiveEvent e;
  e.kind = LiveEvent::kPrompt;
  e.face = requested_;
  e.text = "face " + std::to_string(done_.size() + 1) + " of 6: " + how_to(requested_) + " for " +
           std::to_string(static_cast<int>(std::lround(options_.hold_s))) + " s";
  return e;
}

LiveEvent LiveCalibration::update(const jt::ImuSample& s) {
  LiveEvent none;
  if (phase_ == LivePhase::kDone || phase_ == LivePhase::kFailed) return none;
  const float dt_s = previous_ns_ < 0
                         ? 0.0f
                         : static_cast<float>(static_cast<double>(s.time_ns - previous_ns_) * 1e-9);
  previous_ns_ = s.time_ns;
  if (s.has_temperature && std::isfinite(s.temperature_c)) {
    temperature_sum_ += static_cast<double>(s.temperature_c);
    temperature_n_ += 1.0;
  }
  const Vec3<float> a(s.accel_sensor_mps2[0], s.accel_sensor_mps2[1], s.accel_sensor_mps2[2]);
  const Vec3<float> w(s.rate_sensor_radps[0], s.rate_sensor_radps[1], s.rate_sensor_radps[2]);
  const bool still = detector_.update(a, w, dt_s);

  if (prompt_pending_) {  // after a pose: the next prompt, then wait until the sensor moves
    prompt_pending_ = false;
    LiveEvent e = prompt();
    phase_ = LivePhase::kWaitMove;
    return e;
  }
  switch (phase_) {
    case LivePhase::kWaitMove:
      if (!still) phase_ = LivePhase::kWaitStill;
      return none;
    case LivePhase::kWaitStill:
      if (!still) return none;
      phase_ = LivePhase::kHolding;
      hold_begin_ns_ = s.time_ns;
      sum_a_ = sum_a2_ = sum_w_ = sum_w2_ = Eigen::Vector3d::Zero();
      n_ = 0;
      [[fallthrough]];
    case LivePhase::kHolding: {
      if (!still) {  // moved before the end: start the hold again
        phase_ = LivePhase::kWaitStill;
        LiveEvent e;
        e.kind = LiveEvent::kProgress;
        e.face = requested_;
        e.progress = 0.0;
        e.text = "moved: hold still";
        return e;
      }
      const double held_s = static_cast<double>(s.time_ns - hold_begin_ns_) * 1e-9;
      if (held_s >= options_.settle_s && !(s.flags & jt::kFlagSaturatedAny)) {
        const Eigen::Vector3d ad = a.cast<double>(), wd = w.cast<double>();
        sum_a_ += ad;
        sum_a2_ += ad.cwiseAbs2();
        sum_w_ += wd;
        sum_w2_ += wd.cwiseAbs2();
        ++n_;
      }
      if (held_s >= options_.hold_s && n_ > 0) return finish_hold();
      LiveEvent e;
      e.kind = LiveEvent::kProgress;
      e.face = requested_;
      e.progress = std::min(1.0, held_s / options_.hold_s);
      return e;
    }
    default:
      return none;
  }
}

LiveEvent LiveCalibration::finish_hold() {
  calib::StaticPose p;
  p.begin_ns = hold_begin_ns_;
  p.end_ns = previous_ns_;
  p.samples = n_;
  p.accel_mean_sensor_mps2 = sum_a_ / n_;
  p.rate_mean_sensor_radps = sum_w_ / n_;
  p.accel_std_mps2 =
      (sum_a2_ / n_ - p.accel_mean_sensor_mps2.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  p.rate_std_radps =
      (sum_w2_ / n_ - p.rate_mean_sensor_radps.cwiseAbs2()).cwiseMax(0.0).cwiseSqrt();
  bool within = false;
  const calib::Face f =
      calib::nearest_face(p.accel_mean_sensor_mps2, options_.fit.face_tolerance_deg, within);
  phase_ = LivePhase::kWaitMove;
  prompt_pending_ = true;
  LiveEvent e;
  e.face = f;
  if (!within) {
    e.kind = LiveEvent::kPoseRejected;
    e.text = "this pose is not one of the six faces (tilted); " + how_to(requested_);
    return e;
  }
  if (std::find(done_.begin(), done_.end(), f) != done_.end()) {
    e.kind = LiveEvent::kPoseRejected;
    e.text = f.label() + " is done already; " + how_to(requested_);
    return e;
  }
  done_.push_back(f);
  poses_.push_back(p);
  if (done_.size() < 6) {
    e.kind = LiveEvent::kPoseAccepted;
    e.text = f.label() + " done (" + std::to_string(done_.size()) + " of 6)";
    return e;
  }
  result_ = calib::fit_calibration(poses_, options_.fit);
  if (result_.ok()) {
    result_.value().has_temperature = has_temperature();
    result_.value().temperature_c = temperature_c();
  }
  prompt_pending_ = false;
  phase_ = result_.ok() ? LivePhase::kDone : LivePhase::kFailed;
  e.kind = result_.ok() ? LiveEvent::kDone : LiveEvent::kFailed;
  e.text = result_.ok() ? "all six faces done: calibrated" : result_.message();
  return e;
}

}  // namespace jt::app
