// Tests that read the shared recordings (../shared/data): skipped, not passed, when the folder
// is absent; a failure when JT_REQUIRE_SHARED_DATA=1 (CI). See
// docs/building.md#tests-that-need-the-shared-data.
#pragma once

#include <string>

namespace jt::test {

/// The shared recordings folder: $JT_SHARED_DATA_DIR when set and not empty, else the build's
/// default (../shared/data next to the source tree).
std::string shared_data_dir();

/// True when `path` (a file or folder) exists. Otherwise the current test is marked skipped
/// (the caller returns at once) or, with JT_REQUIRE_SHARED_DATA=1, fails naming the path.
bool need_shared_data(const std::string& path);

/// Whether need_shared_data() skipped the current test; clears the mark (cpputest_main.cpp
/// calls it after each test).
bool take_skipped_mark();

/// The exit code ctest maps to "Skipped" (SKIP_RETURN_CODE in cmake/JumptrackTesting.cmake).
constexpr int kSkipExitCode = 77;

}  // namespace jt::test
