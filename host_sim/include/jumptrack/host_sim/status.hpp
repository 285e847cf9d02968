// Status and Result of the simulator's API: no exception crosses it; a failed call says what
// was wrong (the bad value) and what would be accepted.
#pragma once

#include "jumptrack/core/result.hpp"

namespace jt::sim {

/// jt::Status and jt::Result (core/result.hpp): on failure `message` names the bad value and
/// what would be accepted.
using jt::Result;
using jt::Status;

}  // namespace jt::sim
