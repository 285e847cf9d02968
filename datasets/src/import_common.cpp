// Shared importer pieces (import_internal.hpp), the format dispatch and the atomic write.
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include "import_internal.hpp"
#include "jumptrack/recording/writer.hpp"

namespace jt::rec {
namespace imp {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void split(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    if (comma == std::string_view::npos) {
      out.push_back(line.substr(start));
      return;
    }
    out.push_back(line.substr(start, comma - start));
    start = comma + 1;
  }
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 40;  // keep messages readable when a line is garbage
  std::string t(s.substr(0, kMax));
  if (s.size() > kMax) t += "...";
  return "'" + t + "'";
}

}  // namespace

Result<CsvTable> CsvTable::load(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    return Status::failure(ErrorCode::kBadInput, path + " is a directory: expected a CSV file");
  CsvTable t;
  t.in_ = std::make_unique<std::ifstream>(path, std::ios::binary);
  if (!*t.in_)
    return Status::failure(ErrorCode::kBadInput,
                           "no such file: " + path + " (cannot open it for reading)");
  t.path_ = path;
  t.line_no_ = 0;
  // Header: the first non-blank line.
  auto header = t.fetch();
  if (!header.ok()) return Status(header);
  if (!header.value())
    return Status::failure(
        ErrorCode::kBadInput,
        path + " is empty: expected a header line of column names and data rows");
  std::string_view line(t.line_);
  if (line.compare(0, 3, "\xEF\xBB\xBF") == 0) line.remove_prefix(3);  // UTF-8 BOM
  std::vector<std::string_view> f;
  split(line, f);
  for (auto v : f) t.header_.emplace_back(v);
  t.line_no_ = t.pending_line_;
  const int header_line = t.pending_line_;
  auto first = t.fetch();
  if (!first.ok()) return Status(first);
  if (!first.value())
    return Status::failure(
        ErrorCode::kBadInput,
        path + ":" + std::to_string(header_line) +
            ": header only, no data rows: expected at least one sample after the header");
  t.pending_ = true;
  return t;
}

// Reads up to the next non-blank line into line_ (pending_line_ its number); false at the end.
// A line ends at "\n", "\r\n" or a lone "\r" (old Mac files). Never holds more than
// kMaxLineBytes of a line, nor splits a line into more than kMaxColumns fields.
Result<bool> CsvTable::fetch() {
  std::streambuf* buf = in_->rdbuf();
  using Traits = std::streambuf::traits_type;
  for (;;) {
    line_.clear();
    int c = buf->sbumpc();
    if (c == Traits::eof()) return false;
    ++line_no_;
    std::size_t commas = 0;
    while (c != Traits::eof() && c != '\n' && c != '\r') {
      if (line_.size() >= kMaxLineBytes)
        return Status::failure(ErrorCode::kBadInput,
                               path_ + ":" + std::to_string(line_no_) + ": line longer than " +
                                   std::to_string(kMaxLineBytes) +
                                   " bytes: not a CSV of samples (a binary or damaged file?)");
      if (c == ',' && ++commas >= kMaxColumns)
        return Status::failure(ErrorCode::kBadInput,
                               path_ + ":" + std::to_string(line_no_) + ": more than " +
                                   std::to_string(kMaxColumns) +
                                   " comma-separated fields: not a CSV of samples");
      line_.push_back(static_cast<char>(c));
      c = buf->sbumpc();
    }
    if (c == '\r' && buf->sgetc() == '\n') buf->sbumpc();  // CRLF: one line end
    pending_line_ = line_no_;
    if (std::string_view(line_).find_first_not_of(" \t") != std::string_view::npos) return true;
  }
}

Result<bool> CsvTable::next() {
  if (!pending_) {
    auto more = fetch();
    if (!more.ok()) return more;
    if (!more.value()) return false;
  }
  pending_ = false;
  line_no_ = pending_line_;
  split(line_, fields_);
  if (fields_.size() != header_.size())
    return Status::failure(ErrorCode::kBadInput,
                           path_ + ":" + std::to_string(line_no_) + ": expected " +
                               std::to_string(header_.size()) +
                               " comma-separated fields (as in the header), found " +
                               std::to_string(fields_.size()) + " (a truncated or damaged line?)");
  return true;
}

std::string CsvTable::where(int col) const {
  return path_ + ":" + std::to_string(line_no_) + ": column " + std::to_string(col + 1) + " '" +
         header_[static_cast<std::size_t>(col)] + "': ";
}

Result<double> CsvTable::number_or_nan(int col, bool empty_is_nan) const {
  std::string_view s = field(col);
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  if (s.empty()) {
    if (empty_is_nan) return kNaN;
    return Status::failure(ErrorCode::kBadInput,
                           where(col) + "expected a number, found an empty field");
  }
  if (s.front() == '+') s.remove_prefix(1);  // from_chars refuses a leading '+'
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec == std::errc::result_out_of_range)
    return Status::failure(ErrorCode::kBadInput,
                           where(col) + "number out of range: " + quoted(field(col)));
  if (r.ec != std::errc() || r.ptr != s.data() + s.size())
    return Status::failure(ErrorCode::kBadInput,
                           where(col) + "expected a number, found " + quoted(field(col)));
  if (std::isinf(v))
    return Status::failure(ErrorCode::kBadInput,
                           where(col) +
                               "expected a finite number (or nan for missing data), found " +
                               quoted(field(col)));
  return v;
}

Result<double> CsvTable::number(int col) const {
  auto v = number_or_nan(col);
  if (!v.ok()) return v;
  if (!std::isfinite(v.value()))
    return Status::failure(ErrorCode::kBadInput,
                           where(col) + "expected a finite number, found " + quoted(field(col)) +
                               " (NaN/inf are allowed only in ground-truth columns)");
  return v;
}

Result<std::int64_t> CsvTable::integer(int col) const {
  std::string_view s = field(col);
  while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
  while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
  std::int64_t v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || r.ec != std::errc() || r.ptr != s.data() + s.size())
    return Status::failure(ErrorCode::kBadInput,
                           where(col) + "expected an integer, found " +
                               (s.empty() ? std::string("an empty field") : quoted(field(col))));
  return v;
}

Result<bool> CsvTable::flag01(int col) const {
  const std::string_view s = field(col);
  if (s == "0" || s == "0.0") return false;
  if (s == "1" || s == "1.0") return true;
  return Status::failure(ErrorCode::kBadInput,
                         where(col) + "expected 0 or 1, found " +
                             (s.empty() ? std::string("an empty field") : quoted(s)));
}

Result<std::vector<int>> map_columns(const CsvTable& csv, const std::vector<ColumnWant>& want,
                                     std::string_view format_name) {
  std::vector<int> idx(want.size(), -1);
  std::string known;
  for (const auto& w : want) known += (known.empty() ? "" : ", ") + w.name;
  const auto& h = csv.header();
  for (std::size_t c = 0; c < h.size(); ++c) {
    std::size_t k = 0;
    while (k < want.size() && want[k].name != h[c]) ++k;
    const std::string at = csv.path() + ":1: column " + std::to_string(c + 1) + " '" + h[c] + "'";
    if (k == want.size())
      return Status::failure(
          ErrorCode::kBadInput,
          at + ": unknown column for a " + std::string(format_name) +
              " file; expected only: " + known +
              " (wrong format? `jumptrack import csv` reads files whose header names carry units)");
    if (idx[k] >= 0)
      return Status::failure(ErrorCode::kBadInput, at + ": duplicate column (also column " +
                                                       std::to_string(idx[k] + 1) + ")");
    idx[k] = static_cast<int>(c);
  }
  for (std::size_t k = 0; k < want.size(); ++k)
    if (want[k].required && idx[k] < 0)
      return Status::failure(ErrorCode::kBadInput,
                             csv.path() + ":1: missing column '" + want[k].name + "' for a " +
                                 std::string(format_name) + " file; expected: " + known);
  return idx;
}

std::int64_t seconds_to_ns(double t_s) { return std::llround(t_s * 1e9); }

Result<std::int64_t> time_from_seconds(const CsvTable& csv, int col, double t_s) {
  if (!(std::fabs(t_s) <= kMaxAbsTime_s))
    return Status::failure(ErrorCode::kBadInput,
                           csv.where(col) + "time " + quoted(csv.field(col)) + " s is outside ±" +
                               number_text(kMaxAbsTime_s) +
                               " s (about 127 years; a time in ms or ns in a seconds column?)");
  return seconds_to_ns(t_s);
}

Status check_time_ns(const CsvTable& csv, int col, std::int64_t t_ns) {
  constexpr auto kMaxNs = static_cast<std::int64_t>(kMaxAbsTime_s * 1e9);
  if (t_ns < -kMaxNs || t_ns > kMaxNs)
    return Status::failure(ErrorCode::kBadInput, csv.where(col) + "time " + std::to_string(t_ns) +
                                                     " ns is outside ±" + std::to_string(kMaxNs) +
                                                     " ns (about 127 years)");
  return Status::success();
}

Status check_bound(const CsvTable& csv, int col, double value, const ValueBound& bound) {
  if (std::isnan(value)) return Status::success();  // missing data: the filter skips it
  const auto as_float = static_cast<double>(static_cast<float>(value));
  if (std::isfinite(as_float) && value >= bound.lo && value <= bound.hi) return Status::success();
  return Status::failure(ErrorCode::kBadInput,
                         csv.where(col) + quoted(csv.field(col)) + " is " + number_text(value) +
                             " " + bound.unit + " as " + bound.what + ", outside " +
                             number_text(bound.lo) + " .. " + number_text(bound.hi) + " " +
                             bound.unit + " (" + bound.why + "; docs/import.md#bounds)");
}

Status TimeOrder::check(const CsvTable& csv, int col, std::int64_t t_ns) {
  if (have_ && (t_ns < prev_ns_ || (t_ns == prev_ns_ && !allow_equal_))) {
    const std::string prev = prev_path_ == csv.path()
                                 ? "line " + std::to_string(prev_line_)
                                 : prev_path_ + ":" + std::to_string(prev_line_);
    const std::string what = t_ns < prev_ns_ ? "time goes backwards" : "repeated timestamp";
    return Status::failure(
        ErrorCode::kBadInput,
        csv.where(col) + what + ": " + std::string(csv.field(col)) + " (" + std::to_string(t_ns) +
            " ns) after " + std::to_string(prev_ns_) + " ns at " + prev +
            "; expected increasing timestamps (give files/parts in time order, or fix the file)");
  }
  have_ = true;
  prev_ns_ = t_ns;
  prev_line_ = csv.line();
  prev_path_ = csv.path();
  return Status::success();
}

Status read_imu_row(const CsvTable& csv, const std::vector<int>& columns, const ImuColumns& imu,
                    TimeOrder& order, jt::ImuSample& sample) {
  const auto col = [&](int index) { return columns[static_cast<std::size_t>(index)]; };
  auto ts = csv.number(col(imu.time));
  if (!ts.ok()) return Status(ts);
  sample = jt::ImuSample{};
  auto t_ns = time_from_seconds(csv, col(imu.time), ts.value());
  if (!t_ns.ok()) return Status(t_ns);
  sample.time_ns = t_ns.value();
  if (auto st = order.check(csv, col(imu.time), sample.time_ns); !st.ok()) return st;
  const auto raw = [&](int c) -> Result<double> {
    if (!imu.integer_counts) return csv.number(c);
    auto n = csv.integer(c);
    if (!n.ok()) return Status(n);
    return static_cast<double>(n.value());
  };
  for (int i = 0; i < 3; ++i) {
    auto a = raw(col(imu.accel_x + i));
    if (!a.ok()) return Status(a);
    auto g = raw(col(imu.rate_x + i));
    if (!g.ok()) return Status(g);
    const double a_si = (a.value() - imu.accel_offset[i]) * imu.accel_scale[i];
    const double g_si = (g.value() - imu.rate_offset[i]) * imu.rate_scale[i];
    if (auto st = check_bound(csv, col(imu.accel_x + i), a_si, kAccelBound); !st.ok()) return st;
    if (auto st = check_bound(csv, col(imu.rate_x + i), g_si, kRateBound); !st.ok()) return st;
    sample.accel_sensor_mps2[i] = static_cast<float>(a_si);
    sample.rate_sensor_radps[i] = static_cast<float>(g_si);
  }
  return Status::success();
}

jt::TruthSample unknown_truth(std::int64_t time_ns) {
  jt::TruthSample t;
  t.time_ns = time_ns;
  for (double& v : t.quat) v = kNaN;
  for (int i = 0; i < 3; ++i) {
    t.pos_global_m[i] = kNaN;
    t.vel_global_mps[i] = kNaN;
    t.accel_global_mps2[i] = kNaN;
    t.rate_sensor_radps[i] = kNaN;
  }
  t.at_rest = false;
  return t;
}

std::string file_stem(const std::string& path) {
  return std::filesystem::path(path).stem().string();
}
std::string file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

std::string number_text(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

Status require_one_input(const std::vector<std::string>& inputs, std::string_view format_name) {
  if (inputs.size() == 1) return Status::success();
  if (inputs.empty())
    return Status::failure(ErrorCode::kUsage, std::string(format_name) + ": no input file given");
  return Status::failure(
      ErrorCode::kUsage,
      std::string(format_name) + " takes exactly one input file (one trial = one recording), got " +
          std::to_string(inputs.size()) + ": import each file into its own recording");
}

}  // namespace imp

const char* import_format_name(ImportFormat format) {
  switch (format) {
    case ImportFormat::kPyshoe:
      return "pyshoe";
    case ImportFormat::kXio:
      return "xio";
    case ImportFormat::kBroad:
      return "broad";
    case ImportFormat::kCsv:
      return "csv";
    case ImportFormat::kImutk:
      return "imutk";
  }
  return "?";
}

Result<ImportFormat> parse_import_format(std::string_view name) {
  for (ImportFormat f : {ImportFormat::kPyshoe, ImportFormat::kXio, ImportFormat::kBroad,
                         ImportFormat::kCsv, ImportFormat::kImutk})
    if (name == import_format_name(f)) return f;
  return Status::failure(ErrorCode::kUsage, "unknown import format '" + std::string(name) +
                                                "': expected pyshoe, xio, broad, csv or imutk");
}

Result<ImportData> parse_import(ImportFormat format, const std::vector<std::string>& inputs,
                                const ImportOptions& options) {
  Result<ImportData> r;
  switch (format) {
    case ImportFormat::kPyshoe:
      r = imp::parse_pyshoe(inputs, options);
      break;
    case ImportFormat::kXio:
      r = imp::parse_xio(inputs);
      break;
    case ImportFormat::kBroad:
      r = imp::parse_broad(inputs);
      break;
    case ImportFormat::kCsv:
      r = imp::parse_csv(inputs, options);
      break;
    case ImportFormat::kImutk:
      r = imp::parse_imutk(inputs);
      break;
  }
  if (!r.ok()) return r;
  // Common keys first, so that a dataset cannot forget them.
  std::vector<std::pair<std::string, std::string>> meta = {
      {meta_key::kSource, source::kImport}, {meta_key::kImportFormat, import_format_name(format)}};
  bool has_files = false;  // BROAD lists the parts a directory expanded to
  for (const auto& kv : r.value().meta) has_files = has_files || kv.first == meta_key::kImportFiles;
  std::string files;
  for (const auto& in : inputs) files += (files.empty() ? "" : "; ") + imp::file_name(in);
  if (!has_files) meta.emplace_back(meta_key::kImportFiles, files);
  for (auto& kv : r.value().meta) meta.push_back(std::move(kv));
  r.value().meta = std::move(meta);
  return r;
}

void set_import_meta(ImportData& data, std::string_view key, std::string_view value) {
  for (auto& kv : data.meta)
    if (kv.first == key) {
      kv.second = std::string(value);
      return;
    }
  data.meta.emplace_back(std::string(key), std::string(value));
}

ImportSummary summarize_import(const ImportData& data) {
  ImportSummary s;
  s.samples = static_cast<std::int64_t>(data.imu.size());
  s.truth_rows = static_cast<std::int64_t>(data.truth.size());
  if (data.imu.size() < 2) return s;
  std::vector<double> dt;
  dt.reserve(data.imu.size() - 1);
  for (std::size_t i = 1; i < data.imu.size(); ++i) {
    const std::int64_t d = data.imu[i].time_ns - data.imu[i - 1].time_ns;
    if (d == 0) ++s.zero_dt;
    dt.push_back(static_cast<double>(d) * 1e-9);
  }
  s.duration_s = static_cast<double>(data.imu.back().time_ns - data.imu.front().time_ns) * 1e-9;
  s.mean_rate_hz = s.duration_s > 0.0 ? static_cast<double>(s.samples - 1) / s.duration_s : 0.0;
  s.dt_min_s = *std::min_element(dt.begin(), dt.end());
  s.dt_max_s = *std::max_element(dt.begin(), dt.end());
  std::nth_element(dt.begin(), dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2), dt.end());
  s.dt_median_s = dt[dt.size() / 2];
  return s;
}

namespace {

Status write_file(const ImportData& data, const std::string& path, bool overwrite,
                  const std::vector<std::string>& inputs) {
  WriterOptions o;
  o.mode = overwrite ? OpenMode::kOverwrite : OpenMode::kCreateNew;
  o.atomic = true;  // a temporary next to `path`, moved into place by close() (atomic_file.hpp)
  o.inputs = inputs;
  o.batch_rows = 16384;
  RecordingWriter w;  // destroyed without a successful close(): the temporary is removed
  if (auto s = w.open(path, o); !s.ok()) return s;
  for (const auto& kv : data.meta)
    if (auto s = w.set_meta(kv.first, kv.second); !s.ok()) return s;
  for (const auto& x : data.imu)
    if (auto s = w.add_imu(x); !s.ok()) return s;
  for (const auto& x : data.truth)
    if (auto s = w.add_truth(x); !s.ok()) return s;
  return w.close();
}

}  // namespace

Status write_import(const ImportData& data, const std::string& out_path, bool overwrite,
                    const std::vector<std::string>& inputs) {
  if (data.imu.empty())
    return Status::failure(ErrorCode::kBadInput,
                           "nothing to write to " + out_path + ": no IMU samples");
  return write_file(data, out_path, overwrite, inputs);
}

}  // namespace jt::rec
