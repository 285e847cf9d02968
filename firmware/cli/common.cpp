#include <cstdio>

#include "commands.hpp"

namespace jt::cli {

int fail(const std::string& message) {
  std::fprintf(stderr, "jumptrack: %s\n", message.c_str());
  return 1;
}

std::optional<app::AppConfig> config_or_report(const std::string& path,
                                               const std::vector<std::string>& overrides) {
  if (path.empty() && overrides.empty()) return app::AppConfig{};
  auto c = app::load_config(path, overrides);
  if (!c.ok()) {
    fail(c.message());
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
