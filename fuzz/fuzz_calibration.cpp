// Fuzz target of the calibration file (jt::app::parse_calibration, what load_calibration() and
// `filter --calibration` read): the input is the file's text. A record that parses writes back
// (calibration_to_toml) to a text that parses again.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "jumptrack/app/calibration_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const auto record = jt::app::parse_calibration(text, "calibration.toml");
  if (record.ok()) {
    const auto reparsed =
        jt::app::parse_calibration(jt::app::calibration_to_toml(record.value()), "again.toml");
    jt::fuzz::require(reparsed.ok(), "calibration_to_toml() of a valid record parses again",
                      reparsed.message());
  } else {
    jt::fuzz::require(!record.message().empty(), "a refused calibration file says why");
  }
  return 0;
}
