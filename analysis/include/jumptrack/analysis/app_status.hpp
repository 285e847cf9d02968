// Result type of the host-side application code: a value or a message that names the
// problem and the fix. (core/ and hal/ return status codes instead.)
#pragma once

#include <optional>
#include <string>
#include <utility>

namespace jt::app {

struct Error {
  std::string message;
};

template <typename T> class Result {
 public:
  Result(T value) : value_(std::move(value)) {}  // NOLINT: implicit by design
  Result(Error error) : error_(std::move(error.message)) {}  // NOLINT
  bool ok() const { return value_.has_value(); }
  const T& value() const { return *value_; }
  T& value() { return *value_; }
  const std::string& error() const { return error_; }

 private:
  std::optional<T> value_;
  std::string error_;
};

struct Unit {};
using Status = Result<Unit>;
inline Status ok_status() { return Unit{}; }

}  // namespace jt::app
