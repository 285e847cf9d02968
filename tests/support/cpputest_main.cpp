#include <cstdio>

#include "shared_data.hpp"

#include <CppUTest/CommandLineTestRunner.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>
#include <CppUTest/TestPlugin.h>
#include <CppUTest/TestRegistry.h>

namespace {
// Counts the tests that ran and those need_shared_data() skipped (shared_data.hpp).
class SkipCounter : public TestPlugin {
 public:
  SkipCounter() : TestPlugin("jt-skip-counter") {}
  void preTestAction(UtestShell&, TestResult&) override { (void)jt::test::take_skipped_mark(); }
  void postTestAction(UtestShell&, TestResult&) override {
    ++ran;
    if (jt::test::take_skipped_mark()) ++skipped;
  }
  int ran = 0;
  int skipped = 0;
};
}  // namespace

// Exit 77 (ctest: "Skipped") when every test that ran was skipped for missing shared data, so a
// group without its data does not count as passed
// (docs/building.md#tests-that-need-the-shared-data).
int main(int argc, char** argv) {
  // The tests run threads (filter's writer, run's real-time, logger and smoother threads), and
  // CppUTest's default new/delete overloads keep the leak detector's books without a lock: a
  // DatasetTargets run once failed with "Deallocating non-allocated memory" and a SEGFAULT.
  MemoryLeakWarningPlugin::turnOnThreadSafeNewDeleteOverloads();
  SkipCounter counter;
  TestRegistry::getCurrentRegistry()->installPlugin(&counter);
  const int failures = CommandLineTestRunner::RunAllTests(argc, argv);
  TestRegistry::getCurrentRegistry()->removePluginByName(counter.getName());
  if (failures != 0) return 1;
  if (counter.ran > 0 && counter.skipped == counter.ran) {
    std::printf("all %d test(s) skipped: the shared data are absent\n", counter.ran);
    return jt::test::kSkipExitCode;
  }
  if (counter.skipped > 0)
    std::printf("%d of %d test(s) skipped: the shared data are absent\n", counter.skipped,
                counter.ran);
  return 0;
}
