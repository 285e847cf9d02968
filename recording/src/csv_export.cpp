#include "jumptrack/recording/csv_export.hpp"

#include <charconv>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <system_error>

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

  void put(std::string_view s) { std::fwrite(s.data(), 1, s.size(), f_); }
  void put(char c) { std::fputc(c, f_); }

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

  /// Flushes and closes; false when any write failed.
  bool finish() {
    const bool ok = std::ferror(f_) == 0;
    const bool closed = std::fclose(f_) == 0;
    f_ = nullptr;
    return ok && closed;
  }

 private:
  std::FILE* f_;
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

}  // namespace

Result<std::vector<std::string>> export_csv(const RecordingReader& reader,
                                            const std::string& out_dir, const CsvOptions& options) {
  sqlite3* db = detail::Access::db(reader);
  if (db == nullptr) {
    return Status::failure("export_csv: the reader is not open: open the recording first");
  }
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec || !std::filesystem::is_directory(out_dir)) {
    return Status::failure("export_csv: cannot create the output directory " + out_dir + ": " +
                           (ec ? ec.message() : std::string("a file of that name exists")));
  }
  const std::string context = "export_csv " + reader.path();

  std::vector<std::string> written;
  for (Table t : kAllTables) {
    if (!reader.has_table(t)) continue;  // an older file
    const std::string name = table_name(t);
    if (options.skip_empty_tables) {
      auto n = reader.count_rows(t);
      if (!n.ok()) return Status(n);
      if (n.value() == 0) continue;
    }
    const std::string file = (std::filesystem::path(out_dir) / (name + ".csv")).string();
    if (!options.overwrite && std::filesystem::exists(file, ec)) {
      return Status::failure(context + ": " + file +
                             " already exists: remove it, export to an empty directory, or set "
                             "CsvOptions::overwrite");
    }
    const auto names = detail::column_names(t);
    const std::string sql = "SELECT " + detail::join(names, ", ") + " FROM " + name +
                            (t == Table::kMeta ? " ORDER BY key" : " ORDER BY time_ns, rowid");
    auto st = detail::prepare(db, sql, context + ": reading table " + name);
    if (!st.ok()) return Status(st);

    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (f == nullptr) {
      return Status::failure(context + ": cannot write " + file + ": " + std::strerror(errno));
    }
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
      return Status::failure(context + ": reading table " + name + ": " +
                             detail::sqlite_error(db, rc));
    }
    if (!out.finish()) {
      return Status::failure(context + ": writing " + file +
                             " failed (disk full or I/O error): free space and export again");
    }
    written.push_back(file);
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
