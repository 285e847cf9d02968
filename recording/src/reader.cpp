#include "jumptrack/recording/reader.hpp"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <set>
#include <system_error>

#include "jumptrack/recording/packed.hpp"
#include "sqlite_util.hpp"

namespace jt::rec {

using detail::column_real;
using detail::Db;
using detail::Stmt;

namespace {

std::string version_range() {
  return kOldestReadableFormatVersion == kFormatVersion
             ? std::to_string(kFormatVersion)
             : std::to_string(kOldestReadableFormatVersion) + ".." + std::to_string(kFormatVersion);
}

std::string text_of(sqlite3_stmt* s, int col) {
  const unsigned char* t = sqlite3_column_text(s, col);
  if (t == nullptr) return {};
  return std::string(reinterpret_cast<const char*>(t),
                     static_cast<std::size_t>(sqlite3_column_bytes(s, col)));
}

std::string all_table_names() {
  std::vector<std::string> names;
  for (Table t : kAllTables) names.emplace_back(table_name(t));
  return detail::join(names);
}

void read_estimate_columns(sqlite3_stmt* s, EstimateRow& row) {
  row.time_ns = sqlite3_column_int64(s, 0);
  int c = 1;
  for (double& v : row.state) v = column_real(s, c++);
  for (double& v : row.var) v = column_real(s, c++);
  row.zero_velocity = sqlite3_column_int64(s, c++) != 0;
  row.status = static_cast<std::uint32_t>(sqlite3_column_int64(s, c));
}

/// A blob column's bytes, or nullptr when it holds fewer than `bytes`.
const unsigned char* blob_of(sqlite3_stmt* s, int col, std::size_t bytes) {
  const void* p = sqlite3_column_blob(s, col);
  if (static_cast<std::size_t>(sqlite3_column_bytes(s, col)) < bytes) return nullptr;
  return static_cast<const unsigned char*>(p);
}

float f32_at(const unsigned char* p, std::size_t index) {
  float v = 0.0f;
  std::memcpy(&v, p + 4 * index, 4);
  return v;
}

std::uint16_t u16_at(const unsigned char* p, std::size_t index) {
  std::uint16_t v = 0;
  std::memcpy(&v, p + 2 * index, 2);
  return v;
}

std::uint32_t u32_at(const unsigned char* p, std::size_t index) {
  std::uint32_t v = 0;
  std::memcpy(&v, p + 4 * index, 4);
  return v;
}

/// Decodes one block row of a packed table (columns in schema order) and calls `fn` per sample.
/// False: the row is malformed (`why` says how); `stopped`: fn returned false.
bool decode_block(sqlite3_stmt* st, const std::function<bool(const EstimateRow&, std::int64_t)>& fn,
                  std::string& why, bool& stopped) {
  using namespace packed;
  const std::int64_t t0_ns = sqlite3_column_int64(st, 0);
  const std::int64_t n64 = sqlite3_column_int64(st, 2);
  const std::int64_t segment_id = sqlite3_column_int64(st, 3);
  if (n64 < 1 || n64 > kMaxSamples) {
    why = "block at time_ns " + std::to_string(t0_ns) + " has samples " + std::to_string(n64) +
          " (expected 1.." + std::to_string(kMaxSamples) + ")";
    return false;
  }
  const int n = static_cast<int>(n64);
  const auto un = static_cast<std::size_t>(n);
  // The key samples' indices: ascending, from 0 to n - 1.
  const int keys = sqlite3_column_bytes(st, 4) / 2;
  const unsigned char* key_blob = blob_of(st, 4, static_cast<std::size_t>(keys) * 2);
  bool keys_ok = keys >= 1 && key_blob != nullptr && u16_at(key_blob, 0) == 0 &&
                 u16_at(key_blob, static_cast<std::size_t>(keys - 1)) == n - 1;
  for (int k = 1; keys_ok && k < keys; ++k) {
    keys_ok = u16_at(key_blob, static_cast<std::size_t>(k)) >
              u16_at(key_blob, static_cast<std::size_t>(k - 1));
  }
  if (!keys_ok) {
    why = "block at time_ns " + std::to_string(t0_ns) + " of " + std::to_string(n) +
          " samples has key indices that do not ascend from 0 to " + std::to_string(n - 1);
    return false;
  }
  const unsigned char* off = blob_of(st, 5, un * 4);
  const unsigned char* flags = blob_of(st, 6, un * 2);
  const unsigned char* fast = blob_of(st, 7, un * kFastCount * 4);
  const unsigned char* slow =
      blob_of(st, 8, static_cast<std::size_t>(keys) * static_cast<std::size_t>(kSlowCount) * 4);
  if (off == nullptr || flags == nullptr || fast == nullptr || slow == nullptr) {
    why = "block at time_ns " + std::to_string(t0_ns) + " of " + std::to_string(n) +
          " samples has a blob shorter than its samples need (offset_ns: 4 bytes per sample, "
          "flags: 2, fast: " +
          std::to_string(kFastCount * 4) + ", slow: " + std::to_string(kSlowCount * 4) +
          " per key sample)";
    return false;
  }
  EstimateRow row;
  int key = 0;  // the last key sample at or before i
  for (int i = 0; i < n; ++i) {
    const auto ui = static_cast<std::size_t>(i);
    row.time_ns = t0_ns + static_cast<std::int64_t>(u32_at(off, ui));
    const std::uint16_t f = u16_at(flags, ui);
    row.zero_velocity = (f & kZeroVelocityBit) != 0;
    row.status = f & kStatusMask;
    for (int j = 0; j < kFastCount; ++j) {
      row.state[kFastStates[j]] =
          static_cast<double>(f32_at(fast, ui * kFastCount + static_cast<std::size_t>(j)));
    }
    // Slow values: linear between the key samples around i.
    if (key + 1 < keys && i >= u16_at(key_blob, static_cast<std::size_t>(key + 1))) ++key;
    const int i0 = u16_at(key_blob, static_cast<std::size_t>(key));
    const int i1 = key + 1 < keys ? u16_at(key_blob, static_cast<std::size_t>(key + 1)) : i0;
    const double w = i1 > i0 ? static_cast<double>(i - i0) / static_cast<double>(i1 - i0) : 0.0;
    const std::size_t k0 = static_cast<std::size_t>(key) * kSlowCount;
    const std::size_t k1 = static_cast<std::size_t>(i1 > i0 ? key + 1 : key) * kSlowCount;
    auto slow_value = [&](std::size_t j) {
      const double a = static_cast<double>(f32_at(slow, k0 + j));
      if (w == 0.0) return a;
      const double b = static_cast<double>(f32_at(slow, k1 + j));
      return a + w * (b - a);
    };
    std::size_t j = 0;
    for (int s = 0; s < jt::state::kSize; ++s) {
      if (!is_fast(s)) row.state[s] = slow_value(j++);
    }
    for (double& v : row.var) v = slow_value(j++);
    if (!fn(row, segment_id)) {
      stopped = true;
      return true;
    }
  }
  return true;
}

Status not_open(const char* what) {
  return Status::failure(std::string("RecordingReader::") + what +
                         ": no recording is open (call open(path) first and check its Status)");
}

}  // namespace

struct RecordingReader::Impl {
  Db db;
  std::string path;
  int version = 0;

  /// Runs SELECT <columns of t> FROM t in time order and calls `row` for each result row.
  Status query(Table t, const std::function<bool(sqlite3_stmt*)>& row) const {
    if (version < first_format_version(t))
      return Status::success();  // an older file: no such table
    const std::string name = table_name(t);
    const std::string sql = "SELECT " + detail::join(detail::column_names(t), ", ") + " FROM " +
                            name +
                            (t == Table::kMeta ? " ORDER BY key" : " ORDER BY time_ns, rowid");
    auto st = detail::prepare(db.get(), sql, path + ": reading table " + name);
    if (!st.ok()) return st;
    for (;;) {
      const int rc = sqlite3_step(st.value().get());
      if (rc == SQLITE_DONE) return Status::success();
      if (rc != SQLITE_ROW) {
        return Status::failure(path + ": reading table " + name + ": " +
                               detail::sqlite_error(db.get(), rc));
      }
      if (!row(st.value().get())) return Status::success();
    }
  }

  /// Decodes the blocks of a packed table in time order.
  Status query_packed(Table t,
                      const std::function<bool(const EstimateRow&, std::int64_t)>& fn) const;

  Status validate_tables() const {
    for (Table t : kAllTables) {
      if (version < first_format_version(t)) continue;
      auto st = detail::prepare(db.get(), "SELECT name FROM pragma_table_info(?1)",
                                path + ": checking table " + table_name(t));
      if (!st.ok()) return st;
      sqlite3_bind_text(st.value().get(), 1, table_name(t), -1, SQLITE_STATIC);
      std::set<std::string> found;
      std::vector<std::string> found_ordered;
      while (sqlite3_step(st.value().get()) == SQLITE_ROW) {
        found.insert(text_of(st.value().get(), 0));
        found_ordered.push_back(text_of(st.value().get(), 0));
      }
      if (found.empty()) {
        return Status::failure(path + ": table " + table_name(t) + " is missing (format_version " +
                               std::to_string(version) + " has tables " + all_table_names() +
                               "): the file is damaged or was not written by jumptrack");
      }
      std::vector<std::string> missing;
      for (const Column& c : columns(t)) {
        if (found.count(c.name) == 0) missing.push_back(c.name);
      }
      if (!missing.empty()) {
        return Status::failure(path + ": table " + table_name(t) + " has no column " +
                               detail::join(missing) + " (format_version " +
                               std::to_string(version) +
                               " expects: " + detail::join(detail::column_names(t)) +
                               "; found: " + detail::join(found_ordered) +
                               "): the file is damaged or was written by an incompatible build");
      }
    }
    return Status::success();
  }
};

namespace detail {
sqlite3* Access::db(const RecordingReader& reader) {
  return reader.impl_ ? reader.impl_->db.get() : nullptr;
}
}  // namespace detail

RecordingReader::RecordingReader() : impl_(std::make_unique<Impl>()) {}
RecordingReader::~RecordingReader() = default;
RecordingReader::RecordingReader(RecordingReader&&) noexcept = default;
RecordingReader& RecordingReader::operator=(RecordingReader&&) noexcept = default;

bool RecordingReader::is_open() const { return impl_ && impl_->db != nullptr; }

const std::string& RecordingReader::path() const {
  static const std::string kNone;
  return impl_ ? impl_->path : kNone;
}

int RecordingReader::format_version() const { return is_open() ? impl_->version : 0; }

bool RecordingReader::has_table(Table table) const {
  return is_open() && impl_->version >= first_format_version(table);
}

void RecordingReader::close() {
  if (impl_) {
    impl_->db.reset();
    impl_->version = 0;
  }
}

Status RecordingReader::open(const std::string& path) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  close();
  Impl& r = *impl_;
  r.path = path;

  std::error_code ec;
  const auto st = std::filesystem::status(path, ec);
  if (!std::filesystem::exists(st)) {
    if (ec && ec != std::errc::no_such_file_or_directory) {
      return Status::failure("cannot open " + path + ": " + ec.message());
    }
    return Status::failure("no such file: " + path);
  }
  if (std::filesystem::is_directory(st)) {
    return Status::failure(path + " is a directory, not a recording: give the recording file");
  }

  sqlite3* raw = nullptr;
  detail::configure_sqlite();
  int rc = sqlite3_open_v2(path.c_str(), &raw, SQLITE_OPEN_READONLY | SQLITE_OPEN_NOMUTEX, nullptr);
  r.db.reset(raw);
  if (rc != SQLITE_OK) {
    const std::string why = detail::sqlite_error(raw, rc);
    r.db.reset();
    return Status::failure("cannot open " + path + " for reading: " + why +
                           " (check the file's permissions)");
  }
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, 2000);

  auto fail = [&](std::string m) {
    r.db.reset();
    return Status::failure(std::move(m));
  };

  // The first read of the file tells SQLite files from other files.
  std::vector<std::string> tables;
  {
    auto q = detail::prepare(raw, "SELECT name FROM sqlite_master WHERE type = 'table'",
                             path + ": listing tables");
    if (!q.ok()) {
      return fail(path + " is not a jumptrack recording (not a SQLite database: " +
                  detail::sqlite_error(raw, sqlite3_errcode(raw)) +
                  "): give a .db file written by jumptrack (record, simulate or import)");
    }
    while ((rc = sqlite3_step(q.value().get())) == SQLITE_ROW)
      tables.push_back(text_of(q.value().get(), 0));
    if (rc != SQLITE_DONE) {
      return fail(path + " is not a jumptrack recording (not a SQLite database: " +
                  detail::sqlite_error(raw, rc) +
                  "): give a .db file written by jumptrack (record, simulate or import)");
    }
  }
  bool has_meta = false;
  for (const std::string& t : tables) has_meta = has_meta || t == "meta";
  if (!has_meta) {
    return fail(path +
                " is not a jumptrack recording (no meta.format_version): it is an SQLite "
                "database without a meta table (tables found: " +
                (tables.empty() ? std::string("none") : detail::join(tables)) +
                "); give a file written by jumptrack (record, simulate or import)");
  }

  std::string version_text;
  {
    auto q = detail::prepare(raw, "SELECT value FROM meta WHERE key = 'format_version'",
                             path + " is not a jumptrack recording (no meta.format_version)");
    if (!q.ok()) {
      return fail(q.message() + ": its meta table lacks the key/value columns");
    }
    rc = sqlite3_step(q.value().get());
    if (rc != SQLITE_ROW) {
      return fail(path +
                  " is not a jumptrack recording (no meta.format_version): table meta has no "
                  "row with key 'format_version'" +
                  (rc == SQLITE_DONE ? std::string() : ": " + detail::sqlite_error(raw, rc)));
    }
    version_text = text_of(q.value().get(), 0);
  }
  std::int64_t version = 0;
  if (!detail::parse_int64(version_text, version)) {
    return fail(path + ": meta.format_version is '" + version_text +
                "', expected an integer (supported: " + version_range() +
                "): the file is damaged or was not written by jumptrack");
  }
  if (version > kFormatVersion || version < kOldestReadableFormatVersion) {
    return fail(path + " has recording format_version " + std::to_string(version) +
                ", but this build supports format_version " + version_range() + " only: " +
                (version > kFormatVersion ? "use a newer jumptrack build to read it"
                                          : "convert it with an older jumptrack build"));
  }
  r.version = static_cast<int>(version);
  if (auto s = r.validate_tables(); !s.ok()) return fail(s.message());
  return Status::success();
}

Result<MetaMap> RecordingReader::read_meta() const {
  if (!is_open()) return not_open("read_meta");
  MetaMap meta;
  Status s = impl_->query(Table::kMeta, [&](sqlite3_stmt* st) {
    meta.emplace(text_of(st, 0), text_of(st, 1));
    return true;
  });
  if (!s.ok()) return s;
  return meta;
}

Result<std::string> RecordingReader::get_meta(std::string_view key) const {
  if (!is_open()) return not_open("get_meta");
  auto q = detail::prepare(impl_->db.get(), "SELECT value FROM meta WHERE key = ?1",
                           impl_->path + ": reading meta");
  if (!q.ok()) return Status(q);
  sqlite3_bind_text(q.value().get(), 1, key.data(), static_cast<int>(key.size()), SQLITE_STATIC);
  const int rc = sqlite3_step(q.value().get());
  if (rc == SQLITE_ROW) return text_of(q.value().get(), 0);
  if (rc != SQLITE_DONE) {
    return Status::failure(impl_->path + ": reading meta key '" + std::string(key) +
                           "': " + detail::sqlite_error(impl_->db.get(), rc));
  }
  std::vector<std::string> keys;
  auto all = read_meta();
  if (all.ok()) {
    for (const auto& kv : all.value()) keys.push_back(kv.first);
  }
  return Status::failure(impl_->path + " has no meta key '" + std::string(key) +
                         "' (keys present: " + detail::join(keys) + ")");
}

Result<double> RecordingReader::get_meta_double(std::string_view key) const {
  auto text = get_meta(key);
  if (!text.ok()) return Status(text);
  double v = 0.0;
  if (!detail::parse_double(text.value(), v)) {
    return Status::failure(impl_->path + ": meta." + std::string(key) + " is '" + text.value() +
                           "', expected a number");
  }
  return v;
}

Result<std::int64_t> RecordingReader::get_meta_int(std::string_view key) const {
  auto text = get_meta(key);
  if (!text.ok()) return Status(text);
  std::int64_t v = 0;
  if (!detail::parse_int64(text.value(), v)) {
    return Status::failure(impl_->path + ": meta." + std::string(key) + " is '" + text.value() +
                           "', expected an integer");
  }
  return v;
}

Result<jt::SensorErrors> RecordingReader::true_sensor_errors() const {
  jt::SensorErrors e;
  double* groups[] = {e.bias_accel_mps2, e.scale_accel, e.bias_rate_radps, e.scale_rate,
                      e.misalignment_accel_rad};
  const auto& keys = sensor_error_meta_keys();
  std::size_t k = 0;
  for (double* g : groups) {
    for (int axis = 0; axis < 3; ++axis) {
      auto v = get_meta_double(keys[k++]);
      if (!v.ok()) {
        return Status::failure(v.message() +
                               " (true sensor errors are known only for simulated recordings)");
      }
      g[axis] = v.value();
    }
  }
  return e;
}

Result<std::int64_t> RecordingReader::count_rows(Table table) const {
  if (!is_open()) return not_open("count_rows");
  if (!has_table(table)) return static_cast<std::int64_t>(0);
  const std::string name = table_name(table);
  // estimate / smoothed: their rows in either store (the packed table's samples)
  const Table packed = packed_table(table);
  const std::string sql = packed != table && has_table(packed)
                              ? "SELECT (SELECT count(*) FROM " + name +
                                    ") + (SELECT coalesce(sum(samples), 0) FROM " +
                                    table_name(packed) + ")"
                              : "SELECT count(*) FROM " + name;
  auto q = detail::prepare(impl_->db.get(), sql, impl_->path + ": counting rows of " + name);
  if (!q.ok()) return Status(q);
  const int rc = sqlite3_step(q.value().get());
  if (rc != SQLITE_ROW) {
    return Status::failure(impl_->path + ": counting rows of " + name + ": " +
                           detail::sqlite_error(impl_->db.get(), rc));
  }
  return static_cast<std::int64_t>(sqlite3_column_int64(q.value().get(), 0));
}

Result<std::pair<std::int64_t, std::int64_t>> RecordingReader::time_range(Table table) const {
  if (!is_open()) return not_open("time_range");
  using Range = std::pair<std::int64_t, std::int64_t>;
  if (!has_table(table) || table == Table::kMeta) return Range{0, -1};
  const std::string name = table_name(table);
  auto q = detail::prepare(impl_->db.get(),
                           "SELECT min(time_ns), max(time_ns), count(*) > 0 FROM " + name,
                           impl_->path + ": time range of " + name);
  if (!q.ok()) return Status(q);
  const int rc = sqlite3_step(q.value().get());
  if (rc != SQLITE_ROW) {
    return Status::failure(impl_->path + ": time range of " + name + ": " +
                           detail::sqlite_error(impl_->db.get(), rc));
  }
  if (sqlite3_column_int(q.value().get(), 2) == 0) return Range{0, -1};
  return Range{sqlite3_column_int64(q.value().get(), 0), sqlite3_column_int64(q.value().get(), 1)};
}

Status RecordingReader::check_imu_not_empty() const {
  auto n = count_rows(Table::kImu);
  if (!n.ok()) return n;
  if (n.value() == 0) {
    return Status::failure(impl_->path +
                           " has no IMU samples (table imu is empty): nothing to process; "
                           "record, simulate or import IMU data first");
  }
  return Status::success();
}

Status RecordingReader::for_each_imu(const std::function<bool(const jt::ImuSample&)>& fn) const {
  if (!is_open()) return not_open("for_each_imu");
  jt::ImuSample s;
  return impl_->query(Table::kImu, [&](sqlite3_stmt* st) {
    s.time_ns = sqlite3_column_int64(st, 0);
    for (int i = 0; i < 3; ++i) s.accel_sensor_mps2[i] = static_cast<float>(column_real(st, 1 + i));
    for (int i = 0; i < 3; ++i) s.rate_sensor_radps[i] = static_cast<float>(column_real(st, 4 + i));
    s.has_temperature = sqlite3_column_type(st, 7) != SQLITE_NULL;
    s.temperature_c = s.has_temperature ? static_cast<float>(sqlite3_column_double(st, 7)) : 0.0f;
    s.flags = static_cast<std::uint32_t>(sqlite3_column_int64(st, 8));
    return fn(s);
  });
}

Status RecordingReader::for_each_truth(
    const std::function<bool(const jt::TruthSample&)>& fn) const {
  if (!is_open()) return not_open("for_each_truth");
  jt::TruthSample t;
  return impl_->query(Table::kTruth, [&](sqlite3_stmt* st) {
    t.time_ns = sqlite3_column_int64(st, 0);
    int c = 1;
    for (double& v : t.quat) v = column_real(st, c++);
    for (double& v : t.pos_global_m) v = column_real(st, c++);
    for (double& v : t.vel_global_mps) v = column_real(st, c++);
    for (double& v : t.accel_global_mps2) v = column_real(st, c++);
    for (double& v : t.rate_sensor_radps) v = column_real(st, c++);
    t.at_rest = sqlite3_column_int64(st, c) != 0;
    return fn(t);
  });
}

Status RecordingReader::Impl::query_packed(
    Table t, const std::function<bool(const EstimateRow&, std::int64_t)>& fn) const {
  bool stopped = false;
  std::string why;
  Status s = query(t, [&](sqlite3_stmt* st) {
    if (!decode_block(st, fn, why, stopped)) return false;
    return !stopped;
  });
  if (!s.ok()) return s;
  if (!why.empty()) {
    return Status::failure(path + ": table " + table_name(t) + ": " + why +
                           ": the file is damaged or was written by an incompatible build");
  }
  return Status::success();
}

Status RecordingReader::for_each_estimate(const std::function<bool(const EstimateRow&)>& fn) const {
  if (!is_open()) return not_open("for_each_estimate");
  EstimateRow row;
  bool go_on = true;
  Status s = impl_->query(Table::kEstimate, [&](sqlite3_stmt* st) {
    read_estimate_columns(st, row);
    return go_on = fn(row);
  });
  if (!s.ok() || !go_on) return s;
  // A file holds its estimates in one of the two tables (the writer's estimate_detail).
  return impl_->query_packed(Table::kEstimatePacked,
                             [&](const EstimateRow& r, std::int64_t) { return fn(r); });
}

Status RecordingReader::for_each_smoothed(const std::function<bool(const SmoothedRow&)>& fn) const {
  if (!is_open()) return not_open("for_each_smoothed");
  SmoothedRow row;
  bool go_on = true;
  Status s = impl_->query(Table::kSmoothed, [&](sqlite3_stmt* st) {
    read_estimate_columns(st, row.row);
    row.segment_id = sqlite3_column_int64(st, 2 * jt::state::kSize + 3);
    return go_on = fn(row);
  });
  if (!s.ok() || !go_on) return s;
  return impl_->query_packed(Table::kSmoothedPacked, [&](const EstimateRow& r, std::int64_t id) {
    row.row = r;
    row.segment_id = id;
    return fn(row);
  });
}

Status RecordingReader::for_each_event(const std::function<bool(const Event&)>& fn) const {
  if (!is_open()) return not_open("for_each_event");
  Event e;
  return impl_->query(Table::kEvent, [&](sqlite3_stmt* st) {
    e.time_ns = sqlite3_column_int64(st, 0);
    e.kind = text_of(st, 1);
    e.text = text_of(st, 2);
    return fn(e);
  });
}

Status RecordingReader::for_each_segment(const std::function<bool(const SegmentRow&)>& fn) const {
  if (!is_open()) return not_open("for_each_segment");
  SegmentRow g;
  return impl_->query(Table::kSegment, [&](sqlite3_stmt* st) {
    int c = 0;
    for (std::int64_t* v :
         {&g.start_ns, &g.end_ns, &g.segment_id, &g.samples, &g.moving_start_ns, &g.moving_end_ns})
      *v = sqlite3_column_int64(st, c++);
    g.duration_s = column_real(st, c++);
    g.moving_duration_s = column_real(st, c++);
    for (double& v : g.displacement_global_m) v = column_real(st, c++);
    for (double& v : g.sigma_displacement_global_m) v = column_real(st, c++);
    for (double* v :
         {&g.displacement_m, &g.sigma_displacement_m, &g.peak_height_m, &g.sigma_peak_height_m})
      *v = column_real(st, c++);
    g.peak_time_ns = sqlite3_column_int64(st, c++);
    g.smoothed = sqlite3_column_int64(st, c++) != 0;
    g.truncated = sqlite3_column_int64(st, c) != 0;
    return fn(g);
  });
}

Status RecordingReader::for_each_jump(Table table,
                                      const std::function<bool(const JumpRow&)>& fn) const {
  if (!is_open()) return not_open("for_each_jump");
  if (table != Table::kJump && table != Table::kTruthJump)
    return Status::failure("for_each_jump: table must be jump or truth_jump");
  JumpRow j;
  return impl_->query(table, [&](sqlite3_stmt* st) {
    int c = 0;
    for (std::int64_t* v :
         {&j.takeoff_ns, &j.landing_ns, &j.start_ns, &j.lowest_ns, &j.end_ns, &j.jump_id})
      *v = sqlite3_column_int64(st, c++);
    j.kind = text_of(st, c++);
    for (const JumpMetric& m : jump_metrics()) {
      j.*m.value = column_real(st, c++);
      j.*m.sigma = column_real(st, c++);
    }
    j.landing_saturated = sqlite3_column_int64(st, c++) != 0;
    j.smoothed = sqlite3_column_int64(st, c) != 0;
    return fn(j);
  });
}

namespace {
template <class T, class ForEach>
Result<std::vector<T>> collect(const RecordingReader& r, Table t, ForEach for_each) {
  std::vector<T> rows;
  if (r.is_open()) {
    auto n = r.count_rows(t);
    if (n.ok()) rows.reserve(static_cast<std::size_t>(n.value()));
  }
  Status s = for_each([&](const T& v) {
    rows.push_back(v);
    return true;
  });
  if (!s.ok()) return s;
  return rows;
}
}  // namespace

Result<std::vector<jt::ImuSample>> RecordingReader::read_imu() const {
  return collect<jt::ImuSample>(*this, Table::kImu,
                                [this](const auto& f) { return for_each_imu(f); });
}
Result<std::vector<jt::TruthSample>> RecordingReader::read_truth() const {
  return collect<jt::TruthSample>(*this, Table::kTruth,
                                  [this](const auto& f) { return for_each_truth(f); });
}
Result<std::vector<EstimateRow>> RecordingReader::read_estimates() const {
  return collect<EstimateRow>(*this, Table::kEstimate,
                              [this](const auto& f) { return for_each_estimate(f); });
}
Result<std::vector<SmoothedRow>> RecordingReader::read_smoothed() const {
  return collect<SmoothedRow>(*this, Table::kSmoothed,
                              [this](const auto& f) { return for_each_smoothed(f); });
}
Result<std::vector<Event>> RecordingReader::read_events() const {
  return collect<Event>(*this, Table::kEvent, [this](const auto& f) { return for_each_event(f); });
}
Result<std::vector<JumpRow>> RecordingReader::read_jumps(Table table) const {
  return collect<JumpRow>(*this, table,
                          [this, table](const auto& f) { return for_each_jump(table, f); });
}
Result<std::vector<SegmentRow>> RecordingReader::read_segments() const {
  return collect<SegmentRow>(*this, Table::kSegment,
                             [this](const auto& f) { return for_each_segment(f); });
}

}  // namespace jt::rec
