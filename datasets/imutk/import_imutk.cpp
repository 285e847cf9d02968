// imu_tk Xsens MTi multi-position recording (shared/data/imu_tk_xsens_multiposition): raw
// 16-bit counts. Converting counts to SI *is* the calibration problem, so the import applies
// only the nominal (datasheet) scale and the authors' zero offsets: si = (counts - offset) /
// scale. Misalignment is not applied. Calibration then estimates the residual bias and
// sensitivity (about 1 %), and the meta says that the data are nominally scaled.
#include "import_internal.hpp"
#include "jumptrack/recording/schema.hpp"

namespace jt::rec::imp {
namespace {
// From the imu_tk README (Tedaldi et al.'s calibrate.m on this same recording).
constexpr double kAccelOffsetCounts[3] = {33123.0, 33276.0, 32360.0};
constexpr double kAccelCountsPerMps2[3] = {415.0, 413.0, 415.0};
constexpr double kGyroOffsetCounts[3] = {32768.0, 32466.0, 32485.0};
constexpr double kGyroCountsPerRadps[3] = {4778.0, 4758.0, 4766.0};
}  // namespace

Result<ImportData> parse_imutk(const std::vector<std::string>& inputs) {
  if (auto s = require_one_input(inputs, "imutk"); !s.ok()) return s;
  auto csv = CsvTable::load(inputs[0]);
  if (!csv.ok()) return Status(csv);
  enum { kT, kAx, kAy, kAz, kGx, kGy, kGz };
  auto col = map_columns(csv.value(),
                         {{"t_s"},
                          {"acc_x_counts"},
                          {"acc_y_counts"},
                          {"acc_z_counts"},
                          {"gyro_x_counts"},
                          {"gyro_y_counts"},
                          {"gyro_z_counts"}},
                         "imutk");
  if (!col.ok()) return Status(col);
  const auto& c = col.value();
  ImportData d;
  TimeOrder order(false);
  ImuColumns imu;
  imu.time = kT;
  imu.accel_x = kAx;
  imu.rate_x = kGx;
  imu.integer_counts = true;
  for (int i = 0; i < 3; ++i) {
    imu.accel_offset[i] = kAccelOffsetCounts[i];
    imu.accel_scale[i] = 1.0 / kAccelCountsPerMps2[i];
    imu.rate_offset[i] = kGyroOffsetCounts[i];
    imu.rate_scale[i] = 1.0 / kGyroCountsPerRadps[i];
  }
  auto& t = csv.value();
  for (;;) {
    auto more = t.next();
    if (!more.ok()) return Status(more);
    if (!more.value()) break;
    jt::ImuSample s;
    if (auto st = read_imu_row(t, c, imu, order, s); !st.ok()) return st;
    d.imu.push_back(s);
  }
  d.meta = {
      {meta_key::kDataset, "imu_tk_xsens_multiposition"},
      {meta_key::kTrial, file_stem(inputs[0])},
      {meta_key::kSensorModel, "Xsens MTi"},
      {meta_key::kNominalRateHz, "100"},
      {meta_key::kGravity, "9.81744"},  // the authors' local g (apps/test_imu_calib.cpp)
      {meta_key::kImportUnits,
       "NOMINALLY SCALED raw counts: accel_mps2 = (acc_counts - (33123, 33276, 32360)) / (415, "
       "413, 415); "
       "rate_radps = (gyro_counts - (32768, 32466, 32485)) / (4778, 4758, 4766) (datasheet scale, "
       "the authors' "
       "offsets); datasheet misalignment NOT applied; Xsens sensor frame unchanged (right-handed, "
       "axis up reads +g); "
       "t_s -> time_ns"},
      {"import_scaling", "nominal"},
      {"nominal_accel_offset_counts", "33123 33276 32360"},
      {"nominal_accel_scale_counts_per_mps2", "415 413 415"},
      {"nominal_gyro_offset_counts", "32768 32466 32485"},
      {"nominal_gyro_scale_counts_per_radps", "4778 4758 4766"},
      {meta_key::kImportNotes,
       "multi-position calibration recording: ~51 s initial rest, then ~38-40 static poses; "
       "residual bias and "
       "sensitivity (~1 %) and misalignment (up to 0.04) remain for calibration to estimate; no "
       "truth rows"},
      {meta_key::kTruthFields, "none (no truth rows)"},
      {meta_key::kLicence, "BSD 2-clause, (c) 2014 Alberto Pretto (github.com/Kyle-ak/imu_tk)"},
  };
  return d;
}

}  // namespace jt::rec::imp
