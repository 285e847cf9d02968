// Status and Result of the host-side application code are jt::Status and jt::Result<T>
// (core/result.hpp): on failure message() names the problem, where it is (file:line of a
// configuration file) and the fix.
#pragma once

#include "jumptrack/core/result.hpp"

namespace jt::app {

using jt::Result;
using jt::Status;

}  // namespace jt::app
