// Internal helpers around the SQLite C API (not installed, not part of the public API).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "jumptrack/recording/reader.hpp"
#include "jumptrack/recording/schema.hpp"
#include "jumptrack/recording/status.hpp"

namespace jt::rec::detail {

struct StmtDeleter {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Stmt = std::unique_ptr<sqlite3_stmt, StmtDeleter>;

struct DbDeleter {
  void operator()(sqlite3* db) const { sqlite3_close_v2(db); }
};
using Db = std::unique_ptr<sqlite3, DbDeleter>;

/// "sqlite error 5 (database is locked): <errmsg>"
std::string sqlite_error(sqlite3* db, int rc);

/// Runs SQL without results. `context` starts the error message ("PATH: creating table imu").
Status exec(sqlite3* db, const std::string& sql, const std::string& context);

/// Prepares one statement (persistent when it will be reused many times).
Result<Stmt> prepare(sqlite3* db, const std::string& sql, const std::string& context,
                     bool persistent = false);

/// Shortest text that reads back as the same double ("0.1", "nan", "inf", "-inf").
std::string format_double(double v);
/// Whole-string parses; false on trailing garbage or overflow.
bool parse_double(std::string_view text, double& out);
bool parse_int64(std::string_view text, std::int64_t& out);

/// "a, b, c"
std::string join(const std::vector<std::string>& items, const char* sep = ", ");
/// Column names of a table in schema order.
std::vector<std::string> column_names(Table table);
/// The CREATE TABLE statement of a table, and its time_ns index (empty for meta).
std::string create_table_sql(Table table);
std::string create_index_sql(Table table);

/// "file:/abs/path?mode=ro" with the characters URIs reserve percent-encoded.
std::string file_uri(const std::string& path, const char* mode);

/// Process-wide SQLite settings, once, before the first connection: memory statistics off (no
/// global mutex around every allocation: 7 % of a row insert; nothing here reads them).
void configure_sqlite();

/// Binds a double, NaN as NULL.
inline int bind_real(sqlite3_stmt* s, int index, double v) {
  return v != v ? sqlite3_bind_null(s, index) : sqlite3_bind_double(s, index, v);
}
/// Reads a REAL column, NULL as NaN.
inline double column_real(sqlite3_stmt* s, int index) {
  return sqlite3_column_type(s, index) == SQLITE_NULL ? std::numeric_limits<double>::quiet_NaN()
                                                      : sqlite3_column_double(s, index);
}

/// Opens a reader's file handle for the writer's copy and for the CSV export.
struct Access {
  static sqlite3* db(const RecordingReader& reader);
};

}  // namespace jt::rec::detail
