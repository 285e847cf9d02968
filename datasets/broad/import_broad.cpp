// BROAD (shared/data/broad_omc): one trial split into <trial>_partKofN.csv parts, concatenated
// in order. IMU in SI already; truth = OptiTrack orientation (sensor -> ENU, as ours) and
// position, at_rest = not movement. "nan" in the optical columns = no OMC data = NaN truth.
#include <algorithm>
#include <filesystem>
#include <system_error>

#include "import_internal.hpp"
#include "jumptrack/recording/schema.hpp"

namespace jt::rec::imp {
namespace {

struct PartName {
  bool matches = false;
  std::string trial;
  int k = 0, n = 0;
};

/// "<trial>_part<K>of<N>" -> trial, K, N.
PartName part_name(const std::string& path) {
  PartName p;
  const std::string stem = file_stem(path);
  const std::size_t at = stem.rfind("_part");
  if (at == std::string::npos) return p;
  const std::string tail = stem.substr(at + 5);
  const std::size_t of = tail.find("of");
  if (of == std::string::npos || of == 0 || of + 2 >= tail.size()) return p;
  const std::string k = tail.substr(0, of), n = tail.substr(of + 2);
  auto digits = [](const std::string& s) {
    return std::all_of(s.begin(), s.end(), [](char ch) { return ch >= '0' && ch <= '9'; });
  };
  if (!digits(k) || !digits(n) || k.size() > 4 || n.size() > 4) return p;
  p.matches = true;
  p.trial = stem.substr(0, at);
  p.k = std::stoi(k);
  p.n = std::stoi(n);
  return p;
}

/// A directory argument becomes its *_partKofN.csv files, sorted by K.
Result<std::vector<std::string>> expand_inputs(const std::vector<std::string>& inputs) {
  std::vector<std::string> files;
  for (const auto& in : inputs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(in, ec)) {
      files.push_back(in);
      continue;
    }
    std::vector<std::pair<int, std::string>> parts;
    for (const auto& e : std::filesystem::directory_iterator(in, ec)) {
      const std::string p = e.path().string();
      const PartName pn = part_name(p);
      if (e.path().extension() == ".csv" && pn.matches) parts.emplace_back(pn.k, p);
    }
    if (parts.empty())
      return Status::failure(
          ErrorCode::kUsage,
          in + " is a directory without BROAD parts (<trial>_partKofN.csv): give the part files");
    std::sort(parts.begin(), parts.end());
    for (auto& kp : parts) files.push_back(kp.second);
  }
  return files;
}

/// Named parts must be one trial, parts 1..N of N, in order, none missing.
Status check_parts(const std::vector<std::string>& files) {
  const PartName first = part_name(files[0]);
  if (!first.matches) {
    if (files.size() == 1) return Status::success();
    return Status::failure(
        ErrorCode::kUsage,
        "broad: " + files[0] +
            " is not named <trial>_partKofN.csv: cannot check the order of several parts; rename "
            "them as in the dataset or give one file");
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    const PartName p = part_name(files[i]);
    const int want = static_cast<int>(i) + 1;
    if (!p.matches || p.trial != first.trial || p.n != first.n)
      return Status::failure(ErrorCode::kUsage, "broad: " + files[i] + " is not a part of trial " +
                                                    first.trial + " (" + std::to_string(first.n) +
                                                    " parts): give the parts of one trial only");
    if (p.k != want)
      return Status::failure(
          ErrorCode::kUsage,
          "broad: part " + std::to_string(p.k) + "of" + std::to_string(p.n) + " (" + files[i] +
              ") given where part " + std::to_string(want) + "of" + std::to_string(p.n) +
              " was expected: give the parts in order, all of them (or the trial directory)");
  }
  if (static_cast<int>(files.size()) != first.n)
    return Status::failure(ErrorCode::kUsage,
                           "broad: trial " + first.trial + " has " + std::to_string(first.n) +
                               " parts, got " + std::to_string(files.size()) +
                               ": give all of them in order (or the trial directory)");
  return Status::success();
}

}  // namespace

Result<ImportData> parse_broad(const std::vector<std::string>& inputs) {
  if (inputs.empty()) return Status::failure(ErrorCode::kUsage, "broad: no input file given");
  auto files_r = expand_inputs(inputs);
  if (!files_r.ok()) return Status(files_r);
  const auto& files = files_r.value();
  if (auto s = check_parts(files); !s.ok()) return s;

  enum { kT, kGx, kGy, kGz, kAx, kAy, kAz, kMove, kQw, kQx, kQy, kQz, kPx, kPy, kPz };
  const std::vector<ColumnWant> want = {
      {"t_s"},        {"gyr_x_radps"}, {"gyr_y_radps"}, {"gyr_z_radps"}, {"acc_x_mps2"},
      {"acc_y_mps2"}, {"acc_z_mps2"},  {"movement"},    {"opt_qw"},      {"opt_qx"},
      {"opt_qy"},     {"opt_qz"},      {"opt_px_m"},    {"opt_py_m"},    {"opt_pz_m"}};
  ImportData d;
  TimeOrder order(false);  // t_s = i x 3.5 ms: continuous across parts
  ImuColumns imu;          // SI units already
  imu.time = kT;
  imu.accel_x = kAx;
  imu.rate_x = kGx;
  for (const auto& file : files) {
    auto csv = CsvTable::load(file);
    if (!csv.ok()) return Status(csv);
    auto col = map_columns(csv.value(), want, "broad");
    if (!col.ok()) return Status(col);
    const auto& c = col.value();
    auto& t = csv.value();
    for (;;) {
      auto more = t.next();
      if (!more.ok()) return Status(more);
      if (!more.value()) break;
      jt::ImuSample s;
      if (auto st = read_imu_row(t, c, imu, order, s); !st.ok()) return st;
      jt::TruthSample truth = unknown_truth(s.time_ns);
      for (int i = 0; i < 3; ++i) {
        auto p = t.number_or_nan(c[kPx + i]);
        if (!p.ok()) return Status(p);
        truth.pos_global_m[i] = p.value();
      }
      for (int i = 0; i < 4; ++i) {
        auto q = t.number_or_nan(c[kQw + i]);
        if (!q.ok()) return Status(q);
        truth.quat[i] = q.value();
      }
      auto moving = t.flag01(c[kMove]);
      if (!moving.ok()) return Status(moving);
      truth.at_rest = !moving.value();
      d.imu.push_back(s);
      d.truth.push_back(truth);
    }
  }
  const PartName pn = part_name(files[0]);
  std::string names;
  for (const auto& f : files) names += (names.empty() ? "" : "; ") + file_name(f);
  d.meta = {
      {meta_key::kImportFiles, names},
      {meta_key::kDataset, "broad_omc"},
      {meta_key::kTrial, pn.matches ? pn.trial : file_stem(files[0])},
      {meta_key::kSensorModel, "myon aktos-t"},
      {meta_key::kNominalRateHz, "285.7142857142857"},  // 1 / 0.0035 s
      {meta_key::kImportUnits,
       "none needed: acc_*_mps2 m/s^2 and gyr_*_radps rad/s copied (IMU frame, axis up reads +g); "
       "t_s s -> time_ns; "
       "opt_q* copied to truth q_* (sensor -> ENU, scalar first, as ours); opt_p*_m copied to "
       "truth pos_*_m"},
      {meta_key::kTruthFields, "quat, pos, at_rest"},
      {meta_key::kTruthFrame,
       "OptiTrack ENU (z up, right-handed), aligned to the IMU frame by the authors; "
       "position of the marker body (lever arm of a few cm to the IMU unknown)"},
      {meta_key::kTruthAtRestSource,
       "not movement (BROAD's movement flag: 1 = movement phase used by its metrics)"},
      {meta_key::kImportNotes,
       "parts concatenated in order; 'nan' optical samples (no OMC data) are NaN in truth q/pos; "
       "imu_mag not in the "
       "shared files"},
      {meta_key::kLicence,
       "CC BY 4.0; D. Laidig, M. Caruso, A. Cereatti, T. Seel, BROAD, Data 6(7):72, 2021, "
       "doi:10.3390/data6070072"},
  };
  return d;
}

}  // namespace jt::rec::imp
