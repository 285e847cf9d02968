// x-io Gait-Tracking (shared/data/xio_gait_tracking_ngimu): NGIMU CSV in deg/s and g. The
// timestamps are irregular (repeated values, gaps to ~12.5 ms) and are kept exactly: no
// resampling. No truth trajectory: the walk is a loop, recorded as meta truth_loop_closure.
#include "import_internal.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::rec::imp {

namespace {
constexpr double kXioG = 9.81;  // x-io's gait_tracking.py multiplies g by 9.81 (README)
}

Result<ImportData> parse_xio(const std::vector<std::string>& inputs) {
  if (auto s = require_one_input(inputs, "xio"); !s.ok()) return s;
  auto csv = CsvTable::load(inputs[0]);
  if (!csv.ok()) return Status(csv);
  enum { kT, kGx, kGy, kGz, kAx, kAy, kAz };
  auto col = map_columns(csv.value(),
                         {{"Time (s)"},
                          {"Gyroscope X (deg/s)"},
                          {"Gyroscope Y (deg/s)"},
                          {"Gyroscope Z (deg/s)"},
                          {"Accelerometer X (g)"},
                          {"Accelerometer Y (g)"},
                          {"Accelerometer Z (g)"}},
                         "xio");
  if (!col.ok()) return Status(col);
  const auto& c = col.value();
  ImportData d;
  TimeOrder order(true);  // repeated timestamps are a known quirk of this file: kept
  ImuColumns imu;
  imu.time = kT;
  imu.accel_x = kAx;
  imu.rate_x = kGx;
  for (int i = 0; i < 3; ++i) {
    imu.accel_scale[i] = kXioG;
    imu.rate_scale[i] = kPi / 180.0;
  }
  auto& t = csv.value();
  std::int64_t repeated = 0, duplicates = 0;
  for (;;) {
    auto more = t.next();
    if (!more.ok()) return Status(more);
    if (!more.value()) break;
    jt::ImuSample s;
    if (auto st = read_imu_row(t, c, imu, order, s); !st.ok()) return st;
    if (!d.imu.empty() && d.imu.back().time_ns == s.time_ns) {
      const auto& b = d.imu.back();
      bool same = true;
      for (int i = 0; i < 3; ++i)
        same = same && b.accel_sensor_mps2[i] == s.accel_sensor_mps2[i] &&
               b.rate_sensor_radps[i] == s.rate_sensor_radps[i];
      ++repeated;
      duplicates += same ? 1 : 0;
    }
    d.imu.push_back(s);
  }
  d.meta = {
      {meta_key::kDataset, "xio_gait_tracking_ngimu"},
      {meta_key::kTrial, file_stem(inputs[0])},
      {meta_key::kSensorModel, "x-io NGIMU"},
      {meta_key::kNominalRateHz, "400"},
      {meta_key::kImportUnits,
       "Accelerometer * (g) x 9.81 -> accel_*_mps2 (x-io's own factor); Gyroscope * (deg/s) x "
       "pi/180 -> "
       "rate_*_radps; NGIMU sensor frame unchanged (axis up reads +1 g); Time (s) -> time_ns "
       "(round to ns)"},
      {meta_key::kImportNotes,
       "timestamps kept as recorded, no resampling: irregular (median dt 2.5 ms), gaps up to ~12.5 "
       "ms, " +
           std::to_string(repeated) + " repeated timestamps (dt = 0), " +
           std::to_string(duplicates) + " of them exact copies of the previous row"},
      {meta_key::kTruthFields, "none (no truth rows)"},
      {meta_key::kTruthLoopClosure, "true"},
      {meta_key::kLicence,
       "MIT, (c) 2022 x-io Technologies (github.com/xioTechnologies/Gait-Tracking)"},
  };
  return d;
}

}  // namespace jt::rec::imp
