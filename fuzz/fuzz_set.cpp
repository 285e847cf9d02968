// Fuzz target of the command line's --set KEY=VALUE overrides (parse_config with overrides, as
// load_config(path, overrides) applies them): each input line is one --set argument, applied
// over the defaults. A configuration that results writes back to TOML that parses again.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "jumptrack/app/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> overrides;
  std::string_view rest(reinterpret_cast<const char*>(data), size);
  for (;;) {
    const std::size_t nl = rest.find('\n');
    overrides.emplace_back(rest.substr(0, nl));
    if (nl == std::string_view::npos) break;
    rest.remove_prefix(nl + 1);
  }
  const auto config = jt::app::parse_config("", "defaults", overrides);
  if (config.ok()) {
    const auto reparsed = jt::app::parse_config(jt::app::to_toml(config.value()), "again.toml");
    jt::fuzz::require(reparsed.ok(), "to_toml() after --set parses again", reparsed.message());
  } else {
    jt::fuzz::require(!config.message().empty(), "a refused --set says why");
  }
  return 0;
}
