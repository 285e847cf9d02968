// Fuzz target of the TOML configuration (jt::app::parse_config, what load_config() and every
// --config read): the input is the file's text. A configuration that parses writes back
// (to_toml) to a text that parses again: the recordings store it in meta.config_toml.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "jumptrack/app/config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto config = jt::app::parse_config(text, "fuzz.toml");
  if (config.ok()) {
    const std::string again = jt::app::to_toml(config.value());
    const auto reparsed = jt::app::parse_config(again, "fuzz-again.toml");
    jt::fuzz::require(reparsed.ok(), "to_toml() of a valid configuration parses again",
                      reparsed.message());
  } else {
    jt::fuzz::require(!config.message().empty(), "a refused configuration says why");
  }
  return 0;
}
