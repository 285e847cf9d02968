// Generic CSV whose header names carry the units (docs/import.md#csv): our own
// `jumptrack export --csv` imu.csv, the NCSU six-face clips, anything written the same way.
//   time:   time_ns | timestamp_ns (integer ns) | t_s (seconds); the first present in this
//           order is used, the others are ignored as redundant
//   accel:  {accel,acc}_{x,y,z}_{mps2,g}          (g = 9.80665 m/s^2)
//   gyro:   {rate,gyro,gyr}_{x,y,z}_{radps,dps}
//   also:   temperature_c, flags (our export's columns)
//   ignored (noted in meta): dvel_*, dtheta_* (integrated increments), mag_* (magnetometer)
//   anything else, or a known quantity with an unknown unit, is an error.
#include <algorithm>
#include <cmath>

#include "import_internal.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/core/constants.hpp"

namespace jt::rec::imp {
namespace {

constexpr double kMinScale = 1e-6, kMaxScale = 1e6;  // counts to SI and back, with room

bool starts_with(const std::string& s, std::string_view p) {
  return s.compare(0, p.size(), p) == 0;
}

struct VectorColumn {
  int col = -1;
  double factor = 1.0;
  std::string unit;
};

}  // namespace

Result<ImportData> parse_csv(const std::vector<std::string>& inputs, const ImportOptions& options) {
  if (auto s = require_one_input(inputs, "csv"); !s.ok()) return s;
  auto csv = CsvTable::load(inputs[0]);
  if (!csv.ok()) return Status(csv);
  auto& t = csv.value();
  // --column SRC=NAME renames; every SRC must be a column of the file
  std::vector<std::string> h = t.header();
  std::string renamed;
  for (const auto& [from, to] : options.csv_column_map) {
    auto it = std::find(h.begin(), h.end(), from);
    if (it == h.end()) {
      std::string have;
      for (const auto& n : t.header()) have += (have.empty() ? "" : ", ") + n;
      return Status::failure(ErrorCode::kBadInput, t.path() + ":1: --column " + from + "=" + to +
                                                       ": the file has no column '" + from +
                                                       "' (its columns: " + have + ")");
    }
    *it = to;
    renamed += (renamed.empty() ? "" : ", ") + from + " as " + to;
  }
  for (const auto& [name, v] :
       {std::pair<const char*, double>{"--accel-scale", options.csv_accel_scale},
        {"--rate-scale", options.csv_rate_scale}})
    if (!(v >= kMinScale && v <= kMaxScale))
      return Status::failure(ErrorCode::kUsage,
                             std::string(name) + " " + number_text(v) + ": expects a factor in " +
                                 number_text(kMinScale) + " .. " + number_text(kMaxScale) +
                                 " (docs/import.md#csv)");

  int col_time_ns = -1, col_timestamp_ns = -1, col_t_s = -1, col_temp = -1, col_flags = -1;
  VectorColumn accel[3], rate[3];
  std::vector<std::string> ignored;
  const std::string kKnown =
      "time_ns | timestamp_ns | t_s; {accel,acc}_{x,y,z}_{mps2,g}; "
      "{rate,gyro,gyr}_{x,y,z}_{radps,dps}; "
      "temperature_c; flags; ignored: dvel_*, dtheta_*, mag_*";
  for (std::size_t ci = 0; ci < h.size(); ++ci) {
    const int c = static_cast<int>(ci);
    const std::string& name = h[ci];
    const std::string at = t.path() + ":1: column " + std::to_string(c + 1) + " '" + name + "'";
    auto take = [&](int& slot) -> Status {
      if (slot >= 0)
        return Status::failure(ErrorCode::kBadInput, at + ": duplicate column (also column " +
                                                         std::to_string(slot + 1) + ")");
      slot = c;
      return Status::success();
    };
    Status s;
    if (name == "time_ns") {
      s = take(col_time_ns);
    } else if (name == "timestamp_ns") {
      s = take(col_timestamp_ns);
    } else if (name == "t_s") {
      s = take(col_t_s);
    } else if (name == "temperature_c") {
      s = take(col_temp);
    } else if (name == "flags") {
      s = take(col_flags);
    } else if (starts_with(name, "dvel_") || starts_with(name, "dtheta_") ||
               starts_with(name, "mag_")) {
      ignored.push_back(name);
    } else {
      // <quantity>_<axis>_<unit>
      const std::size_t u1 = name.find('_');
      const std::size_t u2 = u1 == std::string::npos ? u1 : name.find('_', u1 + 1);
      const std::string q = name.substr(0, u1);
      const bool is_accel = q == "accel" || q == "acc";
      const bool is_rate = q == "rate" || q == "gyro" || q == "gyr";
      const std::string axis = u2 == std::string::npos ? "" : name.substr(u1 + 1, u2 - u1 - 1);
      if (!(is_accel || is_rate) || axis.size() != 1 || axis[0] < 'x' || axis[0] > 'z')
        return Status::failure(ErrorCode::kBadInput, at + ": unknown column; expected: " + kKnown);
      const std::string unit = name.substr(u2 + 1);
      VectorColumn& v = (is_accel ? accel : rate)[axis[0] - 'x'];
      if (is_accel && unit == "mps2") {
        v.factor = 1.0;
      } else if (is_accel && unit == "g") {
        v.factor = kStandardGravity_mps2;
      } else if (is_rate && unit == "radps") {
        v.factor = 1.0;
      } else if (is_rate && unit == "dps") {
        v.factor = kPi / 180.0;
      } else {
        return Status::failure(ErrorCode::kBadInput,
                               at + ": unknown unit '" + unit + "' for " +
                                   (is_accel ? "an accelerometer column: expected mps2 or g"
                                             : "a gyroscope column: expected radps or dps"));
      }
      v.unit = unit;
      v.factor *= is_accel ? options.csv_accel_scale : options.csv_rate_scale;
      s = take(v.col);
    }
    if (!s.ok()) return Status(s);
  }

  const int col_t = col_time_ns >= 0        ? col_time_ns
                    : col_timestamp_ns >= 0 ? col_timestamp_ns
                                            : col_t_s;
  if (col_t < 0)
    return Status::failure(
        ErrorCode::kBadInput,
        t.path() + ":1: missing time column: expected time_ns, timestamp_ns or t_s");
  const bool time_is_ns = col_t != col_t_s;
  for (int i = 0; i < 3; ++i) {
    const char axis[2] = {static_cast<char>('x' + i), '\0'};
    if (accel[i].col < 0)
      return Status::failure(ErrorCode::kBadInput,
                             t.path() + ":1: missing accelerometer column for axis " + axis +
                                 ": expected accel_" + axis + "_mps2 or acc_" + axis +
                                 "_g (or acc_/accel_ with mps2 or g)");
    if (rate[i].col < 0)
      return Status::failure(ErrorCode::kBadInput,
                             t.path() + ":1: missing gyroscope column for axis " + axis +
                                 ": expected rate_" + axis + "_radps or gyro_" + axis +
                                 "_dps (or rate_/gyro_/gyr_ with radps or dps)");
  }

  ImportData d;
  TimeOrder order(true);  // repeated timestamps allowed (an exported x-io import has them)
  std::int64_t nan_cells = 0;
  for (;;) {
    auto more = t.next();
    if (!more.ok()) return Status(more);
    if (!more.value()) break;
    jt::ImuSample s;
    if (time_is_ns) {
      auto ts = t.integer(col_t);
      if (!ts.ok()) return Status(ts);
      if (auto st = check_time_ns(t, col_t, ts.value()); !st.ok()) return st;
      s.time_ns = ts.value();
    } else {
      auto ts = t.number(col_t);
      if (!ts.ok()) return Status(ts);
      auto t_ns = time_from_seconds(t, col_t, ts.value());
      if (!t_ns.ok()) return Status(t_ns);
      s.time_ns = t_ns.value();
    }
    if (auto st = order.check(t, col_t, s.time_ns); !st.ok()) return st;
    for (int i = 0; i < 3; ++i) {
      // Empty = NaN, as our export writes NULL: the filter rejects such samples itself.
      auto a = t.number_or_nan(accel[i].col, true);
      auto g = t.number_or_nan(rate[i].col, true);
      if (!a.ok()) return Status(a);
      if (!g.ok()) return Status(g);
      nan_cells += (std::isnan(a.value()) ? 1 : 0) + (std::isnan(g.value()) ? 1 : 0);
      const double a_si = a.value() * accel[i].factor, g_si = g.value() * rate[i].factor;
      if (auto st = check_bound(t, accel[i].col, a_si, kAccelBound); !st.ok()) return st;
      if (auto st = check_bound(t, rate[i].col, g_si, kRateBound); !st.ok()) return st;
      s.accel_sensor_mps2[i] = static_cast<float>(a_si);
      s.rate_sensor_radps[i] = static_cast<float>(g_si);
    }
    if (col_temp >= 0) {
      auto temp = t.number_or_nan(col_temp, true);
      if (!temp.ok()) return Status(temp);
      if (auto st = check_bound(t, col_temp, temp.value(), kTemperatureBound); !st.ok()) return st;
      s.has_temperature = !std::isnan(temp.value());
      s.temperature_c = s.has_temperature ? static_cast<float>(temp.value()) : 0.0f;
    }
    if (col_flags >= 0) {
      auto f = t.integer(col_flags);
      if (!f.ok()) return Status(f);
      if (f.value() < 0 || f.value() > 0xFFFFFFFFLL)
        return Status::failure(ErrorCode::kBadInput,
                               t.where(col_flags) + "expected a 32-bit unsigned flag word, found " +
                                   std::to_string(f.value()));
      s.flags = static_cast<std::uint32_t>(f.value());
    }
    d.imu.push_back(s);
  }

  std::string units = std::string(h[static_cast<std::size_t>(col_t)]) +
                      (time_is_ns ? " -> time_ns" : " s -> time_ns (round to ns)");
  for (int i = 0; i < 3; ++i)
    units += "; " + h[static_cast<std::size_t>(accel[i].col)] +
             (accel[i].unit == "g" ? " x 9.80665 -> accel_mps2" : " -> accel_mps2");
  for (int i = 0; i < 3; ++i)
    units += "; " + h[static_cast<std::size_t>(rate[i].col)] +
             (rate[i].unit == "dps" ? " x pi/180 -> rate_radps" : " -> rate_radps");
  if (options.csv_accel_scale != 1.0)
    units += "; accel x " + number_text(options.csv_accel_scale) + " (--accel-scale)";
  if (options.csv_rate_scale != 1.0)
    units += "; rate x " + number_text(options.csv_rate_scale) + " (--rate-scale)";
  if (!renamed.empty()) units += "; columns read " + renamed + " (--column)";
  units += "; axes and signs as in the file (expected: sensor frame, axis up reads +g)";
  std::string notes;
  for (int c : {col_time_ns, col_timestamp_ns, col_t_s})
    if (c >= 0 && c != col_t)
      notes += (notes.empty() ? "" : "; ") + h[static_cast<std::size_t>(c)] +
               " ignored (redundant with " + h[static_cast<std::size_t>(col_t)] + ")";
  if (!ignored.empty()) {
    std::string list;
    for (const auto& n : ignored) list += (list.empty() ? "" : ", ") + n;
    notes += (notes.empty() ? "" : "; ") + ("ignored columns (not used by the filter): " + list);
  }
  if (nan_cells > 0)
    notes += (notes.empty() ? "" : "; ") + std::to_string(nan_cells) +
             " empty/nan IMU cells read as NaN";

  // A generic file has no nominal rate: estimate it from the median step.
  const ImportSummary sum = summarize_import(d);
  const double rate_hz = sum.dt_median_s > 0.0 ? std::round(10.0 / sum.dt_median_s) / 10.0 : 0.0;
  d.meta = {
      {meta_key::kDataset, "csv"},         {meta_key::kTrial, file_stem(inputs[0])},
      {meta_key::kSensorModel, "unknown"}, {meta_key::kNominalRateHz, number_text(rate_hz)},
      {meta_key::kImportUnits, units},
  };
  notes += (notes.empty() ? "" : "; ") + std::string(
                                             "nominal_rate_hz estimated from the median dt; "
                                             "dataset and sensor_model: set with --meta");
  d.meta.emplace_back(meta_key::kImportNotes, notes);
  d.meta.emplace_back(meta_key::kTruthFields, "none (no truth rows)");
  return d;
}

}  // namespace jt::rec::imp
