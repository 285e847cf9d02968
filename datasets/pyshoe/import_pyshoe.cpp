// PyShoe VICON trials (shared/data/pyshoe_vicon_foot): IMU already in SI and our sign
// convention; the Vicon foot position at every sample goes to truth unchanged (its frame is
// left-handed: eval mirrors the estimate, the data stay as published).
#include "import_internal.hpp"
#include "jumptrack/recording/schema.hpp"

namespace jt::rec::imp {

Result<ImportData> parse_pyshoe(const std::vector<std::string>& inputs, const ImportOptions& o) {
  if (auto s = require_one_input(inputs, "pyshoe"); !s.ok()) return s;
  const std::vector<std::string> labels = {"shoe", "ared", "amvd", "mbgtd", "vicon"};
  bool label_ok = false;
  for (const auto& l : labels) label_ok = label_ok || l == o.pyshoe_rest_label;
  if (!label_ok)
    return Status::failure(
        ErrorCode::kUsage,
        "unknown PyShoe rest label '" + o.pyshoe_rest_label +
            "': expected shoe, ared, amvd, mbgtd or vicon (the zv_<label>_opt columns)");

  auto csv = CsvTable::load(inputs[0]);
  if (!csv.ok()) return Status(csv);
  enum { kT, kAx, kAy, kAz, kGx, kGy, kGz, kVx, kVy, kVz, kZv0 };
  std::vector<ColumnWant> want = {
      {"t_s"},          {"acc_x_mps2"},   {"acc_y_mps2"}, {"acc_z_mps2"}, {"gyro_x_radps"},
      {"gyro_y_radps"}, {"gyro_z_radps"}, {"vicon_x_m"},  {"vicon_y_m"},  {"vicon_z_m"}};
  for (const auto& l : labels) want.push_back({"zv_" + l + "_opt", false});
  auto col = map_columns(csv.value(), want, "pyshoe");
  if (!col.ok()) return Status(col);
  const auto& c = col.value();
  int rest_col = -1;
  for (std::size_t k = 0; k < labels.size(); ++k)
    if (labels[k] == o.pyshoe_rest_label) rest_col = c[kZv0 + k];

  ImportData d;
  TimeOrder order(false);
  ImuColumns imu;  // SI units already
  imu.time = kT;
  imu.accel_x = kAx;
  imu.rate_x = kGx;
  auto& t = csv.value();
  for (;;) {
    auto more = t.next();
    if (!more.ok()) return Status(more);
    if (!more.value()) break;
    jt::ImuSample s;
    if (auto st = read_imu_row(t, c, imu, order, s); !st.ok()) return st;
    jt::TruthSample truth = unknown_truth(s.time_ns);
    for (int i = 0; i < 3; ++i) {
      auto p = t.number_or_nan(c[kVx + i]);
      if (!p.ok()) return Status(p);
      truth.pos_global_m[i] = p.value();
    }
    if (rest_col >= 0) {
      auto r = t.flag01(rest_col);
      if (!r.ok()) return Status(r);
      truth.at_rest = r.value();
    }
    d.imu.push_back(s);
    d.truth.push_back(truth);
  }

  const std::string rest_name = "zv_" + o.pyshoe_rest_label + "_opt";
  d.meta = {
      {meta_key::kDataset, "pyshoe_vicon_foot"},
      {meta_key::kTrial, file_stem(inputs[0])},
      {meta_key::kSensorModel, "LORD MicroStrain 3DM-GX5-25"},
      {meta_key::kNominalRateHz, "200"},
      {meta_key::kGravity, "9.8029"},  // PyShoe's g (README); the measured |acc| at rest is 9.803
      {meta_key::kImportUnits,
       "none needed: acc_*_mps2 m/s^2 and gyro_*_radps rad/s copied to accel_*_mps2/rate_*_radps "
       "(sensor frame, "
       "axis up reads +g); t_s s -> time_ns (round to ns); vicon_*_m m copied to truth pos_*_m "
       "unchanged"},
      {meta_key::kTruthFields, rest_col >= 0 ? "pos, at_rest" : "pos"},
      {meta_key::kTruthFrame,
       "Vicon, z up, LEFT-HANDED (PyShoe's (x, y, -z) of its z-down navigation frame), not aligned "
       "in heading: "
       "mirror a right-handed estimate (y -> -y) before comparing"},
      {meta_key::kTruthAtRestSource,
       rest_col >= 0
           ? rest_name +
                 " (the dataset's zero-velocity labels at the per-trial optimised threshold)"
           : "none: the file has no " + rest_name + " column (at_rest is 0)"},
      {meta_key::kLicence,
       "MIT (redistributor github.com/mtahakoroglu/gait-driven-inertial-navigation-dataset); data "
       "by Wagstaff, "
       "Peretroukhin, Kelly, IEEE DataPort doi:10.21227/v1z6-9z84 (upstream licence unverified)"},
  };
  return d;
}

}  // namespace jt::rec::imp
