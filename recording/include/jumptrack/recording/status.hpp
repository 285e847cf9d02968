// Status and Result: how every recording function reports success or a readable error.
// No exception crosses this library's API; a failed call says what went wrong and how to fix it.
#pragma once

#include "jumptrack/core/result.hpp"

namespace jt::rec {

/// jt::Status and jt::Result (core/result.hpp): on failure `message` names the file, table or
/// column, what was expected and what was found, and what to do about it.
using jt::Result;
using jt::Status;

}  // namespace jt::rec
