#include "shared_data.hpp"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <system_error>

// Last: CppUTest redefines new/malloc for leak detection.
#include <CppUTest/TestHarness.h>

namespace jt::test {
namespace {
// Set by need_shared_data() during a test, read and cleared by take_skipped_mark().
bool g_current_test_skipped = false;

bool env_is(const char* name, const char* value) {
  const char* v = std::getenv(name);
  return v != nullptr && std::strcmp(v, value) == 0;
}
}  // namespace

std::string shared_data_dir() {
  const char* env = std::getenv("JT_SHARED_DATA_DIR");
  if (env != nullptr && *env != '\0') return env;
  return JT_SHARED_DATA_DIR;
}

bool need_shared_data(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) return true;
  if (env_is("JT_REQUIRE_SHARED_DATA", "1")) {
    const std::string msg = "JT_REQUIRE_SHARED_DATA=1 but " + path +
                            " is absent (the shared data folder " + shared_data_dir() + ")";
    FAIL(msg.c_str());
  }
  std::printf("\n  SKIPPED: %s is absent (the shared data folder %s is not here)\n", path.c_str(),
              shared_data_dir().c_str());
  g_current_test_skipped = true;
  return false;
}

bool take_skipped_mark() {
  const bool skipped = g_current_test_skipped;
  g_current_test_skipped = false;
  return skipped;
}

}  // namespace jt::test
