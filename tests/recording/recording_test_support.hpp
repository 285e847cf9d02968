// Helpers shared by the recording tests: a temporary directory and sample data.
#pragma once

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "jumptrack/core/truth.hpp"
#include "jumptrack/core/imu_sample.hpp"
#include "jumptrack/recording/rows.hpp"
#include "jumptrack/recording/status.hpp"

/// Checks a Status (or Result) and shows its message when it failed.
#define CHECK_OK(expr)                         \
  do {                                         \
    const ::jt::rec::Status s_ = (expr);       \
    CHECK_TEXT(s_.ok(), s_.message().c_str()); \
  } while (0)

namespace jt::rec::test {

/// A fresh directory under $TMPDIR (or /tmp), removed on destruction.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string templ =
        std::string(base != nullptr && *base != '\0' ? base : "/tmp") + "/jt_recording_test_XXXXXX";
    std::vector<char> buf(templ.begin(), templ.end());
    buf.push_back('\0');
    const char* made = mkdtemp(buf.data());
    path_ = made != nullptr ? made : "";
  }
  ~TempDir() {
    std::error_code ec;
    if (!path_.empty()) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string file(const std::string& name) const { return path_ + "/" + name; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
inline constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

/// Equal as values, with NaN equal to NaN.
inline bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

// The generators are defined out of line, in one translation unit, so that every call runs the
// same machine code: with FMA contraction (aarch64 -O2) inlined copies could round differently.

/// IMU samples covering NaN, saturation and gap flags, and unknown temperature.
jt::ImuSample imu_sample(int i);
/// Truth samples with NaN, non-representable decimals and denormal-adjacent values.
jt::TruthSample truth_sample(int i);
/// Estimate rows with NaN states and variances and status words using the high bit.
EstimateRow estimate_row(int i);

}  // namespace jt::rec::test
