#include "jumptrack/app/board_files.hpp"

#include <dirent.h>
#include <sys/statvfs.h>

#include <cctype>
#include <cstdio>
#include <fstream>

#include "jumptrack/hal/chip_source.hpp"

namespace jt::app {

std::string boot_id8(const std::string& boot_id_path) {
  std::ifstream f(boot_id_path);
  std::string id;
  if (!(f >> id)) return "nobootid";
  std::string hex;
  for (char c : id)
    if (std::isxdigit(static_cast<unsigned char>(c)) && hex.size() < 8) hex += c;
  return hex.size() == 8 ? hex : "nobootid";
}

int run_counter(const std::string& name) {
  // run-XXXXXXXX-NNNN.db
  if (name.size() < 12 || name.rfind("run-", 0) != 0 ||
      name.compare(name.size() - 3, 3, ".db") != 0)
    return -1;
  const std::size_t dash = name.rfind('-');
  if (dash == std::string::npos || dash < 4) return -1;
  const std::string digits = name.substr(dash + 1, name.size() - 3 - dash - 1);
  if (digits.empty() || digits.size() > 9) return -1;
  for (char c : digits)
    if (!std::isdigit(static_cast<unsigned char>(c))) return -1;
  return std::stoi(digits);
}

std::string run_name(const std::string& dir, const std::string& id, int counter) {
  char name[64];
  std::snprintf(name, sizeof name, "run-%s-%04d.db", id.c_str(), counter);
  return (dir.empty() || dir.back() == '/' ? dir : dir + "/") + name;
}

std::string next_run_name(const std::string& dir, const std::string& id) {
  int highest = 0;
  if (DIR* d = opendir(dir.empty() ? "." : dir.c_str())) {
    while (const dirent* e = readdir(d)) highest = std::max(highest, run_counter(e->d_name));
    closedir(d);
  }
  return run_name(dir, id, highest + 1);
}

Result<std::uint64_t> free_bytes(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "."
                          : slash == 0               ? "/"
                                                     : path.substr(0, slash);
  struct statvfs st {};
  if (statvfs(dir.c_str(), &st) != 0)
    return Status::failure(
        dir + ": cannot check the free space (statvfs failed): does the log directory exist?");
  return static_cast<std::uint64_t>(st.f_bavail) * static_cast<std::uint64_t>(st.f_frsize);
}

Status check_free_space(const std::string& path, double min_free_mb) {
  auto free = free_bytes(path);
  if (!free.ok()) return Status::failure(free.message());
  const double free_mb = static_cast<double>(free.value()) / 1e6;
  if (free_mb < min_free_mb) {
    char text[256];
    std::snprintf(text, sizeof text,
                  "only %.1f MB free, below log.min_free_mb = %.1f MB: free some space "
                  "(old recordings) or lower log.min_free_mb",
                  free_mb, min_free_mb);
    return Status::failure(path + ": " + text);
  }
  return Status::success();
}

namespace {
/// Owns the chip source's storage (bus, data-ready, driver built in place by make_chip_source,
/// pointing at each other: it must not move, so it lives on the heap from start-up on).
class DeviceSource final : public hal::ImuSource {
 public:
  hal::ChipSourceStorage storage;
  hal::ImuSource* chip = nullptr;

  hal::Status start() override { return chip->start(); }
  hal::Status read(jt::ImuSample* out, std::uint16_t capacity, std::int32_t timeout_ms,
                   hal::SourceRead& result) override {
    return chip->read(out, capacity, timeout_ms, result);
  }
  bool poll_event(hal::SourceEvent& event) override { return chip->poll_event(event); }
  double nominal_rate_hz() const override { return chip->nominal_rate_hz(); }
  const char* name() const override { return chip->name(); }
  std::uint64_t lost_samples() const override { return chip->lost_samples(); }
};
}  // namespace

Result<std::unique_ptr<hal::ImuSource>> open_device_source(const hal::DeviceConfig& device) {
  auto source = std::make_unique<DeviceSource>();
  hal::Status error;
  source->chip = hal::make_chip_source(device, source->storage, error);
  if (source->chip == nullptr) {
    char line[512];
    Status failed = error;  // the HAL's cause stays (exit 6), with the hint in the text
    failed.text = std::string(hal::format_status(error, line, sizeof line)) +
                  " (docs/board-setup.md: wiring, enabling spidev / i2c-dev, device permissions)";
    return failed;
  }
  return std::unique_ptr<hal::ImuSource>(std::move(source));
}

}  // namespace jt::app
