// The live calibration state machine with a simulated person (host_sim PoseSequenceSource):
// prompts in order, a repeated face is rejected, it completes and the fit meets issue 5's targets
// against the simulator's true errors.
#include <cmath>
#include <string>
#include <vector>

#include "jumptrack/app/live_calibration.hpp"
#include "jumptrack/host_sim/pose_sequence.hpp"
#include "jumptrack/core/constants.hpp"

#include <CppUTest/TestHarness.h>

using namespace jt;
using namespace jt::app;

TEST_GROUP(LiveCalibration){};

TEST(LiveCalibration, GuidesThroughSixFacesRejectsARepeatAndFits) {
  sim::PoseSequenceOptions po;
  po.seed = 11;
  auto src = sim::PoseSequenceSource::create(po);
  CHECK_TEXT(src.ok(), src.message().c_str());
  LiveCalibration live;
  std::vector<LiveEvent> prompts, accepted, rejected;
  int progress_events = 0;
  double last_progress = 0.0;
  bool progress_monotone = true;
  LiveEvent e = live.start();
  prompts.push_back(e);
  bool mistake_made = false;
  auto respond = [&](const LiveEvent& p) {
    // The person gets the third prompt wrong once: turns back to +z up (a face already done).
    if (prompts.size() == 3 && !mistake_made) {
      mistake_made = true;
      src.value()->turn_to_face(2, 1);
      return;
    }
    src.value()->turn_to_face(p.face.axis, p.face.sign);
  };
  respond(e);
  for (long k = 0;
       k < 120000 && live.phase() != LivePhase::kDone && live.phase() != LivePhase::kFailed; ++k) {
    e = live.update(src.value()->next());
    switch (e.kind) {
      case LiveEvent::kPrompt:
        prompts.push_back(e);
        respond(e);
        last_progress = 0.0;
        break;
      case LiveEvent::kProgress:
        ++progress_events;
        if (e.progress > 0.0 && e.progress < last_progress) progress_monotone = false;
        last_progress = e.progress;
        break;
      case LiveEvent::kPoseAccepted:
        accepted.push_back(e);
        break;
      case LiveEvent::kPoseRejected:
        rejected.push_back(e);
        break;
      default:
        break;
    }
  }
  CHECK_TEXT(live.phase() == LivePhase::kDone, live.result().message().c_str());
  // Prompts: +z, -z, +x (person repeats +z: rejected), +x again, -x, +y, -y.
  const char* want[] = {"+z up", "-z up", "+x up", "+x up", "-x up", "+y up", "-y up"};
  LONGS_EQUAL(7, static_cast<long>(prompts.size()));
  for (std::size_t i = 0; i < prompts.size(); ++i)
    STRCMP_EQUAL(want[i], prompts[i].face.label().c_str());
  CHECK(prompts[0].text.find("-z face points down") != std::string::npos);
  LONGS_EQUAL(1, static_cast<long>(rejected.size()));
  STRCMP_EQUAL("+z up", rejected[0].face.label().c_str());
  CHECK_TEXT(rejected[0].text.find("+z up is done already") != std::string::npos,
             rejected[0].text.c_str());
  LONGS_EQUAL(5, static_cast<long>(accepted.size()));  // the sixth ends in kDone
  LONGS_EQUAL(6, static_cast<long>(live.faces_done().size()));
  CHECK(progress_events > 6 * 1000);  // 2 s holds at 1 kHz
  CHECK(progress_monotone);

  // The fit against the simulated person's true sensor errors.
  const calib::CalibrationResult& r = live.result().value();
  const SensorErrors& truth = src.value()->errors();
  LONGS_EQUAL(6, r.poses);
  for (int i = 0; i < 3; ++i) {
    const std::string msg =
        "axis " + std::to_string(i) + ": bias err " +
        std::to_string(r.errors.bias_accel_mps2[i] - truth.bias_accel_mps2[i]) + ", scale err " +
        std::to_string(r.errors.scale_accel[i] - truth.scale_accel[i]) + ", gyro bias err " +
        std::to_string(r.errors.bias_rate_radps[i] - truth.bias_rate_radps[i]);
    UT_PRINT(msg.c_str());
    CHECK_TEXT(std::abs(r.errors.bias_accel_mps2[i] - truth.bias_accel_mps2[i]) <= 0.01,
               msg.c_str());
    CHECK_TEXT(std::abs(r.errors.scale_accel[i] - truth.scale_accel[i]) <= 0.002, msg.c_str());
    CHECK_TEXT(
        std::abs(r.errors.bias_rate_radps[i] - truth.bias_rate_radps[i]) <= 0.02 * kPi / 180.0,
        msg.c_str());
  }
  CHECK(r.has_temperature);
}

TEST(LiveCalibration, MovingDuringTheHoldRestartsTheProgress) {
  sim::PoseSequenceOptions po;
  po.seed = 12;
  auto src = sim::PoseSequenceSource::create(po);
  CHECK_TEXT(src.ok(), src.message().c_str());
  LiveCalibration live;
  (void)live.start();
  // Hold +z for 1 s (half the hold), then turn away before it completes.
  double best = 0.0;
  for (int k = 0; k < 1200; ++k) {
    const LiveEvent e = live.update(src.value()->next());
    if (e.kind == LiveEvent::kProgress) best = std::max(best, e.progress);
  }
  CHECK(best > 0.2 && best < 1.0);
  src.value()->turn_to_face(0, 1);
  bool restarted = false;
  for (int k = 0; k < 1500; ++k) {
    const LiveEvent e = live.update(src.value()->next());
    if (e.kind == LiveEvent::kProgress && e.progress == 0.0) restarted = true;
    CHECK(e.kind != LiveEvent::kPoseAccepted);
  }
  CHECK(restarted);
  CHECK(live.faces_done().empty());
}
