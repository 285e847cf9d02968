#include "jumptrack/recording/csv_export.hpp"

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

#include "jumptrack/recording/atomic_file.hpp"
#include "sqlite_util.hpp"

namespace jt::rec {
namespace {

/// Buffered CSV writer over stdio; remembers the first error.
class CsvFile {
 public:
  explicit CsvFile(std::FILE* f) : f_(f) { std::setvbuf(f_, nullptr, _IOFBF, 1 << 16); }
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  ~CsvFile() {
    if (f_ != nullptr) std::fclose(f_);
  }

  void put(std::string_view s) {
    if (std::fwrite(s.data(), 1, s.size(), f_) != s.size() && err_ == 0) err_ = errno;
  }
  void put(char c) {
    if (std::fputc(c, f_) == EOF && err_ == 0) err_ = errno;
  }

  void text(std::string_view s) {
    if (s.find_first_of(",\"\r\n") == std::string_view::npos) {
      put(s);
      return;
    }
    put('"');
    for (char c : s) {
      if (c == '"') put('"');
      put(c);
    }
    put('"');
  }

  /// Flushes and closes; 0, or the errno of the first failed write (EIO when unknown).
  int finish() {
    if (err_ == 0 && std::fflush(f_) != 0) err_ = errno;
    if (err_ == 0 && std::ferror(f_) != 0) err_ = EIO;
    if (std::fclose(f_) != 0 && err_ == 0) err_ = errno;
    f_ = nullptr;
    return err_;
  }

 private:
  std::FILE* f_;
  int err_ = 0;  ///< errno of the first failed write
};

void write_cell(CsvFile& out, sqlite3_stmt* st, int col) {
  char buf[64];
  switch (sqlite3_column_type(st, col)) {
    case SQLITE_NULL:
      return;  // NaN / unknown: empty cell
    case SQLITE_INTEGER: {
      const auto r = std::to_chars(buf, buf + sizeof buf, sqlite3_column_int64(st, col));
      out.put(std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)));
      return;
    }
    case SQLITE_FLOAT: {
      const auto r = std::to_chars(buf, buf + sizeof buf, sqlite3_column_double(st, col));
      out.put(std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)));
      return;
    }
    default: {
      const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st, col));
      out.text(std::string_view(t != nullptr ? t : "",
                                static_cast<std::size_t>(sqlite3_column_bytes(st, col))));
      return;
    }
  }
}

void write_real(CsvFile& out, double v) {
  if (v != v) return;  // NaN: empty cell, as NULL
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.put(std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)));
}

void write_int(CsvFile& out, std::int64_t v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.put(std::string_view(buf, static_cast<std::size_t>(r.ptr - buf)));
}

/// One estimate / smoothed row in the columns of the estimate table (either store).
void write_estimate(CsvFile& out, const EstimateRow& row) {
  write_int(out, row.time_ns);
  for (double v : row.state) {
    out.put(',');
    write_real(out, v);
  }
  for (double v : row.var) {
    out.put(',');
    write_real(out, v);
  }
  out.put(row.zero_velocity ? ",1," : ",0,");
  write_int(out, static_cast<std::int64_t>(row.status));
}

}  // namespace

Result<std::vector<std::string>> export_csv(const RecordingReader& reader,
                                            const std::string& out_dir, const CsvOptions& options) {
  sqlite3* db = detail::Access::db(reader);
  if (db == nullptr) {
    return Status::failure("export_csv: the reader is not open: open the recording first");
  }
  std::error_code ec;
  if (same_file(out_dir, reader.path())) {
    return Status::failure(ErrorCode::kOutputRefused,
                           "export_csv: the output directory " + out_dir + " is the input " +
                               reader.path() + ": give a directory for the CSV files");
  }
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir)) {
    return Status::failure(ErrorCode::kWriteFailed,
                           "export_csv: cannot create the output directory " + out_dir + ": " +
                               (ec ? ec.message() : std::string("a file of that name exists")) +
                               ": choose another directory");
  }
  const std::string context = "export_csv " + reader.path();

  // Every CSV file goes to its own temporary; they are moved into place together once all are
  // complete, so a failure leaves no partial CSV and the existing files as they were.
  std::vector<Table> tables;
  std::vector<std::string> files;
  for (Table t : kAllTables) {
    if (!reader.has_table(t)) continue;  // an older file
    if (is_packed(t)) continue;          // decoded into estimate.csv / smoothed.csv
    if (options.skip_empty_tables) {
      auto n = reader.count_rows(t);
      if (!n.ok()) return Status(n);
      if (n.value() == 0) continue;
    }
    tables.push_back(t);
    files.push_back(
        (std::filesystem::path(out_dir) / (std::string(table_name(t)) + ".csv")).string());
  }
  constexpr const char* kChoose = "another --csv directory";
  for (const std::string& file : files) {
    if (auto s = check_output_not_input(file, {reader.path()}, kChoose); !s.ok()) {
      return Status::failure(s.code, context + ": " + s.message());
    }
    if (!options.overwrite && std::filesystem::exists(std::filesystem::symlink_status(file, ec))) {
      return Status::failure(ErrorCode::kOutputRefused,
                             context + ": " + already_exists_message(file, kChoose));
    }
  }
  std::vector<AtomicOutput> outputs(files.size());
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (auto s = outputs[i].prepare(files[i], options.overwrite, {reader.path()}); !s.ok()) {
      return Status::failure(s.code, context + ": " + s.message());
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    const Table t = tables[i];
    const std::string name = table_name(t);
    const std::string& file = files[i];
    const auto names = detail::column_names(t);
    if (t == Table::kEstimate || t == Table::kSmoothed) {
      std::FILE* f = std::fopen(outputs[i].temp_path().c_str(), "wb");
      if (f == nullptr) return write_error(context + ": writing " + file, errno);
      CsvFile out(f);
      out.put(detail::join(names, ","));
      out.put('\n');
      Status s = t == Table::kEstimate ? reader.for_each_estimate([&](const EstimateRow& row) {
        write_estimate(out, row);
        out.put('\n');
        return true;
      })
                                       : reader.for_each_smoothed([&](const SmoothedRow& row) {
                                           write_estimate(out, row.row);
                                           out.put(',');
                                           write_int(out, row.segment_id);
                                           out.put('\n');
                                           return true;
                                         });
      if (!s.ok()) return Status::failure(ErrorCode::kBadInput, s.message());
      if (const int err = out.finish(); err != 0) {
        return write_error(context + ": writing " + file, err);
      }
      continue;
    }
    const std::string sql = "SELECT " + detail::join(names, ", ") + " FROM " + name +
                            (t == Table::kMeta ? " ORDER BY key" : " ORDER BY time_ns, rowid");
    auto st = detail::prepare(db, sql, context + ": reading table " + name);
    if (!st.ok()) return Status::failure(ErrorCode::kBadInput, st.message());

    std::FILE* f = std::fopen(outputs[i].temp_path().c_str(), "wb");
    if (f == nullptr) return write_error(context + ": writing " + file, errno);
    CsvFile out(f);
    out.put(detail::join(names, ","));
    out.put('\n');
    const int ncols = static_cast<int>(names.size());
    int rc = 0;
    while ((rc = sqlite3_step(st.value().get())) == SQLITE_ROW) {
      for (int c = 0; c < ncols; ++c) {
        if (c > 0) out.put(',');
        write_cell(out, st.value().get(), c);
      }
      out.put('\n');
    }
    if (rc != SQLITE_DONE) {
      return Status::failure(ErrorCode::kBadInput, context + ": reading table " + name + ": " +
                                                       detail::sqlite_error(db, rc));
    }
    if (const int err = out.finish(); err != 0) {
      return write_error(context + ": writing " + file, err);
    }
  }
  std::vector<std::string> written;
  for (std::size_t i = 0; i < files.size(); ++i) {
    if (auto s = outputs[i].commit(); !s.ok())
      return Status::failure(s.code, context + ": " + s.message());
    written.push_back(files[i]);
  }
  return written;
}

Result<std::vector<std::string>> export_csv(const std::string& recording_path,
                                            const std::string& out_dir, const CsvOptions& options) {
  RecordingReader reader;
  if (auto s = reader.open(recording_path); !s.ok()) return s;
  return export_csv(reader, out_dir, options);
}

}  // namespace jt::rec
