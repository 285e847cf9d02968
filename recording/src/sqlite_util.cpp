#include "sqlite_util.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

namespace jt::rec::detail {

std::string sqlite_error(sqlite3* db, int rc) {
  std::string m = "sqlite error " + std::to_string(rc) + " (" + sqlite3_errstr(rc) + ")";
  if (db != nullptr) {
    const char* detail = sqlite3_errmsg(db);
    if (detail != nullptr && std::string_view(detail) != sqlite3_errstr(rc)) {
      m += ": ";
      m += detail;
    }
  }
  return m;
}

Status exec(sqlite3* db, const std::string& sql, const std::string& context) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err);
  if (rc == SQLITE_OK) return Status::success();
  std::string m = context + ": " + sqlite_error(db, rc);
  if (err != nullptr) sqlite3_free(err);
  return Status::failure(m);
}

Result<Stmt> prepare(sqlite3* db, const std::string& sql, const std::string& context,
                     bool persistent) {
  sqlite3_stmt* raw = nullptr;
  const unsigned flags = persistent ? SQLITE_PREPARE_PERSISTENT : 0u;
  const int rc =
      sqlite3_prepare_v3(db, sql.c_str(), static_cast<int>(sql.size() + 1), flags, &raw, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(raw);
    return Status::failure(context + ": " + sqlite_error(db, rc) + " [SQL: " + sql + "]");
  }
  return Stmt(raw);
}

std::string format_double(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

bool parse_double(std::string_view text, double& out) {
  if (text == "nan" || text == "NaN") {
    out = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  if (text == "inf") {
    out = std::numeric_limits<double>::infinity();
    return true;
  }
  if (text == "-inf") {
    out = -std::numeric_limits<double>::infinity();
    return true;
  }
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && !text.empty();
}

bool parse_int64(std::string_view text, std::int64_t& out) {
  const char* end = text.data() + text.size();
  const auto r = std::from_chars(text.data(), end, out);
  return r.ec == std::errc() && r.ptr == end && !text.empty();
}

std::string join(const std::vector<std::string>& items, const char* sep) {
  std::string out;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i > 0) out += sep;
    out += items[i];
  }
  return out;
}

std::vector<std::string> column_names(Table table) {
  std::vector<std::string> names;
  for (const Column& c : columns(table)) names.push_back(c.name);
  return names;
}

std::string create_table_sql(Table table) {
  std::string sql = std::string("CREATE TABLE ") + table_name(table) + " (\n";
  const auto& cols = columns(table);
  for (std::size_t i = 0; i < cols.size(); ++i) {
    const Column& c = cols[i];
    sql += "  " + c.name;
    switch (c.type) {
      case ColumnType::kInteger:
        sql += " INTEGER";
        break;
      case ColumnType::kReal:
        sql += " REAL";
        break;
      case ColumnType::kText:
        sql += " TEXT";
        break;
      case ColumnType::kBlob:
        sql += " BLOB";
        break;
    }
    if (c.not_null) sql += " NOT NULL";
    if (table == Table::kMeta && i == 0) sql += " PRIMARY KEY";
    sql += i + 1 < cols.size() ? ",\n" : "\n";
  }
  sql += ")";
  return sql;
}

std::string create_index_sql(Table table) {
  if (table == Table::kMeta) return {};
  const std::string t = table_name(table);
  return "CREATE INDEX " + t + "_time_ns ON " + t + " (time_ns)";
}

void configure_sqlite() {
  // sqlite3_config() must precede sqlite3_initialize(); later calls return SQLITE_MISUSE and
  // change nothing (e.g. a test that opened a database with the plain API first).
  static const int once = sqlite3_config(SQLITE_CONFIG_MEMSTATUS, 0);
  (void)once;
}

std::string file_uri(const std::string& path, const char* mode) {
  std::string uri = "file:";
  static const char* kHex = "0123456789ABCDEF";
  for (const char ch : path) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '%' || c == '?' || c == '#' || c < 0x20 || c >= 0x7F) {
      uri += '%';
      uri += kHex[c >> 4];
      uri += kHex[c & 0xF];
    } else {
      uri += ch;
    }
  }
  uri += "?mode=";
  uri += mode;
  return uri;
}

}  // namespace jt::rec::detail
