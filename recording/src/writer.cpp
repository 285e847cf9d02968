#include "jumptrack/recording/writer.hpp"

#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <system_error>

#include "jumptrack/recording/atomic_file.hpp"
#include "jumptrack/recording/packed.hpp"
#include "jumptrack/recording/reader.hpp"
#include "sqlite_util.hpp"

#ifndef JT_SOFTWARE_VERSION
#define JT_SOFTWARE_VERSION "unknown"
#endif

namespace jt::rec {

using detail::bind_real;
using detail::Db;
using detail::Stmt;

namespace {

int index_of(Table t) { return static_cast<int>(t); }

const char* kDefaultUnits =
    "SI units; the column suffix names the unit: _ns nanoseconds (INTEGER), _mps2 m/s^2, "
    "_mps m/s, _m m, _radps rad/s, _rad rad, _c degrees Celsius; var_* columns hold the "
    "diagonal of the covariance P in the squared unit (_m2ps4, _m2ps2, _m2, _rad2ps2); no "
    "suffix = dimensionless (quaternion, scale factors); NULL in a REAL column = NaN/unknown";

const char* kDefaultAxes =
    "imu.accel_*: specific force in the sensor frame (an axis pointing up reads +g); rate_*: "
    "angular rate in the sensor frame; q_w..q_z: Hamilton unit quaternion, scalar first, "
    "rotating sensor-frame vectors into the global frame (v_g = q * v_s * q^-1); global frame "
    "z up; pos/vel/accel in truth and estimate: global frame, accel kinematic (gravity removed)";

const char* synchronous_sql(Synchronous s) {
  switch (s) {
    case Synchronous::kOff:
      return "PRAGMA synchronous=OFF";
    case Synchronous::kNormal:
      return "PRAGMA synchronous=NORMAL";
    case Synchronous::kFull:
      return "PRAGMA synchronous=FULL";
    case Synchronous::kExtra:
      return "PRAGMA synchronous=EXTRA";
  }
  return "PRAGMA synchronous=NORMAL";
}

std::string utc_now_iso8601() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  const std::size_t n = std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return std::string(buf, n);
}

/// What the user can do about an SQLite failure while writing.
std::string write_hint(sqlite3* db, int rc) {
  const int err = db != nullptr ? sqlite3_system_errno(db) : 0;
  // SQLite reports EFBIG as SQLITE_IOERR_WRITE and its saved errno may be a later call's.
  struct rlimit fsize {};
  const bool size_limited =
      ::getrlimit(RLIMIT_FSIZE, &fsize) == 0 && fsize.rlim_cur != RLIM_INFINITY;
  if (err == EFBIG || ((rc & 0xFF) == SQLITE_IOERR && size_limited)) {
    return " (the file is larger than the file size limit allows (ulimit -f): raise the limit or "
           "write less)";
  }
  if (err == ENOSPC || err == EDQUOT) {
    return " (the disk is full: free space or write to another device)";
  }
  switch (rc & 0xFF) {
    case SQLITE_FULL:
      return " (the disk is full: free space or write to another device)";
    case SQLITE_READONLY:
      return " (the file or its directory is read-only: write to a writable directory)";
    case SQLITE_IOERR:
      return " (I/O error: check the storage device and the file system)";
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return " (another process is writing this file: use one writer per recording)";
    case SQLITE_CANTOPEN:
      return " (cannot open: check that the directory exists and is writable)";
    default:
      return "";
  }
}

/// The category of an SQLite failure while writing: the storage refused (kWriteFailed), another
/// writer holds the file (kOutputRefused), anything else kFailed.
ErrorCode write_category(int rc) {
  switch (rc & 0xFF) {
    case SQLITE_FULL:
    case SQLITE_READONLY:
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_PERM:
      return ErrorCode::kWriteFailed;
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
      return ErrorCode::kOutputRefused;
    default:
      return ErrorCode::kFailed;
  }
}

std::string insert_sql(Table t) {
  const auto names = detail::column_names(t);
  std::string sql = std::string(t == Table::kMeta ? "INSERT OR REPLACE INTO " : "INSERT INTO ") +
                    table_name(t) + " (" + detail::join(names, ", ") + ") VALUES (";
  for (std::size_t i = 0; i < names.size(); ++i) {
    sql += (i == 0 ? "?" : ", ?") + std::to_string(i + 1);
  }
  return sql + ")";
}

bool exists(const std::string& p) {
  std::error_code ec;
  return std::filesystem::exists(std::filesystem::symlink_status(p, ec));
}

/// Rows waiting to become one block of a packed table; sized once at open (no heap per row).
struct PackBuffer {
  std::int64_t time_ns = 0;  ///< first sample's
  std::int64_t last_ns = 0;
  std::int64_t segment_id = 0;
  int n = 0;
  std::vector<std::uint32_t> offset_ns;
  std::vector<std::uint16_t> flags;
  std::vector<float> fast, slow, keys;  ///< keys: the slow values of the key samples, at flush
  std::vector<std::uint16_t> key_index;

  void allocate() {
    offset_ns.assign(packed::kMaxSamples, 0);
    flags.assign(packed::kMaxSamples, 0);
    fast.assign(static_cast<std::size_t>(packed::kMaxSamples * packed::kFastCount), 0.0f);
    slow.assign(static_cast<std::size_t>(packed::kMaxSamples * packed::kSlowCount), 0.0f);
    keys.assign(slow.size(), 0.0f);
    key_index.assign(packed::kMaxSamples, 0);
  }

  /// Whether `row` can join this block (same segment, time not going back, offset fits 32 bits).
  bool fits(std::int64_t t_ns, std::int64_t segment) const {
    if (n == 0) return true;
    if (n >= packed::kMaxSamples || segment != segment_id || t_ns < last_ns) return false;
    return static_cast<std::uint64_t>(t_ns - time_ns) <= 0xFFFFFFFFull;
  }

  /// Whether linear interpolation between samples a and e reproduces every variance and every
  /// bias and scale state in between within the tolerances (packed.hpp; NaN: no).
  bool interpolates(int a, int e) const {
    constexpr int kVar0 = packed::kSlowStateCount;  // slow index of var[0]
    const float* va = &slow[static_cast<std::size_t>(a * packed::kSlowCount)];
    const float* ve = &slow[static_cast<std::size_t>(e * packed::kSlowCount)];
    for (int k = a + 1; k < e; ++k) {
      const float* v = &slow[static_cast<std::size_t>(k * packed::kSlowCount)];
      const double w = static_cast<double>(k - a) / static_cast<double>(e - a);
      auto error = [&](int j) {
        const double lerp = static_cast<double>(va[j]) +
                            w * (static_cast<double>(ve[j]) - static_cast<double>(va[j]));
        return std::abs(static_cast<double>(v[j]) - lerp);
      };
      for (int j = kVar0; j < packed::kSlowCount; ++j) {
        if (!(error(j) <= packed::kVarianceTolerance * std::abs(static_cast<double>(v[j]))))
          return false;
      }
      // slow states from the accelerometer bias on (after accel_* and rate_*): within σ
      for (int j = 0, s = 0; s < jt::state::kSize; ++s) {
        if (packed::is_fast(s)) continue;
        if (s >= jt::state::kBiasAccel.offset &&
            !(error(j) <= packed::kStateTolerance * std::sqrt(static_cast<double>(v[kVar0 + s]))))
          return false;
        ++j;
      }
    }
    return true;
  }

  void push(const EstimateRow& row, std::int64_t segment) {
    if (n == 0) {
      time_ns = row.time_ns;
      segment_id = segment;
    }
    last_ns = row.time_ns;
    const auto k = static_cast<std::size_t>(n);
    offset_ns[k] = static_cast<std::uint32_t>(row.time_ns - time_ns);
    flags[k] = static_cast<std::uint16_t>((row.status & packed::kStatusMask) |
                                          (row.zero_velocity ? packed::kZeroVelocityBit : 0u));
    float* f = &fast[k * packed::kFastCount];
    for (int i : packed::kFastStates) *f++ = static_cast<float>(row.state[i]);
    float* s = &slow[k * packed::kSlowCount];
    for (int i = 0; i < jt::state::kSize; ++i) {
      if (!packed::is_fast(i)) *s++ = static_cast<float>(row.state[i]);
    }
    for (double v : row.var) *s++ = static_cast<float>(v);
    ++n;
  }
};

/// Paths SQLite uses beside the database file.
const char* const kSidecars[] = {"-wal", "-shm", "-journal"};

}  // namespace

struct RecordingWriter::Impl {
  Db db;
  std::string path;
  WriterOptions options;
  Stmt insert[kTableCount];
  Stmt begin;
  Stmt commit;
  Stmt rollback;
  bool in_transaction = false;
  std::uint64_t pending = 0;
  PackBuffer pack_estimate, pack_smoothed;
  AtomicOutput atomic;  ///< active while an atomic output's temporary is written

  bool open() const { return db != nullptr; }

  Status not_open(const char* what) const {
    return Status::failure(std::string("RecordingWriter::") + what +
                           ": no recording is open (call open(path) first" +
                           (path.empty() ? "" : "; last file was " + path) + ")");
  }

  Status fail(const std::string& what, int rc) const {
    return Status::failure(
        write_category(rc),
        path + ": " + what + ": " + detail::sqlite_error(db.get(), rc) + write_hint(db.get(), rc));
  }

  /// A failure of detail::exec / prepare (kFailed) gets the category and hint of the SQLite
  /// error behind it (a full disk: kWriteFailed).
  Status categorize(Status s) const {
    if (s.code != ErrorCode::kFailed || !db) return s;
    const int rc = sqlite3_extended_errcode(db.get());
    const ErrorCode c = write_category(rc);
    if (c == ErrorCode::kFailed) return s;
    s.code = c;
    s.text += write_hint(db.get(), rc);
    return s;
  }

  Status step_once(sqlite3_stmt* s, const std::string& what) {
    const int rc = sqlite3_step(s);
    sqlite3_reset(s);
    if (rc != SQLITE_DONE) {
      in_transaction = sqlite3_get_autocommit(db.get()) == 0;
      return fail(what, rc);
    }
    return Status::success();
  }

  Status begin_if_needed() {
    if (in_transaction) return Status::success();
    if (auto s = step_once(begin.get(), "starting a transaction"); !s.ok()) return s;
    in_transaction = true;
    return Status::success();
  }

  Status commit_now() {
    if (!in_transaction) return Status::success();
    const std::uint64_t rows = pending;
    const int rc = sqlite3_step(commit.get());
    sqlite3_reset(commit.get());
    in_transaction = sqlite3_get_autocommit(db.get()) == 0;
    if (rc != SQLITE_DONE) {
      return fail("committing " + std::to_string(rows) + " rows", rc);
    }
    pending = 0;
    return Status::success();
  }

  /// Steps a bound insert statement; commits when a batch is full.
  Status insert_row(Table t, std::uint64_t rows = 1) {
    sqlite3_stmt* s = insert[index_of(t)].get();
    const int rc = sqlite3_step(s);
    sqlite3_reset(s);
    if (rc != SQLITE_DONE) {
      in_transaction = sqlite3_get_autocommit(db.get()) == 0;
      return fail(std::string("inserting a row into table ") + table_name(t), rc);
    }
    pending += rows;
    if (options.batch_rows != 0 && pending >= options.batch_rows) return commit_now();
    return Status::success();
  }

  sqlite3_stmt* prepared(Table t) { return insert[index_of(t)].get(); }

  /// Writes the buffered rows as one block row of `t` (estimate_packed or smoothed_packed).
  Status write_block(Table t, PackBuffer& b) {
    if (b.n == 0) return Status::success();
    const int n = b.n;
    b.n = 0;  // whatever happens, these rows are handed over (a failure rolls back)
    if (auto s = begin_if_needed(); !s.ok()) return s;
    // Key samples: the required ones (is_key), and between two of them as many as linear
    // interpolation needs to stay within the tolerances (halving the interval).
    int keys = 0;
    auto add_key = [&](int i) {
      b.key_index[static_cast<std::size_t>(keys)] = static_cast<std::uint16_t>(i);
      std::memcpy(&b.keys[static_cast<std::size_t>(keys * packed::kSlowCount)],
                  &b.slow[static_cast<std::size_t>(i * packed::kSlowCount)],
                  sizeof(float) * packed::kSlowCount);
      ++keys;
    };
    add_key(0);
    for (int a = 0; a < n - 1;) {
      int next = a + 1;
      while (!packed::is_key(next, n, b.flags.data())) ++next;
      int e = next;
      while (e > a + 1 && !b.interpolates(a, e)) e = a + (e - a) / 2;
      add_key(e);
      a = e;
    }
    sqlite3_stmt* st = prepared(t);
    sqlite3_bind_int64(st, 1, b.time_ns);
    sqlite3_bind_int64(st, 2, b.last_ns);
    sqlite3_bind_int(st, 3, n);
    sqlite3_bind_int64(st, 4, b.segment_id);
    const auto bytes = [](std::size_t count, std::size_t size) {
      return static_cast<int>(count * size);
    };
    sqlite3_bind_blob(st, 5, b.key_index.data(), bytes(static_cast<std::size_t>(keys), 2),
                      SQLITE_STATIC);
    const auto un = static_cast<std::size_t>(n);
    sqlite3_bind_blob(st, 6, b.offset_ns.data(), bytes(un, 4), SQLITE_STATIC);
    sqlite3_bind_blob(st, 7, b.flags.data(), bytes(un, 2), SQLITE_STATIC);
    sqlite3_bind_blob(st, 8, b.fast.data(), bytes(un * packed::kFastCount, 4), SQLITE_STATIC);
    sqlite3_bind_blob(st, 9, b.keys.data(),
                      bytes(static_cast<std::size_t>(keys) * packed::kSlowCount, 4), SQLITE_STATIC);
    return insert_row(t, static_cast<std::uint64_t>(n));
  }

  Status write_blocks() {
    if (auto s = write_block(Table::kEstimatePacked, pack_estimate); !s.ok()) return s;
    return write_block(Table::kSmoothedPacked, pack_smoothed);
  }

  Status add_packed(Table t, PackBuffer& b, const EstimateRow& row, std::int64_t segment_id) {
    if ((row.status & ~packed::kStatusMask) != 0) {
      return Status::failure(path + ": status " + std::to_string(row.status) +
                             " has a bit above 14, which the packed estimate cannot hold: "
                             "write with estimate_detail full (log.estimate_detail = \"full\")");
    }
    if (!b.fits(row.time_ns, segment_id)) {
      if (auto s = write_block(t, b); !s.ok()) return s;
    }
    b.push(row, segment_id);
    return Status::success();
  }

  void bind_estimate(sqlite3_stmt* s, const EstimateRow& row) {
    sqlite3_bind_int64(s, 1, row.time_ns);
    int i = 2;
    for (double v : row.state) bind_real(s, i++, v);
    for (double v : row.var) bind_real(s, i++, v);
    sqlite3_bind_int(s, i++, row.zero_velocity ? 1 : 0);
    sqlite3_bind_int64(s, i, static_cast<sqlite3_int64>(row.status));
  }

  Status put_meta(std::string_view key, std::string_view value) {
    if (auto s = begin_if_needed(); !s.ok()) return s;
    sqlite3_stmt* st = prepared(Table::kMeta);
    sqlite3_bind_text(st, 1, key.data(), static_cast<int>(key.size()), SQLITE_STATIC);
    sqlite3_bind_text(st, 2, value.data(), static_cast<int>(value.size()), SQLITE_STATIC);
    return insert_row(Table::kMeta);
  }

  void close_handles() {
    for (Stmt& s : insert) s.reset();
    begin.reset();
    commit.reset();
    rollback.reset();
    db.reset();
    in_transaction = false;
    pending = 0;
    pack_estimate.n = 0;
    pack_smoothed.n = 0;
  }
};

RecordingWriter::RecordingWriter() : impl_(std::make_unique<Impl>()) {}
RecordingWriter::~RecordingWriter() {
  if (!impl_) return;
  if (impl_->atomic.active()) {
    abandon();
  } else {
    (void)close();
  }
}
RecordingWriter::RecordingWriter(RecordingWriter&&) noexcept = default;
RecordingWriter& RecordingWriter::operator=(RecordingWriter&& other) noexcept {
  if (this != &other) {
    if (impl_ && impl_->atomic.active()) {
      abandon();
    } else if (impl_) {
      (void)close();
    }
    impl_ = std::move(other.impl_);
  }
  return *this;
}

void RecordingWriter::abandon() {
  if (!impl_) return;
  Impl& w = *impl_;
  if (w.open() && w.in_transaction && w.rollback) {
    sqlite3_step(w.rollback.get());
    sqlite3_reset(w.rollback.get());
  }
  w.close_handles();
  w.atomic.discard();
}

bool RecordingWriter::is_open() const { return impl_ && impl_->open(); }

const std::string& RecordingWriter::path() const {
  static const std::string kNone;
  return impl_ ? impl_->path : kNone;
}

std::uint64_t RecordingWriter::pending_rows() const {
  if (!impl_) return 0;
  return impl_->pending + static_cast<std::uint64_t>(impl_->pack_estimate.n) +
         static_cast<std::uint64_t>(impl_->pack_smoothed.n);
}

Status RecordingWriter::open(const std::string& path, const WriterOptions& options) {
  if (!impl_) impl_ = std::make_unique<Impl>();
  Impl& w = *impl_;
  if (w.open()) {
    return Status::failure("RecordingWriter::open(" + path + "): this writer already has " +
                           w.path + " open: close() it first or use another writer");
  }
  if (path.empty()) {
    return Status::failure("RecordingWriter::open: empty path: give the recording file name");
  }
  w.path = path;
  w.options = options;
  w.pending = 0;
  w.in_transaction = false;
  if (options.estimate_detail == EstimateDetail::kDefault && w.pack_estimate.fast.empty()) {
    w.pack_estimate.allocate();
    w.pack_smoothed.allocate();
  }
  w.pack_estimate.n = 0;
  w.pack_smoothed.n = 0;

  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    return Status::failure(ErrorCode::kUsage,
                           path + " is a directory: give a file name for the recording");
  }
  if (options.mode != OpenMode::kAppend) {
    if (auto s = check_output_not_input(path, options.inputs); !s.ok()) return s;
  }

  bool created = false;
  std::string db_path = path;  // the temporary of an atomic output
  if (options.mode != OpenMode::kAppend && options.atomic) {
    if (auto s = w.atomic.prepare(path, options.mode == OpenMode::kOverwrite, options.inputs);
        !s.ok()) {
      return s;
    }
    db_path = w.atomic.temp_path();
    created = true;
  } else if (options.mode == OpenMode::kAppend) {
    RecordingReader check;
    if (auto s = check.open(path); !s.ok()) {
      return Status::failure("cannot append to " + path + ": " + s.message());
    }
    if (check.format_version() != kFormatVersion) {
      return Status::failure("cannot append to " + path + ": it has format_version " +
                             std::to_string(check.format_version()) +
                             ", this build writes format_version " +
                             std::to_string(kFormatVersion) +
                             ": write a new recording (e.g. copy it with the filter command)");
    }
  } else {
    if (options.mode == OpenMode::kOverwrite) {
      for (const std::string& p : {path, path + "-wal", path + "-shm", path + "-journal"}) {
        std::filesystem::remove(p, ec);
        if (ec) {
          return Status::failure(ErrorCode::kWriteFailed,
                                 "cannot overwrite " + path + ": removing " + p + " failed: " +
                                     ec.message() + " (check the directory's permissions)");
        }
      }
    } else {
      for (const char* suffix : kSidecars) {
        if (!exists(path) && exists(path + suffix)) {
          return Status::failure(ErrorCode::kOutputRefused,
                                 path + suffix + " exists without " + path +
                                     ": a stale SQLite side file would be applied to the new "
                                     "recording; delete it or choose another -o");
        }
      }
    }
    // O_EXCL makes the "never overwrite" check and the creation one atomic step.
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0) {
      const int err = errno;
      if (err == EEXIST) {
        return Status::failure(ErrorCode::kOutputRefused, already_exists_message(path));
      }
      return write_error("creating " + path, err);
    }
    ::close(fd);
    created = true;
  }

  auto fail_cleanup = [&](Status s) {
    s = w.categorize(std::move(s));
    w.close_handles();
    if (w.atomic.active()) {
      w.atomic.discard();
    } else if (created) {
      std::error_code ignored;
      for (const std::string& p : {path, path + "-wal", path + "-shm", path + "-journal"}) {
        std::filesystem::remove(p, ignored);
      }
    }
    return s;
  };

  // URI filenames are enabled for ATTACH ... ?mode=ro in copy_from(); keep a main path that
  // happens to start with "file:" a plain path.
  const std::string open_name = db_path.rfind("file:", 0) == 0 ? "./" + db_path : db_path;
  detail::configure_sqlite();
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(
      open_name.c_str(), &raw,
      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX, nullptr);
  w.db.reset(raw);
  if (rc != SQLITE_OK) return fail_cleanup(w.fail("opening for writing", rc));
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, 2000);

  if (created) {
    // Before WAL mode and the first table: later it cannot change (docs/recording-format.md).
    const std::uint32_t page = options.page_size_bytes;
    if (page < 512 || page > 65536 || (page & (page - 1)) != 0) {
      return fail_cleanup(Status::failure(path + ": page_size_bytes " + std::to_string(page) +
                                          " is not a power of 2 from 512 to 65536"));
    }
    if (auto s = detail::exec(raw, "PRAGMA page_size=" + std::to_string(page),
                              path + ": setting the page size");
        !s.ok()) {
      return fail_cleanup(s);
    }
  }
  if (w.atomic.active()) {
    // A private temporary that only a successful close() moves into place (after an fsync):
    // no reader to share it with and nothing to recover after a crash, so no WAL (whose
    // checkpoint writes every page a second time) and no file locking per transaction; the
    // rollback journal in memory keeps rollback() working.
    if (auto s = detail::exec(raw,
                              "PRAGMA journal_mode=MEMORY; PRAGMA main.locking_mode=EXCLUSIVE; "
                              "PRAGMA cache_size=-16384",
                              path + ": setting the journal of a temporary");
        !s.ok()) {
      return fail_cleanup(s);
    }
  } else {
    auto st = detail::prepare(raw, "PRAGMA journal_mode=WAL", path + ": setting WAL mode");
    if (!st.ok()) return fail_cleanup(st);
    const int prc = sqlite3_step(st.value().get());
    const char* mode = prc == SQLITE_ROW
                           ? reinterpret_cast<const char*>(sqlite3_column_text(st.value().get(), 0))
                           : nullptr;
    if (prc != SQLITE_ROW) return fail_cleanup(w.fail("setting WAL mode", prc));
    if (mode == nullptr || std::string_view(mode) != "wal") {
      return fail_cleanup(
          Status::failure(path + ": the file system refused WAL journal mode (got '" +
                          std::string(mode != nullptr ? mode : detail::sqlite_error(raw, prc)) +
                          "'): write the recording to a local file system (not a network share)"));
    }
  }
  if (auto s =
          detail::exec(raw, synchronous_sql(options.synchronous), path + ": setting synchronous");
      !s.ok()) {
    return fail_cleanup(s);
  }

  if (created) {
    std::string sql = "BEGIN IMMEDIATE;\n";
    for (Table t : kAllTables) {
      sql += detail::create_table_sql(t) + ";\n";
      const std::string idx = detail::create_index_sql(t);
      if (!idx.empty()) sql += idx + ";\n";
    }
    sql += "COMMIT;";
    if (auto s = detail::exec(raw, sql, path + ": creating the schema"); !s.ok()) {
      return fail_cleanup(s);
    }
  }

  for (Table t : kAllTables) {
    auto st = detail::prepare(raw, insert_sql(t),
                              path + ": preparing the insert into " + table_name(t), true);
    if (!st.ok()) return fail_cleanup(st);
    w.insert[index_of(t)] = std::move(st.value());
  }
  struct {
    Stmt* target;
    const char* sql;
  } const control[] = {
      {&w.begin, "BEGIN IMMEDIATE"}, {&w.commit, "COMMIT"}, {&w.rollback, "ROLLBACK"}};
  for (const auto& c : control) {
    auto st = detail::prepare(raw, c.sql, path + ": preparing " + c.sql, true);
    if (!st.ok()) return fail_cleanup(st);
    *c.target = std::move(st.value());
  }

  if (created) {
    const std::string version = std::to_string(kFormatVersion);
    const std::string created_utc = utc_now_iso8601();
    const std::pair<const char*, std::string_view> defaults[] = {
        {meta_key::kFormatVersion, version},
        {meta_key::kCreatedUtc, created_utc},
        {meta_key::kUnits, kDefaultUnits},
        {meta_key::kAxisConvention, kDefaultAxes},
        {meta_key::kSoftwareVersion, JT_SOFTWARE_VERSION},
    };
    for (const auto& [key, value] : defaults) {
      if (auto s = w.put_meta(key, value); !s.ok()) return fail_cleanup(s);
    }
    if (auto s = w.commit_now(); !s.ok()) return fail_cleanup(s);
  }
  return Status::success();
}

Status RecordingWriter::set_meta(std::string_view key, std::string_view value) {
  if (!is_open()) return impl_ ? impl_->not_open("set_meta") : Status::failure("moved-from writer");
  if (key.empty()) return Status::failure(impl_->path + ": set_meta: empty key: give a key name");
  if (key == meta_key::kFormatVersion) {
    return Status::failure(impl_->path +
                           ": set_meta: format_version is written by RecordingWriter (this build "
                           "writes " +
                           std::to_string(kFormatVersion) + "); it cannot be set by hand");
  }
  return impl_->put_meta(key, value);
}

Status RecordingWriter::set_meta(std::string_view key, const char* value) {
  return set_meta(key, std::string_view(value != nullptr ? value : ""));
}

Status RecordingWriter::set_meta(std::string_view key, double value) {
  return set_meta(key, std::string_view(detail::format_double(value)));
}

Status RecordingWriter::set_true_sensor_errors(const jt::SensorErrors& e) {
  const auto& keys = sensor_error_meta_keys();
  const double* groups[] = {e.bias_accel_mps2, e.scale_accel, e.bias_rate_radps, e.scale_rate,
                            e.misalignment_accel_rad};
  std::size_t k = 0;
  for (const double* g : groups) {
    for (int axis = 0; axis < 3; ++axis) {
      if (auto s = set_meta(keys[k++], g[axis]); !s.ok()) return s;
    }
  }
  return Status::success();
}

Status RecordingWriter::add_imu(const jt::ImuSample& sample) {
  if (!is_open()) return impl_ ? impl_->not_open("add_imu") : Status::failure("moved-from writer");
  Impl& w = *impl_;
  if (auto s = w.begin_if_needed(); !s.ok()) return s;
  sqlite3_stmt* st = w.prepared(Table::kImu);
  sqlite3_bind_int64(st, 1, sample.time_ns);
  for (int i = 0; i < 3; ++i)
    bind_real(st, 2 + i, static_cast<double>(sample.accel_sensor_mps2[i]));
  for (int i = 0; i < 3; ++i)
    bind_real(st, 5 + i, static_cast<double>(sample.rate_sensor_radps[i]));
  if (sample.has_temperature) {
    bind_real(st, 8, static_cast<double>(sample.temperature_c));
  } else {
    sqlite3_bind_null(st, 8);
  }
  sqlite3_bind_int64(st, 9, static_cast<sqlite3_int64>(sample.flags));
  return w.insert_row(Table::kImu);
}

Status RecordingWriter::add_truth(const jt::TruthSample& t) {
  if (!is_open())
    return impl_ ? impl_->not_open("add_truth") : Status::failure("moved-from writer");
  Impl& w = *impl_;
  if (auto s = w.begin_if_needed(); !s.ok()) return s;
  sqlite3_stmt* st = w.prepared(Table::kTruth);
  sqlite3_bind_int64(st, 1, t.time_ns);
  int i = 2;
  for (double v : t.quat) bind_real(st, i++, v);
  for (double v : t.pos_global_m) bind_real(st, i++, v);
  for (double v : t.vel_global_mps) bind_real(st, i++, v);
  for (double v : t.accel_global_mps2) bind_real(st, i++, v);
  for (double v : t.rate_sensor_radps) bind_real(st, i++, v);
  sqlite3_bind_int(st, i, t.at_rest ? 1 : 0);
  return w.insert_row(Table::kTruth);
}

Status RecordingWriter::add_estimate(const EstimateRow& row) {
  if (!is_open()) {
    return impl_ ? impl_->not_open("add_estimate") : Status::failure("moved-from writer");
  }
  Impl& w = *impl_;
  if (w.options.estimate_detail == EstimateDetail::kDefault)
    return w.add_packed(Table::kEstimatePacked, w.pack_estimate, row, 0);
  if (auto s = w.begin_if_needed(); !s.ok()) return s;
  w.bind_estimate(w.prepared(Table::kEstimate), row);
  return w.insert_row(Table::kEstimate);
}

Status RecordingWriter::add_smoothed(const EstimateRow& row, std::int64_t segment_id) {
  if (!is_open()) {
    return impl_ ? impl_->not_open("add_smoothed") : Status::failure("moved-from writer");
  }
  Impl& w = *impl_;
  if (w.options.estimate_detail == EstimateDetail::kDefault)
    return w.add_packed(Table::kSmoothedPacked, w.pack_smoothed, row, segment_id);
  if (auto s = w.begin_if_needed(); !s.ok()) return s;
  sqlite3_stmt* st = w.prepared(Table::kSmoothed);
  w.bind_estimate(st, row);
  sqlite3_bind_int64(st, 2 * jt::state::kSize + 4, segment_id);
  return w.insert_row(Table::kSmoothed);
}

Status RecordingWriter::add_segment(const SegmentRow& seg) {
  if (!is_open()) {
    return impl_ ? impl_->not_open("add_segment") : Status::failure("moved-from writer");
  }
  Impl& w = *impl_;
  if (auto s = w.begin_if_needed(); !s.ok()) return s;
  sqlite3_stmt* st = w.prepared(Table::kSegment);
  int c = 1;
  for (std::int64_t v : {seg.start_ns, seg.end_ns, seg.segment_id, seg.samples, seg.moving_start_ns,
                         seg.moving_end_ns})
    sqlite3_bind_int64(st, c++, v);
  bind_real(st, c++, seg.duration_s);
  bind_real(st, c++, seg.moving_duration_s);
  for (double v : seg.displacement_global_m) bind_real(st, c++, v);
  for (double v : seg.sigma_displacement_global_m) bind_real(st, c++, v);
  for (double v :
       {seg.displacement_m, seg.sigma_displacement_m, seg.peak_height_m, seg.sigma_peak_height_m})
    bind_real(st, c++, v);
  sqlite3_bind_int64(st, c++, seg.peak_time_ns);
  sqlite3_bind_int(st, c++, seg.smoothed ? 1 : 0);
  sqlite3_bind_int(st, c, seg.truncated ? 1 : 0);
  return w.insert_row(Table::kSegment);
}

Status RecordingWriter::add_jump(const JumpRow& jump) { return add_jump_to(Table::kJump, jump); }

Status RecordingWriter::add_truth_jump(const JumpRow& jump) {
  return add_jump_to(Table::kTruthJump, jump);
}

Status RecordingWriter::add_jump_to(Table table, const JumpRow& j) {
  if (!is_open()) {
    return impl_ ? impl_->not_open("add_jump") : Status::failure("moved-from writer");
  }
  Impl& w = *impl_;
  if (auto s = w.begin_if_needed(); !s.ok()) return s;
  sqlite3_stmt* st = w.prepared(table);
  int c = 1;
  for (std::int64_t v : {j.takeoff_ns, j.landing_ns, j.start_ns, j.lowest_ns, j.end_ns, j.jump_id})
    sqlite3_bind_int64(st, c++, v);
  sqlite3_bind_text(st, c++, j.kind.data(), static_cast<int>(j.kind.size()), SQLITE_STATIC);
  for (const JumpMetric& m : jump_metrics()) {
    bind_real(st, c++, j.*m.value);
    bind_real(st, c++, j.*m.sigma);
  }
  sqlite3_bind_int(st, c++, j.landing_saturated ? 1 : 0);
  sqlite3_bind_int(st, c, j.smoothed ? 1 : 0);
  return w.insert_row(table);
}

Status RecordingWriter::add_event(std::int64_t time_ns, std::string_view kind,
                                  std::string_view text) {
  if (!is_open())
    return impl_ ? impl_->not_open("add_event") : Status::failure("moved-from writer");
  Impl& w = *impl_;
  if (auto s = w.begin_if_needed(); !s.ok()) return s;
  sqlite3_stmt* st = w.prepared(Table::kEvent);
  sqlite3_bind_int64(st, 1, time_ns);
  sqlite3_bind_text(st, 2, kind.data(), static_cast<int>(kind.size()), SQLITE_STATIC);
  sqlite3_bind_text(st, 3, text.data(), static_cast<int>(text.size()), SQLITE_STATIC);
  return w.insert_row(Table::kEvent);
}

Status RecordingWriter::flush() {
  if (!is_open()) return impl_ ? impl_->not_open("flush") : Status::failure("moved-from writer");
  if (auto s = impl_->write_blocks(); !s.ok()) return s;
  return impl_->commit_now();
}

Status RecordingWriter::rollback() {
  if (!is_open()) return impl_ ? impl_->not_open("rollback") : Status::failure("moved-from writer");
  Impl& w = *impl_;
  int rc = SQLITE_DONE;
  if (sqlite3_get_autocommit(w.db.get()) == 0) {
    rc = sqlite3_step(w.rollback.get());
    sqlite3_reset(w.rollback.get());
  }
  w.in_transaction = sqlite3_get_autocommit(w.db.get()) == 0;
  w.pending = 0;
  w.pack_estimate.n = 0;
  w.pack_smoothed.n = 0;
  if (rc != SQLITE_DONE) return w.fail("rolling back", rc);
  return Status::success();
}

Status RecordingWriter::close() {
  if (!is_open()) return Status::success();
  Impl& w = *impl_;
  Status result = w.write_blocks();
  if (result.ok()) result = w.commit_now();
  if (!result.ok() && w.in_transaction) {
    sqlite3_step(w.rollback.get());
    sqlite3_reset(w.rollback.get());
  }
  for (Stmt& s : w.insert) s.reset();
  w.begin.reset();
  w.commit.reset();
  w.rollback.reset();
  // A finished recording becomes one self-contained file: WAL protects it while it is written,
  // but a read-only reader of a WAL file (eval, export, plots) cannot remove the -wal / -shm
  // side files it creates, and a stale -wal next to a re-made file would be replayed into it.
  // Best effort: while another connection has the file open the switch is refused (busy) and
  // the file stays in WAL mode, with everything committed. synchronous=FULL first: the
  // checkpoint into the main file is then synced even when the commits were not (kOff).
  if (result.ok() && !w.atomic.active()) {  // an atomic temporary is fsynced by its commit()
    (void)sqlite3_exec(w.db.get(), "PRAGMA synchronous=FULL", nullptr, nullptr, nullptr);
    (void)sqlite3_exec(w.db.get(), "PRAGMA journal_mode=DELETE", nullptr, nullptr, nullptr);
  }
  const int rc = sqlite3_close(w.db.get());
  if (rc == SQLITE_OK) {
    (void)w.db.release();
  } else if (result.ok()) {
    result = w.fail("closing", rc);
  }
  w.close_handles();  // sqlite3_close_v2 on anything left: closes once the last handle is gone
  if (w.atomic.active()) {
    if (result.ok()) {
      result = w.atomic.commit();  // removes the temporary itself when it fails
    } else {
      w.atomic.discard();
    }
  }
  return result;
}

Status RecordingWriter::copy_from(const RecordingReader& source, unsigned tables) {
  if (!is_open())
    return impl_ ? impl_->not_open("copy_from") : Status::failure("moved-from writer");
  Impl& w = *impl_;
  if (!source.is_open()) {
    return Status::failure(w.path + ": copy_from: the source reader is not open: open() it first");
  }
  if (source.format_version() > kFormatVersion ||
      source.format_version() < kOldestReadableFormatVersion) {
    return Status::failure(
        w.path + ": copy_from " + source.path() + ": source has format_version " +
        std::to_string(source.format_version()) + ", copying needs " +
        std::to_string(kOldestReadableFormatVersion) + ".." + std::to_string(kFormatVersion));
  }
  std::error_code ec;
  if (std::filesystem::equivalent(source.path(), w.path, ec)) {
    return Status::failure(w.path +
                           ": copy_from: source and destination are the same file: "
                           "write the output to a new recording");
  }
  if (auto s = w.write_blocks(); !s.ok()) return s;
  if (auto s = w.commit_now(); !s.ok()) return s;
  // The packed tables travel with their row tables.
  if ((tables & kCopyEstimate) != 0) tables |= 1u << index_of(Table::kEstimatePacked);
  if ((tables & kCopySmoothed) != 0) tables |= 1u << index_of(Table::kSmoothedPacked);

  sqlite3* db = w.db.get();
  const std::string context = w.path + ": copying from " + source.path();
  {
    auto attach = detail::prepare(db, "ATTACH DATABASE ?1 AS jt_src", context);
    if (!attach.ok()) return attach;
    const std::string abs = std::filesystem::absolute(source.path(), ec).string();
    const std::string uri = detail::file_uri(ec ? source.path() : abs, "ro");
    sqlite3_bind_text(attach.value().get(), 1, uri.c_str(), -1, SQLITE_TRANSIENT);
    const int rc = sqlite3_step(attach.value().get());
    if (rc != SQLITE_DONE) return w.fail("copying from " + source.path() + ": attaching it", rc);
  }

  auto run = [&]() -> Status {
    if (auto s = w.begin_if_needed(); !s.ok()) return s;
    for (Table t : kAllTables) {
      if ((tables & (1u << index_of(t))) == 0 || !source.has_table(t)) continue;
      const std::string name = table_name(t);
      const std::string cols = detail::join(detail::column_names(t), ", ");
      if (t == Table::kMeta) {
        const std::string sql =
            "INSERT OR REPLACE INTO main.meta (key, value) SELECT key, value FROM jt_src.meta "
            "WHERE key NOT IN ('format_version', 'created_utc')";
        if (auto s = detail::exec(db, sql, context + ": table meta"); !s.ok()) return s;
        continue;
      }
      auto any = detail::prepare(db, "SELECT EXISTS (SELECT 1 FROM main." + name + ")", context);
      if (!any.ok()) return any;
      if (sqlite3_step(any.value().get()) == SQLITE_ROW &&
          sqlite3_column_int(any.value().get(), 0) != 0) {
        return Status::failure(context + ": the destination table " + name +
                               " already has rows: copy into a new recording (copying would "
                               "duplicate them)");
      }
      const std::string sql = "INSERT INTO main." + name + " (" + cols + ") SELECT " + cols +
                              " FROM jt_src." + name + " ORDER BY rowid";
      if (auto s = detail::exec(db, sql, context + ": table " + name); !s.ok()) return s;
    }
    return w.commit_now();
  };
  Status result = w.categorize(run());
  if (!result.ok() && w.in_transaction) {
    sqlite3_step(w.rollback.get());
    sqlite3_reset(w.rollback.get());
    w.in_transaction = sqlite3_get_autocommit(db) == 0;
  }
  w.pending = 0;
  const Status detached = detail::exec(db, "DETACH DATABASE jt_src", context + ": detaching");
  return result.ok() ? detached : result;
}

Status copy_meta_truth_imu(const RecordingReader& source, RecordingWriter& dest) {
  return dest.copy_from(source, kCopyMeta | kCopyImu | kCopyTruth | kCopyTruthJump);
}

}  // namespace jt::rec
