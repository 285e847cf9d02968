// The real GpiodApi over libgpiod 1.6 (docs/hal.md#linux-bus-apis), or ENOSYS stubs when jt_hal is
// built without it (hal/CMakeLists.txt sets JT_HAVE_LIBGPIOD).
#include <time.h>

#include <cerrno>

#include "jumptrack/hal/data_ready.hpp"

#if JT_HAVE_LIBGPIOD
#include <gpiod.h>
#endif

namespace jt::hal {
namespace {

#if JT_HAVE_LIBGPIOD
static_assert(kGpiodFlagBiasDisable == GPIOD_LINE_REQUEST_FLAG_BIAS_DISABLE, "gpiod.h");
static_assert(kGpiodFlagBiasPullDown == GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_DOWN, "gpiod.h");
static_assert(kGpiodFlagBiasPullUp == GPIOD_LINE_REQUEST_FLAG_BIAS_PULL_UP, "gpiod.h");

class Libgpiod final : public GpiodApi {
 public:
  gpiod_chip* chip_open_lookup(const char* descr, int& err) override {
    gpiod_chip* c = gpiod_chip_open_lookup(descr);
    err = c == nullptr ? errno : 0;
    return c;
  }
  gpiod_line* chip_get_line(gpiod_chip* chip, std::uint32_t offset, int& err) override {
    gpiod_line* l = gpiod_chip_get_line(chip, offset);
    err = l == nullptr ? errno : 0;
    return l;
  }
  int line_request_edge_events(gpiod_line* line, EdgeKind edge, const char* consumer,
                               int flags) override {
    const int r = edge == EdgeKind::kRising
                      ? gpiod_line_request_rising_edge_events_flags(line, consumer, flags)
                      : gpiod_line_request_falling_edge_events_flags(line, consumer, flags);
    return r < 0 ? -errno : 0;
  }
  int line_event_wait(gpiod_line* line, const timespec& timeout) override {
    const int r = gpiod_line_event_wait(line, &timeout);
    return r < 0 ? -errno : r;
  }
  int line_event_read(gpiod_line* line, std::int64_t& ts_ns) override {
    gpiod_line_event ev{};
    if (gpiod_line_event_read(line, &ev) < 0) return -errno;
    ts_ns = static_cast<std::int64_t>(ev.ts.tv_sec) * 1000000000 + ev.ts.tv_nsec;
    return 0;
  }
  void line_release(gpiod_line* line) override { gpiod_line_release(line); }
  void chip_close(gpiod_chip* chip) override { gpiod_chip_close(chip); }
};
#else
class Libgpiod final : public GpiodApi {
 public:
  gpiod_chip* chip_open_lookup(const char*, int& err) override {
    err = ENOSYS;
    return nullptr;
  }
  gpiod_line* chip_get_line(gpiod_chip*, std::uint32_t, int& err) override {
    err = ENOSYS;
    return nullptr;
  }
  int line_request_edge_events(gpiod_line*, EdgeKind, const char*, int) override { return -ENOSYS; }
  int line_event_wait(gpiod_line*, const timespec&) override { return -ENOSYS; }
  int line_event_read(gpiod_line*, std::int64_t&) override { return -ENOSYS; }
  void line_release(gpiod_line*) override {}
  void chip_close(gpiod_chip*) override {}
};
#endif

}  // namespace

GpiodApi& libgpiod_api() {
  static Libgpiod api;
  return api;
}

bool have_libgpiod() { return JT_HAVE_LIBGPIOD != 0; }

}  // namespace jt::hal
