#include <cstdio>

#include "commands.hpp"

namespace jt::cli {

int exit_code(const Status& status) {
  switch (status.code) {
    case ErrorCode::kOk:
      return kExitOk;
    case ErrorCode::kFailed:
      return kExitFailed;
    case ErrorCode::kUsage:
      return kExitUsage;
    case ErrorCode::kBadInput:
      return kExitBadInput;
    case ErrorCode::kOutputRefused:
      return kExitOutputRefused;
    case ErrorCode::kWriteFailed:
      return kExitWriteFailed;
    default:
      return kExitDevice;  // the HAL's structured causes
  }
}

int fail(const std::string& message) {
  std::fprintf(stderr, "jumptrack: %s\n", message.c_str());
  return kExitFailed;
}

int fail_usage(const std::string& message) {
  return fail(Status::failure(ErrorCode::kUsage, message));
}

int fail(const Status& status) {
  std::fprintf(stderr, "jumptrack: %s\n", status.message().c_str());
  return exit_code(status);
}

std::optional<app::AppConfig> config_or_report(const std::string& path,
                                               const std::vector<std::string>& overrides) {
  if (path.empty() && overrides.empty()) return app::AppConfig{};
  auto c = app::load_config(path, overrides);
  if (!c.ok()) {
    fail(Status::failure(ErrorCode::kUsage, c.message()));
    return std::nullopt;
  }
  return c.value();
}

void add_set_option(CLI::App* sub, std::vector<std::string>& overrides) {
  sub->add_option("--set", overrides,
                  "KEY=VALUE: override one configuration key after --config, e.g. --set "
                  "rest_detector.threshold=1e7 "
                  "(repeatable; the value in TOML syntax; docs/configuration.md lists the keys)")
      ->type_name("KEY=VALUE")
      ->allow_extra_args(false);
}

}  // namespace jt::cli
