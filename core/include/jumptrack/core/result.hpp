// Status and Result of the offline and host-side libraries (calibration fit, Allan deviation,
// simulator, recordings): no exception crosses their APIs; a failed call says what was wrong
// (file, key or value, expected against found) and what to do about it. The per-sample code of
// core/ and hal/ returns status codes instead (hal::Status, FilterStatus).
#pragma once

#include <string>
#include <utility>

namespace jt {

/// Outcome of a call. On failure `message` names the problem and the fix.
struct [[nodiscard]] Status {
  bool ok = true;
  std::string message;

  static Status success() { return Status{}; }
  static Status failure(std::string why) { return Status{false, std::move(why)}; }
  explicit operator bool() const { return ok; }
};

/// A value or an error. When `ok` is false, `value` is default-constructed and must not be used.
template <class T> struct [[nodiscard]] Result : Status {
  T value{};

  Result() = default;
  Result(T v) : Status{}, value(std::move(v)) {}        // NOLINT: implicit on purpose
  Result(Status failed) : Status(std::move(failed)) {}  // NOLINT: implicit on purpose
};

}  // namespace jt
