// Status and Result of the simulator's API: no exception crosses it; a failed call says what
// was wrong (the bad value) and what would be accepted.
#pragma once

#include <string>
#include <utility>

namespace jt::sim {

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

}  // namespace jt::sim
