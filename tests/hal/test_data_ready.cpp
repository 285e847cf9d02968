// Data-ready sources: GpiodDataReady over a fake libgpiod seam (chip name, offset, edge, bias
// flags with the values of /usr/include/gpiod.h 1.6, consumer, timeout timespec, kernel
// timestamps, draining, error lines) and TimerDataReady over a fake clock.
#include <time.h>

#include <cerrno>
#include <cstdint>
#include <string>
#include <vector>

#include "chip_rig.hpp"
#include "jumptrack/hal/data_ready.hpp"

// Last: its operator-new macros must not reach the standard headers.
#include <CppUTest/TestHarness.h>

using namespace jt::hal;
using jt::hal::test::message;

namespace {

// Distinct addresses that stand for the opaque libgpiod objects.
char g_chip_token;
char g_line_token;

class FakeGpiod final : public GpiodApi {
 public:
  // Script
  int open_errno = 0;
  int line_errno = 0;
  int request_errno = 0;
  int wait_errno = 0;
  std::vector<std::int64_t> pending_ns;  ///< queued edges, oldest first

  // Record
  std::string opened;
  std::uint32_t offset = 0xFFFF;
  EdgeKind edge = EdgeKind::kRising;
  std::string consumer;
  int flags = -1;
  std::vector<timespec> waits;
  int released = 0;
  int closed = 0;

  gpiod_chip* chip_open_lookup(const char* descr, int& err) override {
    opened = descr;
    err = open_errno;
    return open_errno != 0 ? nullptr : reinterpret_cast<gpiod_chip*>(&g_chip_token);
  }
  gpiod_line* chip_get_line(gpiod_chip* chip, std::uint32_t off, int& err) override {
    CHECK_TRUE(chip == reinterpret_cast<gpiod_chip*>(&g_chip_token));
    offset = off;
    err = line_errno;
    return line_errno != 0 ? nullptr : reinterpret_cast<gpiod_line*>(&g_line_token);
  }
  int line_request_edge_events(gpiod_line*, EdgeKind e, const char* c, int f) override {
    edge = e;
    consumer = c;
    flags = f;
    return -request_errno;
  }
  int line_event_wait(gpiod_line*, const timespec& timeout) override {
    waits.push_back(timeout);
    if (wait_errno != 0) return -wait_errno;
    return pending_ns.empty() ? 0 : 1;
  }
  int line_event_read(gpiod_line*, std::int64_t& ts_ns) override {
    if (pending_ns.empty()) return -EAGAIN;
    ts_ns = pending_ns.front();
    pending_ns.erase(pending_ns.begin());
    return 0;
  }
  void line_release(gpiod_line*) override { ++released; }
  void chip_close(gpiod_chip*) override { ++closed; }
};

DataReadyConfig line24(BiasKind bias = BiasKind::kAsIs, EdgeKind edge = EdgeKind::kRising) {
  DataReadyConfig c;
  const char name[] = "gpiochip0";
  for (unsigned i = 0; i < sizeof name; ++i) c.gpio_chip[i] = name[i];
  c.line_offset = 24;
  c.edge = edge;
  c.bias = bias;
  return c;
}

class FakeClock final : public MonotonicClock {
 public:
  std::int64_t now = 1000;
  std::vector<std::int64_t> sleeps;
  std::int64_t now_ns() override { return now; }
  void sleep_until_ns(std::int64_t t) override {
    sleeps.push_back(t);
    if (t > now) now = t;
  }
};

}  // namespace

TEST_GROUP(HalGpiodDataReady){};

TEST(HalGpiodDataReady, RequestsTheConfiguredLineEdgeBiasAndConsumer) {
  FakeGpiod api;
  GpiodDataReady dr(api, line24(BiasKind::kPullUp, EdgeKind::kFalling));
  CHECK_TRUE(dr.open().ok());
  STRCMP_EQUAL("gpiochip0", api.opened.c_str());
  LONGS_EQUAL(24, api.offset);
  CHECK_TRUE(api.edge == EdgeKind::kFalling);
  STRCMP_EQUAL("jumptrack", api.consumer.c_str());
  LONGS_EQUAL(1 << 5, api.flags);  // GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP = GPIOD_BIT(5)
  dr.close();
  LONGS_EQUAL(1, api.released);
  LONGS_EQUAL(1, api.closed);
}

TEST(HalGpiodDataReady, BiasFlagsMatchGpiodH) {
  const BiasKind kinds[] = {BiasKind::kAsIs, BiasKind::kDisabled, BiasKind::kPullDown,
                            BiasKind::kPullUp};
  const int want[] = {0, 1 << 3, 1 << 4, 1 << 5};  // gpiod.h: BIAS_DISABLE / PULL_DOWN / PULL_UP
  for (int i = 0; i < 4; ++i) {
    FakeGpiod api;
    GpiodDataReady dr(api, line24(kinds[i]));
    CHECK_TRUE(dr.open().ok());
    LONGS_EQUAL(want[i], api.flags);
    CHECK_TRUE(api.edge == EdgeKind::kRising);
  }
}

TEST(HalGpiodDataReady, OpenErrorsNameChipLineAndTheSetting) {
  {
    FakeGpiod api;
    api.open_errno = ENOENT;
    GpiodDataReady dr(api, line24());
    const Status s = dr.open();
    STRCMP_EQUAL(
        "cannot open gpiochip0: No such file or directory (errno 2); check [device.data_ready] "
        "gpio_chip",
        message(s).c_str());
  }
  {
    FakeGpiod api;
    api.line_errno = EINVAL;
    DataReadyConfig c = line24();
    c.line_offset = 99;
    GpiodDataReady dr(api, c);
    const Status s = dr.open();
    STRCMP_EQUAL(
        "gpiochip0 has no line 99: Invalid argument (errno 22); check [device.data_ready] "
        "line_offset",
        message(s).c_str());
    LONGS_EQUAL(1, api.closed);  // the chip is not leaked
  }
  {
    FakeGpiod api;
    api.request_errno = EBUSY;
    GpiodDataReady dr(api, line24());
    const Status s = dr.open();
    STRCMP_EQUAL(
        "cannot request edge events on line 24 of gpiochip0: Device or resource busy (errno 16); "
        "check that no other program holds the line and [device.data_ready] line_offset / bias",
        message(s).c_str());
    CHECK_FALSE(dr.is_open());
  }
}

TEST(HalGpiodDataReady, TimeoutIsATimespecAndNotAnError) {
  FakeGpiod api;
  GpiodDataReady dr(api, line24());
  CHECK_TRUE(dr.open().ok());
  std::int64_t t = -1;
  bool timed_out = false;
  CHECK_TRUE(dr.wait(1500, t, timed_out).ok());
  CHECK_TRUE(timed_out);
  LONGS_EQUAL(-1, t);
  LONGS_EQUAL(1, api.waits.size());
  LONGS_EQUAL(1, api.waits[0].tv_sec);
  LONGS_EQUAL(500000000, api.waits[0].tv_nsec);
}

TEST(HalGpiodDataReady, ReturnsTheNewestKernelTimestampAndDrainsTheQueue) {
  FakeGpiod api;
  GpiodDataReady dr(api, line24());
  CHECK_TRUE(dr.open().ok());
  api.pending_ns = {5000000, 6000000, 7000000};  // a late reader: three edges queued
  std::int64_t t = 0;
  bool timed_out = true;
  CHECK_TRUE(dr.wait(100, t, timed_out).ok());
  CHECK_FALSE(timed_out);
  LONGS_EQUAL(7000000, t);
  CHECK_TRUE(api.pending_ns.empty());
  // After the first, the drain polls with a zero timeout.
  LONGS_EQUAL(100000000, api.waits[0].tv_nsec);
  LONGS_EQUAL(0, api.waits.back().tv_sec);
  LONGS_EQUAL(0, api.waits.back().tv_nsec);
}

TEST(HalGpiodDataReady, EdgesPerWaitCountsEdges) {
  FakeGpiod api;
  GpiodDataReady dr(api, line24(), 4);
  CHECK_TRUE(dr.open().ok());
  api.pending_ns = {1, 2, 3};
  std::int64_t t = 0;
  bool timed_out = false;
  CHECK_TRUE(dr.wait(10, t, timed_out).ok());
  CHECK_TRUE(timed_out);  // only three of four edges came
  api.pending_ns = {11, 12, 13, 14};
  CHECK_TRUE(dr.wait(10, t, timed_out).ok());
  CHECK_FALSE(timed_out);
  LONGS_EQUAL(14, t);
}

TEST(HalGpiodDataReady, WaitErrorAndUnopenedLine) {
  FakeGpiod api;
  GpiodDataReady dr(api, line24());
  std::int64_t t = 0;
  bool timed_out = false;
  CHECK_TRUE(dr.wait(10, t, timed_out).err == EBADF);
  CHECK_TRUE(dr.open().ok());
  api.wait_errno = EINTR;
  const Status s = dr.wait(10, t, timed_out);
  STRCMP_EQUAL(
      "waiting for an edge on line 24 of gpiochip0 failed: Interrupted system call (errno 4)",
      message(s).c_str());
}

TEST_GROUP(HalTimerDataReady){};

TEST(HalTimerDataReady, TicksOnAnAbsoluteGrid) {
  FakeClock clock;
  TimerDataReady dr(clock, 8000000);  // watermark 8 at 1 kHz
  std::int64_t t = 0;
  bool timed_out = true;
  CHECK_TRUE(dr.wait(100, t, timed_out).ok());
  CHECK_FALSE(timed_out);
  LONGS_EQUAL(8001000, t);
  clock.now += 3000000;  // the reader took 3 ms: the next tick stays on the grid
  CHECK_TRUE(dr.wait(100, t, timed_out).ok());
  LONGS_EQUAL(16001000, t);
  LONGS_EQUAL(16001000, clock.sleeps.back());
}

TEST(HalTimerDataReady, ALateReaderReanchorsInsteadOfBursting) {
  FakeClock clock;
  TimerDataReady dr(clock, 1000000);
  std::int64_t t = 0;
  bool timed_out = false;
  CHECK_TRUE(dr.wait(100, t, timed_out).ok());
  LONGS_EQUAL(1001000, t);
  clock.now += 50000000;  // 50 periods late
  CHECK_TRUE(dr.wait(100, t, timed_out).ok());
  LONGS_EQUAL(clock.now, t);
  LONGS_EQUAL(51001000 + 1000000, t);
}

TEST(HalTimerDataReady, PeriodLongerThanTheTimeoutTimesOut) {
  FakeClock clock;
  TimerDataReady dr(clock, 500000000);
  std::int64_t t = 0;
  bool timed_out = false;
  CHECK_TRUE(dr.wait(100, t, timed_out).ok());
  CHECK_TRUE(timed_out);
  LONGS_EQUAL(1000 + 100000000, clock.now);
}
