// The HAL delivers core's sample type (core/include/jumptrack/core/imu_sample.hpp); these names
// keep hal::ImuSample and the hal::kFlag* bits for the drivers and their callers.
#pragma once

#include "jumptrack/core/imu_sample.hpp"

namespace jt::hal {

using jt::ImuSample;
using jt::kFlagGapBefore;
using jt::kFlagNone;
using jt::kFlagSaturatedAccelX;
using jt::kFlagSaturatedAccelY;
using jt::kFlagSaturatedAccelZ;
using jt::kFlagSaturatedAny;
using jt::kFlagSaturatedRateX;
using jt::kFlagSaturatedRateY;
using jt::kFlagSaturatedRateZ;
using jt::SampleFlags;

}  // namespace jt::hal
