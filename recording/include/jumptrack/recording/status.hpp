// Status and Result: how every recording function reports success or a readable error.
// No exception crosses this library's API; a failed call says what went wrong and how to fix it.
#pragma once

#include <string>
#include <utility>

namespace jt::rec {

/// Outcome of a call. On failure `message` names the file, table/column, what was expected and
/// what was found, and what to do about it.
struct [[nodiscard]] Status {
  bool ok = true;
  std::string message;

  static Status success() { return Status{}; }
  static Status failure(std::string why) { return Status{false, std::move(why)}; }
  explicit operator bool() const { return ok; }
};

/// A value or an error. When `ok` is false, `value` is default-constructed and must not be used.
template <class T>
struct [[nodiscard]] Result : Status {
  T value{};

  Result() = default;
  Result(T v) : Status{}, value(std::move(v)) {}        // NOLINT: implicit on purpose
  Result(Status failed) : Status(std::move(failed)) {}  // NOLINT: implicit on purpose
};

}  // namespace jt::rec
